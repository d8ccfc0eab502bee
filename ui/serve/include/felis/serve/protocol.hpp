// What the page and `felis serve` say to each other over the WebSocket (docs/serve.md has the
// table). The page sends JSON text messages, one input event each, numbered by a sequence number
// that rises by one or more from message to message; the server sends JSON state messages and
// binary frames: a rectangle of the workbench's picture as JPEG, with the sequence number of the
// last input it shows. Everything here is pure (no network, no UI), so every bad message has a
// unit test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace felis::serve {

// A message the server refuses: the connection that sent it is closed with this reason.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The caps on what a client sends.
inline constexpr std::size_t kMaxMessageBytes = 4096;  // one input event as JSON
inline constexpr std::size_t kMaxTextBytes = 256;      // typed text in one message
inline constexpr std::size_t kMaxPasteBytes = 3072;    // pasted text in one message
inline constexpr int kMaxFrameSide = 4096;             // a view the page asks for, in pixels
inline constexpr int kMaxKeyCode = 511;                // ImGuiIO::KeysDown has 512 entries
inline constexpr double kMaxCoordinate = 1e5;          // a pointer position or wheel delta

enum class InputKind {
  kHello,   // the first message: the page's view size (w, h)
  kSize,    // the page's view was resized (w, h)
  kMove,    // the pointer moved to (x, y), in frame pixels
  kButton,  // button b (0 left, 1 right, 2 middle) went down (d = 1) or up (d = 0) at (x, y)
  kWheel,   // the wheel turned by (dx, dy) notches; positive dy scrolls up
  kKey,     // key k (felis/ui/keys.hpp codes) went down or up; m: modifiers
  kText,    // characters typed (s)
  kLeave,   // the pointer left the view
  kTake,    // "Take control": this tab's input drives the workbench from now on
  kPaste,   // the person pasted text (s) into the page: the workbench's clipboard, then Ctrl+V
};

// Modifier bits of kKey and kButton messages.
inline constexpr int kModCtrl = 1;
inline constexpr int kModShift = 2;
inline constexpr int kModAlt = 4;
inline constexpr int kModSuper = 8;

struct InputEvent {
  InputKind kind = InputKind::kMove;
  std::uint64_t seq = 0;
  double x = 0.0;
  double y = 0.0;
  int button = 0;
  bool down = false;
  double dx = 0.0;
  double dy = 0.0;
  int key = 0;
  int mods = 0;
  std::string text;
  int width = 0;
  int height = 0;
};

// Parses one text message. Throws ProtocolError naming what is wrong ("/x: not a number"): not
// JSON, over kMaxMessageBytes, an unknown type, a missing, extra or out-of-range field.
InputEvent parse_message(std::string_view text);

// A connection's order rules: hello first and once, sequence numbers rising. Throws ProtocolError.
class SequenceCheck {
 public:
  void check(const InputEvent& event);
  [[nodiscard]] std::uint64_t last() const { return last_; }

 private:
  bool hello_ = false;
  std::uint64_t last_ = 0;
};

// The header of a binary frame message, little-endian, then the JPEG bytes.
struct FrameHeader {
  std::uint32_t frame = 0;  // the server's frame counter
  std::uint32_t ack = 0;    // the last input sequence number this frame shows (its receiver's)
  std::uint16_t width = 0;  // the whole picture
  std::uint16_t height = 0;
  std::uint16_t x = 0;  // the rectangle this message carries
  std::uint16_t y = 0;
  std::uint16_t w = 0;
  std::uint16_t h = 0;
};
inline constexpr std::uint32_t kFrameMagic = 0x31524646;  // "FFR1"
inline constexpr std::size_t kFrameHeaderBytes = 24;

std::string frame_message(const FrameHeader& header, std::string_view jpeg);
// The inverse, for tests: throws ProtocolError on a short or foreign message.
FrameHeader read_frame_header(std::string_view message);

}  // namespace felis::serve
