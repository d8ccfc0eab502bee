// The input queue's rules (felis/ui/input.hpp), the one place they are written: a press and its
// release never fall in one frame, modifiers follow their keys and change only between frames, a
// button after a move waits for the next frame, nothing typed or pressed is lost or reordered.
#include "felis/ui/input.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <string>
#include <vector>

#include "felis/ui/keys.hpp"

namespace felis::ui {
namespace {

bool key_down(const FrameInput& f, int key) {
  return f.keys.test(static_cast<std::size_t>(key));
}

// Frames until the queue is empty (at most `limit`).
std::vector<FrameInput> frames_until_empty(InputQueue& q, int limit = 10000) {
  std::vector<FrameInput> out;
  while (!q.empty() && static_cast<int>(out.size()) < limit) out.push_back(q.next_frame());
  EXPECT_TRUE(q.empty()) << "the queue did not empty in " << limit << " frames";
  return out;
}

TEST(InputQueue, AKeyTappedBetweenTwoFramesIsDownForOneFrameThenUp) {
  for (const int key : {static_cast<int>('A'), keys::kEnter, keys::kLeftControl, keys::kLeftShift,
                        keys::kRightAlt, keys::kLeftSuper}) {
    InputQueue q;
    q.key(key, true);
    q.key(key, false);
    const FrameInput first = q.next_frame();
    EXPECT_TRUE(key_down(first, key)) << key;
    EXPECT_FALSE(q.empty()) << "the release waits for the next frame";
    const FrameInput second = q.next_frame();
    EXPECT_FALSE(key_down(second, key)) << key;
    EXPECT_TRUE(q.empty());
  }
}

// The crash of issue 22: Ctrl pressed and released between two frames changed io.KeyCtrl in the
// middle of a frame. Here the modifiers are a frame's state, from the modifier keys alone.
TEST(InputQueue, ModifiersFollowTheirKeysAndChangeOnlyBetweenFrames) {
  InputQueue q;
  q.key(keys::kLeftControl, true);
  q.key('A', true);
  q.key('A', false);
  q.key(keys::kLeftControl, false);
  const FrameInput first = q.next_frame();
  EXPECT_TRUE(first.ctrl);
  EXPECT_TRUE(key_down(first, 'A'));
  EXPECT_EQ(first.mods(), kModCtrl);
  const FrameInput second = q.next_frame();
  EXPECT_FALSE(second.ctrl);
  EXPECT_FALSE(key_down(second, 'A'));
  EXPECT_TRUE(q.empty());
  // Either key of a pair holds its modifier.
  q.key(keys::kRightShift, true);
  q.key(keys::kLeftShift, true);
  q.key(keys::kRightShift, false);
  EXPECT_TRUE(q.next_frame().shift);
  EXPECT_TRUE(q.next_frame().shift) << "the left Shift is still down";
  q.key(keys::kLeftShift, false);
  EXPECT_FALSE(q.next_frame().shift);
}

// Ctrl+Z twenty times, every event before the first frame (a fast typist on a busy machine):
// twenty frames see Z go down with Ctrl held — no shortcut is lost.
TEST(InputQueue, EveryShortcutOfAFastBurstIsSeenWithItsModifier) {
  InputQueue q;
  for (int i = 0; i < 20; ++i) {
    q.key(keys::kLeftControl, true);
    q.key('Z', true);
    q.key('Z', false);
    q.key(keys::kLeftControl, false);
  }
  int shortcuts = 0;
  bool was_down = false;
  for (const FrameInput& f : frames_until_empty(q)) {
    const bool down = key_down(f, 'Z');
    if (down && !was_down) {
      EXPECT_TRUE(f.ctrl) << "Z went down without Ctrl";
      ++shortcuts;
    }
    was_down = down;
  }
  EXPECT_EQ(shortcuts, 20);
}

// xdotool's `key ctrl+z` lets go of Ctrl before Z (Ctrl↓ Z↓ Ctrl↑ Z↑, seen in the window test):
// Z is still seen going down with Ctrl held, and Ctrl+click likewise.
TEST(InputQueue, APressIsSeenWithTheModifiersItWasMadeWith) {
  InputQueue q;
  for (int i = 0; i < 5; ++i) {
    // Ctrl arrives in a frame of its own (the window polled between the two events), the rest
    // before the next frame.
    q.key(keys::kLeftControl, true);
    EXPECT_TRUE(q.next_frame().ctrl);
    q.key('Z', true);
    q.key(keys::kLeftControl, false);
    q.key('Z', false);
    const FrameInput f = q.next_frame();
    EXPECT_TRUE(key_down(f, 'Z'));
    EXPECT_TRUE(f.ctrl) << "Z went down with Ctrl held";
    frames_until_empty(q);
  }
  q.key(keys::kLeftShift, true);
  q.next_frame();
  q.button(0, true);
  q.key(keys::kLeftShift, false);
  q.button(0, false);
  const FrameInput click = q.next_frame();
  EXPECT_TRUE(click.buttons[0]);
  EXPECT_TRUE(click.shift);
  EXPECT_FALSE(q.next_frame().shift);
}

TEST(InputQueue, AButtonAfterAMoveWaitsForTheNextFrame) {
  InputQueue q;
  q.move(10, 20);
  q.button(0, true);
  FrameInput f = q.next_frame();
  EXPECT_EQ(f.mouse_x, 10.0f);
  EXPECT_FALSE(f.buttons[0]) << "the press lands where the pointer already hovers";
  f = q.next_frame();
  EXPECT_TRUE(f.buttons[0]);
  // A drag: its last motion is drawn with the button held, the release a frame later.
  q.move(30, 40);
  q.button(0, false);
  f = q.next_frame();
  EXPECT_EQ(f.mouse_x, 30.0f);
  EXPECT_TRUE(f.buttons[0]);
  f = q.next_frame();
  EXPECT_FALSE(f.buttons[0]);
  EXPECT_EQ(f.mouse_y, 40.0f);
  // A click without motion: down one frame, up the next.
  q.button(1, true);
  q.button(1, false);
  EXPECT_TRUE(q.next_frame().buttons[1]);
  EXPECT_FALSE(q.next_frame().buttons[1]);
}

TEST(InputQueue, TextKeepsItsOrderAcrossFramesAndTheWheelAddsUp) {
  InputQueue q;
  for (const char c : std::string("typed")) {
    const int key = 'A' + (c - 'a');
    q.key(key, true);
    q.text(std::string(1, c));
    q.key(key, false);
  }
  for (int i = 0; i < 3; ++i) {
    InputEvent turn;
    turn.kind = InputKind::kWheel;
    turn.y = -1.0f;
    q.push(turn);
  }
  std::string typed;
  float wheel = 0.0f;
  for (const FrameInput& f : frames_until_empty(q)) {
    typed += f.text;
    wheel += f.wheel_y;
  }
  EXPECT_EQ(typed, "typed");
  EXPECT_EQ(wheel, -3.0f);
  EXPECT_EQ(q.next_frame().wheel_y, 0.0f) << "a turn counts in one frame only";
}

// Two pastes in a row (a page's): each Ctrl+V pastes its own text.
TEST(InputQueue, EachPasteIsTheClipboardOfItsOwnFrame) {
  InputQueue q;
  for (const char* text : {"first", "second"}) {
    InputEvent clip;
    clip.kind = InputKind::kClipboard;
    clip.text = text;
    q.push(clip);
    q.set_modifiers(kModCtrl);
    q.key('V', true);
    q.key('V', false);
    q.set_modifiers(0);
  }
  std::vector<std::string> pasted;
  std::string clipboard;
  bool was_down = false;
  for (const FrameInput& f : frames_until_empty(q)) {
    if (f.clipboard) clipboard = *f.clipboard;
    const bool down = key_down(f, 'V');
    if (down && !was_down) {
      EXPECT_TRUE(f.ctrl);
      pasted.push_back(clipboard);
    }
    was_down = down;
  }
  EXPECT_EQ(pasted, (std::vector<std::string>{"first", "second"}));
}

TEST(InputQueue, SetModifiersPressesAndReleasesOnlyWhatChanges) {
  InputQueue q;
  q.set_modifiers(kModCtrl | kModShift);
  EXPECT_EQ(q.size(), 2u);
  q.set_modifiers(kModCtrl | kModShift);
  EXPECT_EQ(q.size(), 2u) << "nothing changes";
  EXPECT_EQ(q.queued_modifiers(), kModCtrl | kModShift);
  q.key(keys::kRightControl, true);  // a second key of a held modifier
  q.set_modifiers(kModShift);        // Ctrl let go: both its keys
  EXPECT_EQ(q.queued_modifiers(), kModShift);
  const std::vector<FrameInput> f = frames_until_empty(q);
  EXPECT_FALSE(f.back().ctrl);
  EXPECT_TRUE(f.back().shift);
}

TEST(InputQueue, ReleaseLetsGoOfEverythingButNotInTheFrameItWentDown) {
  InputQueue q;
  q.key('X', true);
  q.button(2, true);
  InputEvent release;
  release.kind = InputKind::kRelease;
  q.push(release);
  FrameInput f = q.next_frame();
  EXPECT_TRUE(key_down(f, 'X'));
  EXPECT_TRUE(f.buttons[2]);
  f = q.next_frame();
  EXPECT_FALSE(f.holding());
  // reset(): the waiting events are dropped and the next frame holds nothing.
  q.key('Y', true);
  q.next_frame();
  q.key('Y', false);
  q.key('Q', true);
  q.reset();
  f = q.next_frame();
  EXPECT_FALSE(f.holding());
  EXPECT_EQ(f.mouse_x, kPointerAway);
  EXPECT_TRUE(q.empty());
}

TEST(InputQueue, AFrameReportsTheLastTagItTookAndHowManyEvents) {
  InputQueue q;
  q.move(1, 1, 7);
  q.key('A', true, 8);
  q.key('A', false, 9);
  FrameInput f = q.next_frame();
  EXPECT_EQ(f.tag, 8u);
  EXPECT_EQ(f.events, 2u);
  f = q.next_frame();
  EXPECT_EQ(f.tag, 9u);
  f = q.next_frame();
  EXPECT_EQ(f.tag, 0u) << "nothing taken";
  EXPECT_EQ(f.events, 0u);
}

TEST(InputQueue, BadCodesAreIgnoredAndTheQueueHasACap) {
  InputQueue q;
  q.key(-1, true);
  q.key(kInputKeys, true);
  q.button(kInputButtons, true);
  const FrameInput f = q.next_frame();
  EXPECT_FALSE(f.holding());
  EXPECT_TRUE(q.empty());
  for (std::size_t i = 0; i < InputQueue::kMaxEvents; ++i) ASSERT_TRUE(q.move(1, 1));
  EXPECT_FALSE(q.move(2, 2)) << "beyond the cap the event is refused";
  EXPECT_EQ(q.size(), InputQueue::kMaxEvents);
}

// Random streams of presses, releases, moves and text, all queued before the first frame: every
// change of every key and button is seen, in order, a frame each; the text arrives whole; the
// modifiers of every frame are those of its keys.
TEST(InputQueue, NoPressReleaseOrCharacterOfARandomStreamIsLost) {
  std::mt19937 rng(20261222);
  const std::vector<int> key_pool = {
      'A',           'Z', keys::kEnter, keys::kLeftControl, keys::kRightControl, keys::kLeftShift,
      keys::kLeftAlt};
  for (int trial = 0; trial < 200; ++trial) {
    InputQueue q;
    std::map<int, std::vector<bool>> key_changes;     // the states each key passes through
    std::map<int, std::vector<bool>> button_changes;  // and each button
    std::map<int, std::vector<int>> press_mods;       // the modifiers of each press of A, Z, Enter
    std::map<int, bool> key_state, button_state;
    const auto mods_now = [&] {
      return (key_state[keys::kLeftControl] || key_state[keys::kRightControl] ? kModCtrl : 0) |
             (key_state[keys::kLeftShift] ? kModShift : 0) |
             (key_state[keys::kLeftAlt] ? kModAlt : 0);
    };
    std::string typed;
    const int events = 1 + static_cast<int>(rng() % 60);
    for (int e = 0; e < events; ++e) {
      switch (rng() % 4) {
        case 0: {
          const int key = key_pool[rng() % key_pool.size()];
          const bool down = !key_state[key];
          key_state[key] = down;
          key_changes[key].push_back(down);
          if (down && key < keys::kLeftShift) press_mods[key].push_back(mods_now());
          q.key(key, down);
          break;
        }
        case 1: {
          const int button = static_cast<int>(rng() % 3);
          const bool down = !button_state[button];
          button_state[button] = down;
          button_changes[button].push_back(down);
          q.button(button, down);
          break;
        }
        case 2:
          q.move(static_cast<float>(rng() % 800), static_cast<float>(rng() % 600));
          break;
        default: {
          const std::string c(1, static_cast<char>('a' + rng() % 26));
          typed += c;
          q.text(c);
          break;
        }
      }
    }
    std::map<int, std::vector<bool>> key_seen, button_seen;
    std::map<int, std::vector<int>> press_mods_seen;
    std::map<int, bool> key_was, button_was;
    std::string text;
    for (const FrameInput& f : frames_until_empty(q)) {
      for (const int key : key_pool) {
        if (key_down(f, key) != key_was[key]) {
          key_seen[key].push_back(key_down(f, key));
          if (key_down(f, key) && key < keys::kLeftShift) press_mods_seen[key].push_back(f.mods());
        }
        key_was[key] = key_down(f, key);
      }
      for (int b = 0; b < 3; ++b) {
        const bool down = f.buttons[static_cast<std::size_t>(b)];
        if (down != button_was[b]) button_seen[b].push_back(down);
        button_was[b] = down;
      }
      EXPECT_EQ(f.ctrl, key_down(f, keys::kLeftControl) || key_down(f, keys::kRightControl));
      EXPECT_EQ(f.shift, key_down(f, keys::kLeftShift));
      EXPECT_EQ(f.alt, key_down(f, keys::kLeftAlt));
      text += f.text;
    }
    for (auto& [key, changes] : key_changes) {
      EXPECT_EQ(key_seen[key], changes) << "trial " << trial << ", key " << key;
    }
    for (auto& [button, changes] : button_changes) {
      EXPECT_EQ(button_seen[button], changes) << "trial " << trial << ", button " << button;
    }
    EXPECT_EQ(text, typed) << "trial " << trial;
    for (auto& [key, mods] : press_mods) {
      EXPECT_EQ(press_mods_seen[key], mods) << "trial " << trial << ", the presses of key " << key;
    }
  }
}

}  // namespace
}  // namespace felis::ui
