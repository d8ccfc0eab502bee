// Short key taps for ImGui 1.86's GLFW input, which keeps only whether a key is down when a frame
// starts: a key pressed and released between two frames (a quick tap, a few milliseconds) was
// never seen. KeyTaps holds back the release of a key pressed since the last frame started until
// that frame has seen the key down, so every tap lasts at least one frame.
#pragma once

#include <bitset>
#include <vector>

namespace felis::ui {

struct KeyEvent {
  int key = 0;
  int scancode = 0;
  int action = 0;  // GLFW_PRESS (1), GLFW_RELEASE (0) or GLFW_REPEAT (2)
  int mods = 0;
};

class KeyTaps {
 public:
  static constexpr int kRelease = 0;
  static constexpr int kPress = 1;
  static constexpr int kKeys = 512;  // ImGuiIO::KeysDown's size

  // An event as the window reports it: true to pass it on now, false when it is held back.
  bool arrive(const KeyEvent& event) {
    if (event.key < 0 || event.key >= kKeys) return true;
    const auto key = static_cast<std::size_t>(event.key);
    if (event.action == kPress) {
      pressed_.set(key);
    } else if (event.action == kRelease && pressed_.test(key)) {
      held_.push_back(event);
      return false;
    }
    return true;
  }
  // After a frame started (it saw every key pressed so far down): the releases held back, to pass
  // on now; the next frame sees them up.
  std::vector<KeyEvent> frame_started() {
    pressed_.reset();
    std::vector<KeyEvent> out;
    out.swap(held_);
    return out;
  }

 private:
  std::bitset<kKeys> pressed_;  // pressed since the last frame started
  std::vector<KeyEvent> held_;
};

}  // namespace felis::ui
