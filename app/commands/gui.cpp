// `felis gui [SESSION]`: its options. The body draws, so it is in the draw library (draw/gui.cpp),
// loaded when the command runs.
#include <memory>

#include "commands/commands.hpp"
#include "draw/draw_api.hpp"
#include "draw_library.hpp"

namespace felis::app {

void add_gui_command(CLI::App& app, Context& context) {
  auto options = std::make_shared<draw::GuiOptions>();
  options->presets_dir = FELIS_PRESETS_DIR;
  CLI::App* command = app.add_subcommand(
      "gui", "The interactive workbench: edit, optimise, watch and save a session");
  command->add_option("SESSION", options->session_path,
                      "Session file to open, or a PNG Felis wrote (default: Table I with zero "
                      "controls)");
  command->add_option("--backend", options->backend,
                      "auto (a window when a display is there, else headless), window or headless");
  command->add_flag("--headless", options->headless, "Same as --backend headless");
  command->add_option("--script", options->script_path,
                      "JSON list of UI actions to replay (set, click, drag_knot, wait, "
                      "wait_iterations, snapshot, save, frames, key)");
  command->add_option(
      "--out", options->out_dir,
      "Directory for the script's snapshots and saves: every file it writes stays inside");
  command->add_option("--size", options->size, "Window or frame size WIDTHxHEIGHT")
      ->capture_default_str();
  command
      ->add_option("--scale", options->scale,
                   "UI scale, 0.8 to 3 (default: the session's, else 1; Ctrl+= and Ctrl+- change "
                   "it)")
      ->check(CLI::Range(0.8, 3.0));
  command->add_option("--presets", options->presets_dir, "Folder of preset sessions for New")
      ->capture_default_str();
  CLI::Option* recent =
      command->add_option("--recent", options->recent_file,
                          "File that remembers recent sessions (default: ~/.config/felis/…)");
  command->callback([options, recent, &context] {
    options->recent_given = recent->count() > 0;
    context.draw->api().gui(*options, context);
  });
}

}  // namespace felis::app
