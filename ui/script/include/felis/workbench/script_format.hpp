// The format of workbench scripts (`felis gui SESSION --headless --script SCRIPT.json`): a JSON
// list of UI actions, read and checked here with no display library, so that the reader can be
// fuzzed and tested on its own. The player that replays them is felis/workbench/script.hpp.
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

#include "felis/session/parameters.hpp"
#include "felis/ui/keys.hpp"

namespace felis::workbench {

// Keys are the UI's key codes (felis/ui/keys.hpp).
namespace keys = ::felis::ui::keys;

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
  int count = 0;         // frames: 1..kMaxScriptFrames; wait_iterations: 1..kMaxScriptIterations
  int key = 0;           // key: index in ImGuiIO::KeysDown (keys above)
  bool ctrl = false, shift = false, alt = false;
};

// "frames" lets the UI settle for a few frames: 10,000 are a minute or more of drawing headless,
// and a run is waited for with "wait" or "wait_iterations". 10^7 frames played for about 16 h.
inline constexpr int kMaxScriptFrames = 10'000;
// A run has at most 10,000,000 iterations (optimizer.iterations); more could never be waited for.
inline constexpr int kMaxScriptIterations = kMaxIterations;

// Reads and checks a script; errors are SessionError(source, "/3/set", "unknown parameter …").
std::vector<ScriptAction> parse_script(std::string_view text, const std::string& source);
std::vector<ScriptAction> load_script(const std::filesystem::path& path);

}  // namespace felis::workbench
