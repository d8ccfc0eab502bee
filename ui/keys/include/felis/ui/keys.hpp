// Key codes of the UI: indices in ImGuiIO::KeysDown. They are GLFW's key codes, which ImGui's GLFW
// backend uses, and the renderer maps them for the off-screen backend too, so shortcuts read the
// same keys with a window and with scripted input. Header-only and free of any display library,
// so that the script format (built without the UI) names keys with them.
#pragma once

namespace felis::ui::keys {
inline constexpr int kSpace = 32;
inline constexpr int kEscape = 256;
inline constexpr int kEnter = 257;
inline constexpr int kTab = 258;
inline constexpr int kBackspace = 259;
inline constexpr int kInsert = 260;
inline constexpr int kDelete = 261;
inline constexpr int kRight = 262;
inline constexpr int kLeft = 263;
inline constexpr int kDown = 264;
inline constexpr int kUp = 265;
inline constexpr int kPageUp = 266;
inline constexpr int kPageDown = 267;
inline constexpr int kHome = 268;
inline constexpr int kEnd = 269;
inline constexpr int kF1 = 290;
inline constexpr int kF5 = 294;
inline constexpr int kKeypadEnter = 335;
inline constexpr int kKeypadSubtract = 333;
inline constexpr int kKeypadAdd = 334;
inline constexpr int kMinus = 45;
inline constexpr int kEqual = 61;
// The modifier keys: Ctrl, Shift, Alt and Super are down while either of their keys is.
inline constexpr int kLeftShift = 340;
inline constexpr int kLeftControl = 341;
inline constexpr int kLeftAlt = 342;
inline constexpr int kLeftSuper = 343;
inline constexpr int kRightShift = 344;
inline constexpr int kRightControl = 345;
inline constexpr int kRightAlt = 346;
inline constexpr int kRightSuper = 347;
inline constexpr int kLastKey = 348;  // GLFW_KEY_LAST; ImGuiIO::KeysDown has 512 entries
// Letters are their upper-case ASCII code ('A' … 'Z'), digits theirs ('0' … '9').
}  // namespace felis::ui::keys
