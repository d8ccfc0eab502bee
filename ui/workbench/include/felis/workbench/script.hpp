// Scripts of UI actions for `felis gui SESSION --headless --script SCRIPT.json --out DIR`: a JSON
// list of actions replayed against the real widgets through ImGui's input (mouse position and
// button, keys, typed characters), producing PNGs and sessions in DIR.
//
//   {"set": "problem.penalty", "value": 100}     type into the parameter's field (or click it)
//   {"click": "Optimise"}                         click a button by its label
//   {"drag_knot": {"input": 2, "knot": 3, "value": 1.5}}   drag a knot on the torque plot
//   {"wait": "idle"}  {"wait_iterations": 20}     let the optimiser work
//   {"snapshot": "before.png"}  {"save": "after.json"}  {"frames": 10}  {"key": "ctrl+z"}
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "felis/parameters.hpp"
#include "felis/ui/backend.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::ui {
class Renderer;
}

namespace felis::workbench {

enum class ActionKind {
  kSet,
  kClick,
  kDragKnot,
  kWaitIdle,
  kWaitIterations,
  kSnapshot,
  kSave,
  kFrames,
  kKey
};

struct ScriptAction {
  ActionKind kind = ActionKind::kFrames;
  std::string where;     // JSON pointer of the action for messages, e.g. "/3/set"
  std::string name;      // set: parameter key; click: label; snapshot/save: file name; key: chord
  std::string text;      // set: the value as typed into the field
  ParameterValue value;  // set: the checked value
  int input = 0;         // drag_knot: 1..3
  int knot = 0;          // drag_knot: 0..N
  double number = 0.0;   // drag_knot: the value [N·m]
  int count = 0;         // frames, wait_iterations
  int key = 0;           // key: index in ImGuiIO::KeysDown (workbench::keys)
  bool ctrl = false, shift = false, alt = false;
};

// Reads and checks a script; errors are SessionError(source, "/3/set", "unknown parameter …").
std::vector<ScriptAction> parse_script(std::string_view text, const std::string& source);
std::vector<ScriptAction> load_script(const std::filesystem::path& path);

struct ScriptOptions {
  std::filesystem::path out_dir;   // created when missing
  double timeout_seconds = 600.0;  // a wait that takes longer fails
  std::string source;              // the script's name in messages
};

class ScriptPlayer {
 public:
  ScriptPlayer(Workbench& workbench, ui::Renderer& renderer, ScriptOptions options);

  // Plays the actions in order; throws SessionError naming the action on the first failure.
  void run(const std::vector<ScriptAction>& actions);
  [[nodiscard]] const std::vector<std::filesystem::path>& written() const { return written_; }

 private:
  void step(bool capture = false);
  [[noreturn]] void fail(const ScriptAction& action, const std::string& message) const;
  const WidgetRegistry::Rect& reveal(const ScriptAction& action, const std::string& widget);
  void click(const ScriptAction& action, const std::string& widget);
  void play(const ScriptAction& action);
  void play_set(const ScriptAction& action);
  void play_drag(const ScriptAction& action);
  void wait_until(const ScriptAction& action, const std::function<bool()>& done);

  Workbench& workbench_;
  ui::Renderer& renderer_;
  ScriptOptions options_;
  std::vector<std::filesystem::path> written_;

  // The input of the next frame.
  ImVec2 mouse_;
  bool mouse_down_ = false;
  std::vector<int> keys_down_;
  bool ctrl_ = false, shift_ = false, alt_ = false;
  std::string characters_;
  ui::Image captured_;
};

}  // namespace felis::workbench
