// The workbench's one input source (STYLE.md "Input enters once, between frames"). Every producer
// of input — the window's GLFW callbacks, `felis serve`'s pages, the script player, the tests —
// pushes events here, and the renderer takes one frame's worth before ImGui::NewFrame, the only
// place ImGui's IO receives input. ImGui 1.86 keeps only the state a frame starts with, so the
// queue enforces, in one place, the rules that make every event count:
//   - a key or mouse button changes at most once in a frame: a press and its release never fall
//     in one frame (a tap shorter than a frame is seen down for one frame, then up);
//   - a button changes in a frame of its own after the pointer moved (a drag's last motion is
//     drawn with the button still held; a press lands where the pointer already hovers);
//   - the modifiers (Ctrl, Shift, Alt, Super) are those of the modifier keys, so they change only
//     between frames, together with the keys (ImGui asserts that they never change in a frame);
//     a modifier that changes after a key or button went down in the frame waits for the next,
//     so a press is seen with the modifiers it was made with (Ctrl↓ Z↓ Ctrl↑ Z↑ is Ctrl+Z).
// Free of ImGui and of any display library, so that it is tested alone.
#pragma once

#include <array>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

namespace felis::ui {

inline constexpr int kInputKeys = 512;   // ImGuiIO::KeysDown's size; codes are GLFW's (keys.hpp)
inline constexpr int kInputButtons = 5;  // ImGuiIO::MouseDown's size: left, right, middle, …
inline constexpr float kPointerAway =
    -3.4e38f;  // the pointer outside the window (ImGui's -FLT_MAX)

// Modifier bits, as the events of a page or a script state them.
inline constexpr int kModCtrl = 1;
inline constexpr int kModShift = 2;
inline constexpr int kModAlt = 4;
inline constexpr int kModSuper = 8;

enum class InputKind {
  kMove,       // the pointer is at (x, y) [window pixels]
  kLeave,      // the pointer left the window
  kButton,     // mouse button `code` (0 left, 1 right, 2 middle) went down or up
  kWheel,      // the wheel turned by (x, y) notches (y > 0: away from the user)
  kKey,        // key `code` (GLFW's codes, felis/ui/keys.hpp) went down or up
  kText,       // characters typed (UTF-8), for the text field that has the focus
  kClipboard,  // the clipboard holds `text` from this frame on (a page's paste)
  kRelease,    // everything held is let go (the window lost the focus; a page lost control)
};

struct InputEvent {
  InputKind kind = InputKind::kMove;
  float x = 0.0f;  // kMove: position; kWheel: notches
  float y = 0.0f;
  int code = 0;  // kButton: the button; kKey: the key
  bool down = false;
  std::string text;       // kText, kClipboard
  std::uint64_t tag = 0;  // the producer's own count (a page's sequence number), 0 when none
};

// ImGui's input for one frame: the state it starts with and what happened once (wheel, text).
struct FrameInput {
  float mouse_x = kPointerAway;
  float mouse_y = kPointerAway;
  std::array<bool, kInputButtons> buttons{};
  float wheel_x = 0.0f;
  float wheel_y = 0.0f;
  std::bitset<kInputKeys> keys;
  bool ctrl = false;  // from the modifier keys' state
  bool shift = false;
  bool alt = false;
  bool super = false;
  std::string text;                      // typed in this frame, in order
  std::optional<std::string> clipboard;  // set before this frame
  std::uint64_t tag = 0;                 // the last nonzero tag taken into this frame, or 0
  std::size_t events = 0;                // events taken into this frame

  // A key or button is held: ImGui needs frames for its repeat and drag timing.
  [[nodiscard]] bool holding() const;
  [[nodiscard]] int mods() const;  // kMod* bits
};

class InputQueue {
 public:
  // At most this many events wait; a producer that pushes more loses the newest (push says so).
  static constexpr std::size_t kMaxEvents = 65536;

  // False when the queue is full and the event was dropped.
  bool push(InputEvent event);
  // Shorthands for producers.
  bool move(float x, float y, std::uint64_t tag = 0);
  bool button(int button, bool down, std::uint64_t tag = 0);
  bool key(int key, bool down, std::uint64_t tag = 0);
  bool text(std::string utf8, std::uint64_t tag = 0);
  // Pushes the presses and releases of the left modifier keys that bring the modifiers (as the
  // queued events leave them) to `mods`, for a producer that states modifiers with each event
  // rather than as keys. A modifier already held by either of its keys counts as held.
  void set_modifiers(int mods, std::uint64_t tag = 0);
  // The modifiers (kMod* bits) once every queued event is taken.
  [[nodiscard]] int queued_modifiers() const;

  [[nodiscard]] bool empty() const { return events_.empty(); }
  [[nodiscard]] std::size_t size() const { return events_.size(); }

  // Takes the events of the next frame, by the rules above, and returns the frame's input.
  FrameInput next_frame();
  // The state the last frame started with (or the initial one).
  [[nodiscard]] const FrameInput& state() const { return state_; }
  // Drops the waiting events; the next frame lets go of everything held (the pointer away).
  void reset();

 private:
  // The modifiers once every queued event is applied (set_modifiers compares with these).
  std::bitset<kInputKeys> queued_keys_;
  std::deque<InputEvent> events_;
  FrameInput state_;
};

}  // namespace felis::ui
