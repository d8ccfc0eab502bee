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

class ScriptPlayer {
 public:
  ScriptPlayer(Workbench& workbench, ui::Renderer& renderer, ScriptOptions options);

  // Plays the actions in order; throws SessionError naming the action on the first failure, and
  // on the first frame of an action after timeout_seconds from the start of the run.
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
  void wait_until(const std::function<bool()>& done);

  Workbench& workbench_;
  ui::Renderer& renderer_;
  ScriptOptions options_;
  std::vector<std::filesystem::path> written_;
  // The action being played (null between actions) and when the run began: every frame of an
  // action counts against the script's time limit, so no action outlasts it.
  const ScriptAction* playing_ = nullptr;
  std::chrono::steady_clock::time_point started_;

  // The input of the next frame.
  ImVec2 mouse_;
  bool mouse_down_ = false;
  std::vector<int> keys_down_;
  bool ctrl_ = false, shift_ = false, alt_ = false;
  std::string characters_;
  ui::Image captured_;
};

}  // namespace felis::workbench
