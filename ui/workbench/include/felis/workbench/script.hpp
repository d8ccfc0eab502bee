// The script player for `felis gui SESSION --headless --script SCRIPT.json --out DIR`: actions
// (felis/workbench/script_format.hpp) replayed against the real widgets through ImGui's input
// (mouse position and button, keys, typed characters), producing PNGs and sessions in DIR.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "felis/ui/backend.hpp"
#include "felis/workbench/script_format.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::ui {
class Renderer;
}

namespace felis::workbench {

struct ScriptOptions {
  std::filesystem::path out_dir;   // created when missing
  double timeout_seconds = 600.0;  // a run() that takes longer fails, whatever its actions
  std::string source;              // the script's name in messages
};

// The files the snapshot and save actions name, before anything is written: each must resolve
// inside out_dir (after `..` and symlinks), none may be the script's file (when given), and no two
// may be the same file (the first would be lost). Throws SessionError naming the action.
void check_script_outputs(const std::vector<ScriptAction>& actions, const ScriptOptions& options,
                          const std::filesystem::path& script = {});

class ScriptPlayer {
 public:
  // Confines the workbench's writes to options.out_dir (Workbench::confine_writes): every file a
  // script writes, through an action or through the widgets, stays inside it.
  ScriptPlayer(Workbench& workbench, ui::Renderer& renderer, ScriptOptions options);

  // Plays the actions in order; throws SessionError naming the action on the first failure
  // (including a save through the widgets that failed or would have left out_dir), and on the
  // first frame of an action after timeout_seconds from the start of the run.
  void run(const std::vector<ScriptAction>& actions);
  // Every file written so far (snapshots, sessions, the recent list), each once, first write first.
  [[nodiscard]] const std::vector<std::filesystem::path>& written() const { return written_; }

 private:
  void step(bool capture = false);
  [[noreturn]] void fail(const ScriptAction& action, const std::string& message) const;
  const WidgetRegistry::Rect& reveal(const ScriptAction& action, const std::string& widget);
  // Input goes into the renderer's queue (felis/ui/input.hpp), a frame's worth per step().
  void click(const ScriptAction& action, const std::string& widget);
  void leave();  // the pointer leaves the window from the next frame on
  void play(const ScriptAction& action);
  void play_set(const ScriptAction& action);
  void play_drag(const ScriptAction& action);
  void wait_until(const std::function<bool()>& done);
  // Takes up what the workbench wrote during the action, and fails it on a failed write.
  void collect_writes(const ScriptAction& action);
  void note_written(const std::filesystem::path& path);

  Workbench& workbench_;
  ui::Renderer& renderer_;
  ScriptOptions options_;
  OutDir out_;
  std::vector<std::filesystem::path> written_;
  std::vector<std::filesystem::path> written_resolved_;  // the same files, resolved
  // The action being played (null between actions) and when the run began: every frame of an
  // action counts against the script's time limit, so no action outlasts it.
  const ScriptAction* playing_ = nullptr;
  std::chrono::steady_clock::time_point started_;

  ui::Image captured_;
};

}  // namespace felis::workbench
