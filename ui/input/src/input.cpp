// The input queue: producers push, the renderer takes a frame's worth before ImGui::NewFrame.
#include "felis/ui/input.hpp"

#include <algorithm>
#include <utility>

#include "felis/ui/keys.hpp"

namespace felis::ui {

namespace {

struct Modifier {
  int bit;
  int left;
  int right;
};
constexpr Modifier kModifiers[] = {{kModCtrl, keys::kLeftControl, keys::kRightControl},
                                   {kModShift, keys::kLeftShift, keys::kRightShift},
                                   {kModAlt, keys::kLeftAlt, keys::kRightAlt},
                                   {kModSuper, keys::kLeftSuper, keys::kRightSuper}};

bool held(const std::bitset<kInputKeys>& keys, const Modifier& m) {
  return keys.test(static_cast<std::size_t>(m.left)) ||
         keys.test(static_cast<std::size_t>(m.right));
}

bool valid_key(int code) {
  return code >= 0 && code < kInputKeys;
}

bool is_modifier(int code) {
  return code >= keys::kLeftShift && code <= keys::kRightSuper;
}

bool valid_button(int code) {
  return code >= 0 && code < kInputButtons;
}

}  // namespace

bool FrameInput::holding() const {
  return keys.any() || std::any_of(buttons.begin(), buttons.end(), [](bool b) { return b; });
}

int FrameInput::mods() const {
  return (ctrl ? kModCtrl : 0) | (shift ? kModShift : 0) | (alt ? kModAlt : 0) |
         (super ? kModSuper : 0);
}

bool InputQueue::push(InputEvent event) {
  if (events_.size() >= kMaxEvents) return false;
  if (event.kind == InputKind::kKey && valid_key(event.code)) {
    queued_keys_.set(static_cast<std::size_t>(event.code), event.down);
  } else if (event.kind == InputKind::kRelease) {
    queued_keys_.reset();
  }
  events_.push_back(std::move(event));
  return true;
}

bool InputQueue::move(float x, float y, std::uint64_t tag) {
  InputEvent e;
  e.kind = InputKind::kMove;
  e.x = x;
  e.y = y;
  e.tag = tag;
  return push(std::move(e));
}

bool InputQueue::button(int button, bool down, std::uint64_t tag) {
  InputEvent e;
  e.kind = InputKind::kButton;
  e.code = button;
  e.down = down;
  e.tag = tag;
  return push(std::move(e));
}

bool InputQueue::key(int key, bool down, std::uint64_t tag) {
  InputEvent e;
  e.kind = InputKind::kKey;
  e.code = key;
  e.down = down;
  e.tag = tag;
  return push(std::move(e));
}

bool InputQueue::text(std::string utf8, std::uint64_t tag) {
  InputEvent e;
  e.kind = InputKind::kText;
  e.text = std::move(utf8);
  e.tag = tag;
  return push(std::move(e));
}

void InputQueue::set_modifiers(int mods, std::uint64_t tag) {
  for (const Modifier& m : kModifiers) {
    const bool want = (mods & m.bit) != 0;
    if (want && !held(queued_keys_, m)) {
      key(m.left, true, tag);
    } else if (!want) {
      if (queued_keys_.test(static_cast<std::size_t>(m.left))) key(m.left, false, tag);
      if (queued_keys_.test(static_cast<std::size_t>(m.right))) key(m.right, false, tag);
    }
  }
}

int InputQueue::queued_modifiers() const {
  int mods = 0;
  for (const Modifier& m : kModifiers) {
    if (held(queued_keys_, m)) mods |= m.bit;
  }
  return mods;
}

FrameInput InputQueue::next_frame() {
  FrameInput frame = state_;
  frame.wheel_x = frame.wheel_y = 0.0f;
  frame.text.clear();
  frame.clipboard.reset();
  frame.tag = 0;
  frame.events = 0;
  std::bitset<kInputKeys> key_changed;
  std::array<bool, kInputButtons> button_changed{};
  bool moved = false;
  bool taken = false;    // an event was taken into this frame
  bool pressed = false;  // a key (not a modifier) or a button went down in this frame
  while (!events_.empty()) {
    const InputEvent& e = events_.front();
    bool stop = false;
    switch (e.kind) {
      case InputKind::kMove:
      case InputKind::kLeave:
        frame.mouse_x = e.kind == InputKind::kMove ? e.x : kPointerAway;
        frame.mouse_y = e.kind == InputKind::kMove ? e.y : kPointerAway;
        moved = true;
        break;
      case InputKind::kButton: {
        if (!valid_button(e.code)) break;
        const auto b = static_cast<std::size_t>(e.code);
        if (frame.buttons[b] == e.down) break;  // no change (a repeated press)
        if (button_changed[b] || moved) {
          stop = true;
          break;
        }
        button_changed[b] = true;
        frame.buttons[b] = e.down;
        pressed = pressed || e.down;
        break;
      }
      case InputKind::kWheel:
        frame.wheel_x += e.x;
        frame.wheel_y += e.y;
        break;
      case InputKind::kKey: {
        if (!valid_key(e.code)) break;
        const auto k = static_cast<std::size_t>(e.code);
        if (frame.keys.test(k) == e.down) break;
        // A modifier that changes after a press of this frame waits for the next: the press is
        // seen with the modifiers it was made with (X may deliver Ctrl↓ Z↓ Ctrl↑ Z↑).
        if (key_changed.test(k) || (pressed && is_modifier(e.code))) {
          stop = true;
          break;
        }
        key_changed.set(k);
        frame.keys.set(k, e.down);
        pressed = pressed || (e.down && !is_modifier(e.code));
        break;
      }
      case InputKind::kText:
        frame.text += e.text;
        break;
      case InputKind::kClipboard:
        // First in its frame: what this frame pastes is this text, not a later paste's.
        if (taken) {
          stop = true;
          break;
        }
        frame.clipboard = e.text;
        break;
      case InputKind::kRelease: {
        // Lets go of what is held; what changed in this frame is let go in the next.
        bool blocked = (frame.keys & key_changed).any();
        for (std::size_t b = 0; b < frame.buttons.size(); ++b) {
          blocked = blocked || (frame.buttons[b] && button_changed[b]);
        }
        if (blocked) {
          stop = true;
          break;
        }
        key_changed |= frame.keys;
        frame.keys.reset();
        for (std::size_t b = 0; b < frame.buttons.size(); ++b) {
          button_changed[b] = button_changed[b] || frame.buttons[b];
          frame.buttons[b] = false;
        }
        break;
      }
    }
    if (stop) break;
    if (e.tag != 0) frame.tag = e.tag;
    taken = true;
    ++frame.events;
    events_.pop_front();
  }
  frame.ctrl = held(frame.keys, kModifiers[0]);
  frame.shift = held(frame.keys, kModifiers[1]);
  frame.alt = held(frame.keys, kModifiers[2]);
  frame.super = held(frame.keys, kModifiers[3]);
  state_ = frame;
  return frame;
}

void InputQueue::reset() {
  events_.clear();
  queued_keys_.reset();
  InputEvent release;
  release.kind = InputKind::kRelease;
  push(release);
  InputEvent away;
  away.kind = InputKind::kLeave;
  push(away);
}

}  // namespace felis::ui
