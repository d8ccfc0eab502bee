// A headless renderer and a workbench on it, shared by the workbench tests.
#pragma once

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>
#include <string>

#include "felis/session/files.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/text_fit.hpp"
#include "felis/workbench/script_format.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench::testing {

inline std::filesystem::path source_dir() {
  return FELIS_SOURCE_DIR;
}

// A fresh, empty directory for one test's files.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("felis-workbench-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Input the way a person gives it: pushed into the renderer's input queue (felis/ui/input.hpp),
// the one source every producer feeds, then a frame that takes it in. The queue's rules apply: a
// press and its release fall in different frames, a button after a move waits for the next frame.
inline void input(Workbench& bench, const std::function<void(ui::InputQueue&)>& push = {}) {
  if (push) push(bench.renderer().input());
  bench.frame();
  bench.end_frame();
}

// Frames until the queue has taken every event pushed so far (at most `limit`).
inline void drain(Workbench& bench, int limit = 64) {
  for (int i = 0; i < limit && !bench.renderer().input().empty(); ++i) input(bench);
}

// The centre of a widget as last drawn; a failure (and the corner) when it was not drawn.
inline ImVec2 centre_of(const Workbench& bench, const std::string& widget) {
  const WidgetRegistry::Rect* rect = bench.widgets().find(widget);
  EXPECT_NE(rect, nullptr) << widget;
  return rect != nullptr ? rect->centre() : ImVec2(0, 0);
}

// The pointer moved to `at`, in a frame.
inline void move_to(Workbench& bench, ImVec2 at) {
  input(bench, [&](ui::InputQueue& q) { q.move(at.x, at.y); });
}

// A button (0 left, 1 right, 2 middle) pressed or released where the pointer is, in a frame.
inline void set_button(Workbench& bench, bool down, int button = 0) {
  input(bench, [&](ui::InputQueue& q) { q.button(button, down); });
}

// A click: the pointer to `at`, the button pressed and released (three frames).
inline void click_at(Workbench& bench, ImVec2 at, int button = 0) {
  bench.renderer().input().move(at.x, at.y);
  bench.renderer().input().button(button, true);
  bench.renderer().input().button(button, false);
  drain(bench);
}

inline void click(Workbench& bench, const std::string& widget) {
  click_at(bench, centre_of(bench, widget));
}

// A drag with a button from `from` to `to` in `steps` moves, a frame each, then the release.
inline void drag(Workbench& bench, ImVec2 from, ImVec2 to, int steps = 4, int button = 0) {
  move_to(bench, from);
  set_button(bench, true, button);
  for (int i = 1; i <= steps; ++i) {
    const float f = static_cast<float>(i) / static_cast<float>(steps);
    move_to(bench, ImVec2(from.x + (to.x - from.x) * f, from.y + (to.y - from.y) * f));
  }
  set_button(bench, false, button);
}

// The wheel turned by `notches` (> 0: away from the user) over `at`, in a frame.
inline void wheel_at(Workbench& bench, ImVec2 at, float notches) {
  input(bench, [&](ui::InputQueue& q) {
    q.move(at.x, at.y);
    ui::InputEvent turn;
    turn.kind = ui::InputKind::kWheel;
    turn.y = notches;
    q.push(turn);
  });
}

// Characters typed into the focused field, then a frame that takes them in.
inline void type_text(Workbench& bench, const char* text) {
  input(bench, [&](ui::InputQueue& q) { q.text(text); });
  input(bench);
}

// A key (keys:: or an upper-case letter) pressed and released, with Ctrl held when asked.
inline void press(Workbench& bench, int key, bool ctrl = false) {
  ui::InputQueue& q = bench.renderer().input();
  q.set_modifiers(ctrl ? ui::kModCtrl : 0);
  q.key(key, true);
  q.key(key, false);
  q.set_modifiers(0);
  drain(bench);
}

// What of the frame just drawn (before end_frame) is cut off: named widgets outside their clip
// rectangle or with a label wider than their frame, and glyphs reaching past their clip rectangle
// (the left panel's tab body and the file list scroll: cut at their top and bottom is allowed). ""
// when all fits.
inline std::string layout_problems(const Workbench& bench) {
  std::ostringstream out;
  for (const std::string& name : bench.widgets().cut_off()) {
    const WidgetRegistry::Rect& r = *bench.widgets().find(name);
    out << "  widget " << name << " [" << r.min.x << ", " << r.min.y << " – " << r.max.x << ", "
        << r.max.y << "] in [" << r.clip_min.x << ", " << r.clip_min.y << " – " << r.clip_max.x
        << ", " << r.clip_max.y << "], label " << r.label_width << " px\n";
  }
  for (const ui::ClippedText& g :
       ui::clipped_text(*ImGui::GetDrawData(), {"tab_body", "browser"})) {
    out << "  text in " << g.window << " at (" << g.min.x << ", " << g.min.y << ") – (" << g.max.x
        << ", " << g.max.y << ") past [" << g.clip_min.x << ", " << g.clip_min.y << " – "
        << g.clip_max.x << ", " << g.clip_max.y << "]\n";
  }
  return out.str();
}

// A workbench on renderer showing the paper's problem set for a short run (4 iterations of 8
// particles), at a UI scale: what the layout tests draw.
inline std::unique_ptr<Workbench> short_run_workbench(ui::Renderer& renderer, double scale) {
  WorkbenchOptions options;
  options.presets_dir = source_dir() / "sessions";
  auto bench = std::make_unique<Workbench>(renderer, options);
  Session session = load_session(source_dir() / "sessions" / "paper.json");
  session.optimizer.iterations = 4;
  session.optimizer.pso.particles = 8;
  bench->open(std::move(session), {});
  bench->set_scale(scale);
  return bench;
}

// Optimise clicked, the run waited for and taken up: the screen shows a result.
inline void optimise_and_show(Workbench& bench) {
  input(bench, {});
  click(bench, "Optimise");
  bench.runner().wait_idle(60.0);
  bench.take_up_run_now();
  input(bench, {});
  EXPECT_TRUE(bench.run().has_run());
}

class WorkbenchFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    ui::RendererOptions options;
    options.backend.kind = ui::BackendKind::kHeadless;
    options.backend.width = 1280;
    options.backend.height = 800;
    renderer = std::make_unique<ui::Renderer>(options);
    WorkbenchOptions wb;
    wb.presets_dir = source_dir() / "sessions";
    bench = std::make_unique<Workbench>(*renderer, wb);
  }
  void TearDown() override {
    bench.reset();
    renderer.reset();
  }
  void frames(int n) {
    for (int i = 0; i < n; ++i) {
      bench->frame();
      bench->end_frame();
    }
  }

  std::unique_ptr<ui::Renderer> renderer;
  std::unique_ptr<Workbench> bench;
};

}  // namespace felis::workbench::testing
