// The script player: turns actions into mouse and keyboard input for the workbench's widgets, one
// frame at a time.
#include "felis/workbench/script.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"

namespace felis::workbench {

void check_script_outputs(const std::vector<ScriptAction>& actions, const ScriptOptions& options,
                          const std::filesystem::path& script_file) {
  const OutDir out(options.out_dir);
  const std::filesystem::path script =
      script_file.empty() ? std::filesystem::path() : OutDir::resolved(script_file);
  std::map<std::filesystem::path, const ScriptAction*> outputs;  // resolved file → first writer
  for (const ScriptAction& action : actions) {
    if (action.kind != ActionKind::kSnapshot && action.kind != ActionKind::kSave) continue;
    const std::filesystem::path path = options.out_dir / action.name;
    if (std::string why = out.outside(path); !why.empty()) {
      throw SessionError(options.source, action.where, why);
    }
    const std::filesystem::path file = OutDir::resolved(path);
    if (file == script) {
      throw SessionError(options.source, action.where, path.string() + " is the script itself");
    }
    const auto [first, inserted] = outputs.emplace(file, &action);
    if (!inserted) {
      throw SessionError(options.source, action.where,
                         path.string() + " is also written by " + first->second->where +
                             ": give each output its own name");
    }
  }
}

ScriptPlayer::ScriptPlayer(Workbench& workbench, ui::Renderer& renderer, ScriptOptions options)
    : workbench_(workbench),
      renderer_(renderer),
      options_(std::move(options)),
      out_(options_.out_dir) {
  workbench_.confine_writes(out_);
}

void ScriptPlayer::note_written(const std::filesystem::path& path) {
  std::filesystem::path file = OutDir::resolved(path);
  if (std::find(written_resolved_.begin(), written_resolved_.end(), file) !=
      written_resolved_.end()) {
    return;
  }
  written_.push_back(path);
  written_resolved_.push_back(std::move(file));
}

void ScriptPlayer::collect_writes(const ScriptAction& action) {
  for (const std::filesystem::path& path : workbench_.take_written()) note_written(path);
  if (std::string error = workbench_.take_write_error(); !error.empty()) fail(action, error);
}

void ScriptPlayer::fail(const ScriptAction& action, const std::string& message) const {
  throw SessionError(options_.source, action.where, message);
}

void ScriptPlayer::step(bool capture) {
  workbench_.frame();
  if (capture) captured_ = renderer_.read_pixels();
  workbench_.end_frame();
  if (playing_ == nullptr) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  if (elapsed >= options_.timeout_seconds) {
    fail(*playing_, "still running after " + format_value(options_.timeout_seconds) +
                        " s, the script's time limit");
  }
}

const WidgetRegistry::Rect& ScriptPlayer::reveal(const ScriptAction& action,
                                                 const std::string& widget) {
  if (const auto* rect = workbench_.widgets().find(widget)) return *rect;
  // A popup opened by the last click appears (auto-sized) a frame later.
  for (int i = 0; i < 2; ++i) {
    step();
    if (const auto* rect = workbench_.widgets().find(widget)) return *rect;
  }
  if (const auto tab = Workbench::tab_of(widget)) {
    click(action, std::string("tab:") + tab_label(*tab));
    step();
    if (const auto* rect = workbench_.widgets().find(widget)) return *rect;
  }
  std::vector<std::string> buttons;
  for (const std::string& name : workbench_.widgets().names("")) {
    if (name.find(':') == std::string::npos) buttons.push_back(name);
  }
  for (const char* name : Workbench::run_buttons()) buttons.emplace_back(name);
  std::sort(buttons.begin(), buttons.end());
  buttons.erase(std::unique(buttons.begin(), buttons.end()), buttons.end());
  std::string known;
  for (const std::string& name : buttons) known += (known.empty() ? "" : ", ") + name;
  fail(action, "no widget \"" + widget + "\" is shown (buttons: " + known + ")");
}

void ScriptPlayer::click(const ScriptAction& action, const std::string& widget) {
  const ImVec2 centre = reveal(action, widget).centre();
  ui::InputQueue& input = renderer_.input();
  input.move(centre.x, centre.y);
  step();  // hover
  input.button(0, true);
  step();  // press
  input.button(0, false);
  step();  // release: the click
  leave();
}

void ScriptPlayer::leave() {
  ui::InputEvent away;
  away.kind = ui::InputKind::kLeave;
  renderer_.input().push(away);
}

void ScriptPlayer::wait_until(const std::function<bool()>& done) {
  while (!done()) step();  // step() ends the wait at the script's time limit
  // The UI takes in the latest snapshot (not one up to kLiveInterval older), and the plots fitted
  // to it settle.
  workbench_.take_up_run_now();
  step();
  step();
}

void ScriptPlayer::play_set(const ScriptAction& action) {
  const Parameter& p = *find_parameter(action.name);
  const std::string widget = "param:" + p.key;
  const std::string expected = format_value(action.value);
  if (format_value(p.get(workbench_.session())) == expected) return;
  switch (p.type) {
    case ParameterType::kBoolean:
      click(action, widget);
      break;
    case ParameterType::kChoice:
      click(action, widget + "=" + std::get<std::string>(action.value));
      // A choice can show or hide rows (the method's settings), and the panel's scroll bar comes
      // or goes a frame later, re-wrapping the rows: the layout settles before the next action.
      step();
      step();
      break;
    default:
      click(action, widget);  // the field selects all its text when clicked
      renderer_.input().text(action.text);
      step();
      renderer_.input().key(keys::kEnter, true);
      step();
      renderer_.input().key(keys::kEnter, false);
      step();
      break;
  }
  step();
  const std::string now = format_value(p.get(workbench_.session()));
  if (now != expected) {
    const std::string why = workbench_.edit_error();
    fail(action, "the workbench did not take " + p.key + " = " + action.text +
                     (why.empty() ? " (it shows " + now + ")" : ": " + why));
  }
}

void ScriptPlayer::play_drag(const ScriptAction& action) {
  const ControlsConfig& c = workbench_.session().controls;
  if (c.basis != BasisKind::kSpline) {
    fail(action,
         "the controls are a Fourier series (controls.basis): knots exist only for splines");
  }
  if (action.knot > c.intervals) {
    fail(action, "knot " + std::to_string(action.knot) +
                     " does not exist: the splines have knots 0.." + std::to_string(c.intervals) +
                     " (controls.intervals = " + std::to_string(c.intervals) + ")");
  }
  if (c.zero_ends && (action.knot == 0 || action.knot == c.intervals)) {
    fail(action, "knot " + std::to_string(action.knot) +
                     " is fixed at 0 (controls.zero_ends); the free knots are 1.." +
                     std::to_string(c.intervals - 1));
  }
  step();  // the plot is fitted to the current knots before one is picked up
  const std::string widget =
      "knot:" + std::to_string(action.input) + ":" + std::to_string(action.knot);
  const auto* rect = workbench_.widgets().find(widget);
  if (rect == nullptr) {
    std::string shown;
    for (const std::string& name : workbench_.widgets().names("knot:")) {
      shown += (shown.empty() ? "" : ", ") + name.substr(5);
    }
    fail(action, "knot " + std::to_string(action.knot) + " of u" + std::to_string(action.input) +
                     " is not visible on the torque plot (knots shown: " +
                     (shown.empty() ? "none" : shown) + "; double-click the plot to fit it)");
  }
  const ImVec2 start = rect->centre();
  const auto exact_y = workbench_.torque_plot_y(action.number);
  if (!exact_y) fail(action, "the torque plot has not been drawn yet");
  // ImGui puts the mouse on whole pixels: the nearest one is within half a drag step of the value.
  const float target_y = std::round(*exact_y);
  ui::InputQueue& input = renderer_.input();
  input.move(start.x, start.y);
  step();
  input.button(0, true);
  step();
  constexpr int kMoves = 4;
  for (int i = 1; i <= kMoves; ++i) {
    input.move(start.x, start.y + (target_y - start.y) * static_cast<float>(i) / kMoves);
    step();
  }
  input.button(0, false);
  step();
  leave();
  step();
  const double now =
      workbench_.session().controls.coefficients[static_cast<std::size_t>(action.input - 1)]
                                                [static_cast<std::size_t>(action.knot)];
  if (now != action.number) {
    fail(action, "the drag ended at " + format_value(now) + " N·m instead of " +
                     format_value(action.number) + ": on this plot a drag moves in steps of " +
                     format_value(workbench_.torque_drag_step()) + " N·m");
  }
}

void ScriptPlayer::play(const ScriptAction& action) {
  OptimiserRunner& runner = workbench_.runner();
  switch (action.kind) {
    case ActionKind::kSet:
      play_set(action);
      return;
    case ActionKind::kClick: {
      const std::string& label = action.name;
      const auto* rect = workbench_.widgets().find(label);
      if (rect == nullptr && !Workbench::tab_of(label)) {
        reveal(action, label);  // fails with the list of buttons shown
      }
      click(action, label);
      return;
    }
    case ActionKind::kDragKnot:
      play_drag(action);
      return;
    case ActionKind::kWaitIdle:
      wait_until([&] { return runner.idle(); });
      return;
    case ActionKind::kWaitIterations:
      wait_until([&] {
        const auto run = runner.snapshot();
        return run->commands_done == runner.commands_sent() &&
               (run->done >= action.count || !run->running);
      });
      return;
    case ActionKind::kFrames:
      for (int i = 0; i < action.count; ++i) step();
      return;
    case ActionKind::kKey: {
      ui::InputQueue& input = renderer_.input();
      input.set_modifiers((action.ctrl ? ui::kModCtrl : 0) | (action.shift ? ui::kModShift : 0) |
                          (action.alt ? ui::kModAlt : 0));
      input.key(action.key, true);
      step();
      input.key(action.key, false);
      input.set_modifiers(0);
      step();
      return;
    }
    case ActionKind::kSnapshot: {
      step();
      step(true);
      const std::filesystem::path path = options_.out_dir / action.name;
      try {
        out_.prepare(path);
        // The picture carries the session it shows, its run included, as Save would write it.
        ui::write_png(path, captured_, {}, dump_session(workbench_.session_with_run()));
      } catch (const std::exception& e) {
        fail(action, e.what());
      }
      note_written(path);
      return;
    }
    case ActionKind::kSave: {
      const std::filesystem::path path = options_.out_dir / action.name;
      try {
        out_.prepare(path);
        workbench_.save_as(path);  // lists path (and the recent list) in take_written()
      } catch (const std::exception& e) {
        fail(action, e.what());
      }
      step();
      return;
    }
  }
}

void ScriptPlayer::run(const std::vector<ScriptAction>& actions) {
  check_script_outputs(actions, options_);
  std::error_code ec;
  std::filesystem::create_directories(options_.out_dir, ec);
  if (!std::filesystem::is_directory(options_.out_dir)) {
    throw SessionError("", "--out",
                       "cannot create the directory " + options_.out_dir.string() +
                           (ec ? ": " + ec.message() : std::string()));
  }
  started_ = std::chrono::steady_clock::now();
  playing_ = nullptr;  // an earlier run() may have ended in a failed action
  // Two frames first: the widgets have their places once the layout has settled.
  step();
  step();
  for (const ScriptAction& action : actions) {
    playing_ = &action;
    try {
      play(action);
    } catch (...) {
      // What was written before the failure is still reported.
      for (const std::filesystem::path& path : workbench_.take_written()) note_written(path);
      throw;
    }
    collect_writes(action);
  }
  playing_ = nullptr;
}

}  // namespace felis::workbench
