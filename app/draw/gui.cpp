// `felis gui [SESSION]`'s body, in the draw library: the interactive workbench in a window, or
// headless driven by a script of UI actions (--headless --script SCRIPT.json --out DIR). Its
// options are registered by commands/gui.cpp.
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "cli_support.hpp"
#include "draw/commands.hpp"
#include "felis/io/png_text.hpp"
#include "felis/session/files.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/out_dir.hpp"
#include "felis/workbench/script.hpp"
#include "felis/workbench/window_loop.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::app::draw {

namespace {

std::pair<int, int> parse_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0;
  char rest = 0;
  // Below the minimum window some text would not fit (view_settings.hpp).
  constexpr int kMinW = static_cast<int>(workbench::kMinWindowWidth);
  constexpr int kMinH = static_cast<int>(workbench::kMinWindowHeight);
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < kMinW ||
      h < kMinH || w > 8192 || h > 8192) {
    throw SessionError("", "--size",
                       "expected WIDTHxHEIGHT within " + std::to_string(kMinW) + "x" +
                           std::to_string(kMinH) + " … 8192x8192, got \"" + text + "\"");
  }
  return {w, h};
}

// $XDG_CONFIG_HOME/felis/recent-sessions.txt, or ~/.config/…; empty without either variable.
std::filesystem::path default_recent_file() {
  if (const char* config = std::getenv("XDG_CONFIG_HOME"); config != nullptr && *config != '\0') {
    return std::filesystem::path(config) / "felis" / "recent-sessions.txt";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return std::filesystem::path(home) / ".config" / "felis" / "recent-sessions.txt";
  }
  return {};
}

// A script writes only inside --out: the folder must be one (or not exist yet), and the recent
// list, which each save rewrites, must be inside it.
void check_out_dir(const GuiOptions& options) {
  const std::filesystem::path out = options.out_dir;
  std::error_code ec;
  if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec)) {
    throw SessionError("", "--out", out.string() + " is not a folder");
  }
  if (std::filesystem::is_symlink(std::filesystem::symlink_status(out, ec)) &&
      !std::filesystem::exists(out, ec)) {
    throw SessionError("", "--out",
                       out.string() + " is a symlink to " +
                           std::filesystem::read_symlink(out, ec).string() +
                           ", which does not exist");
  }
  if (options.recent_given && !options.recent_file.empty()) {
    if (std::string why = workbench::OutDir(out).outside(options.recent_file); !why.empty()) {
      throw SessionError("", "--recent", why + ": a script writes only inside --out");
    }
  }
}

}  // namespace

void run_gui(const GuiOptions& options, const Context& context) {
  ui::BackendKind kind;
  try {
    kind = ui::parse_backend(options.backend);
  } catch (const std::invalid_argument& e) {
    throw SessionError("", "--backend", e.what());
  }
  if (options.headless) {
    if (kind == ui::BackendKind::kWindow) {
      throw SessionError("", "--headless", "contradicts --backend window");
    }
    kind = ui::BackendKind::kHeadless;
  }
  const bool scripted = !options.script_path.empty();
  if (scripted && options.out_dir.empty()) {
    throw SessionError("", "--script", "needs --out DIR for the snapshots and sessions it writes");
  }
  if (!scripted && !options.out_dir.empty()) {
    throw SessionError("", "--out", "is only used with --script");
  }
  if (!scripted && kind == ui::BackendKind::kHeadless) {
    throw SessionError("", "--headless",
                       "without a window there is nothing to interact with: give --script "
                       "SCRIPT.json --out DIR (or use `felis render` for pictures)");
  }
  const auto [width, height] = parse_size(options.size);

  // Everything that can be wrong with the input is checked before a window opens.
  Session session;
  std::filesystem::path session_path;
  if (!options.session_path.empty()) {
    session_path = options.session_path;
    session = load_session(session_path);
  }
  std::vector<workbench::ScriptAction> actions;
  workbench::ScriptOptions script_options;
  if (scripted) {
    actions = workbench::load_script(options.script_path);
    script_options.out_dir = options.out_dir;
    script_options.source = options.script_path;
    check_out_dir(options);
    workbench::check_script_outputs(actions, script_options, options.script_path);
  }

  ui::RendererOptions renderer_options;
  renderer_options.backend.kind = kind;
  renderer_options.backend.width = width;
  renderer_options.backend.height = height;
  renderer_options.backend.title = "Felis workbench";
  renderer_options.backend.min_width = static_cast<int>(workbench::kMinWindowWidth);
  renderer_options.backend.min_height = static_cast<int>(workbench::kMinWindowHeight);
  // A script drives the widgets itself; a person uses the window's mouse and keyboard.
  renderer_options.interactive = !scripted;
  std::optional<ui::Renderer> renderer;
  try {
    renderer.emplace(renderer_options);
  } catch (const std::runtime_error& e) {
    throw SessionError("", "--backend " + options.backend, e.what());
  }
  *context.err << "felis gui: " << renderer->backend_reason() << '\n';
  if (!scripted && renderer->backend().is_headless()) {
    throw SessionError("", "--backend " + options.backend,
                       "there is no display to show the workbench on (" +
                           renderer->backend_reason() +
                           "): run it under a display (e.g. xvfb-run), or give --script "
                           "SCRIPT.json --out DIR");
  }

  workbench::WorkbenchOptions wb_options;
  wb_options.presets_dir = options.presets_dir;
  if (options.recent_given) {
    wb_options.recent_file = options.recent_file;
  } else if (!scripted) {
    wb_options.recent_file = default_recent_file();
  }
  wb_options.window = !scripted && !renderer->backend().is_headless();
  // Autosave and recovery (recovery.hpp) in the window; a script's run is reproducible and writes
  // only what it says.
  wb_options.recovery.enabled = wb_options.window;
  wb_options.recovery.folder = workbench::default_recovery_folder();
  workbench::Workbench bench(*renderer, wb_options);
  // A session from a PNG opens as a new, unsaved one: Save asks for a name (Save as) instead of
  // writing JSON over the picture.
  std::filesystem::path document_path = session_path;
  if (!session_path.empty() && io::is_png_file(session_path)) {
    document_path.clear();
    *context.err << "felis gui: " << session_path.string()
                 << " is a picture: its session opens unsaved (Save as writes it as JSON; the "
                    "picture is left as it is)\n";
  }
  bench.open(std::move(session), document_path);
  if (options.scale > 0.0) bench.set_scale(options.scale);

  if (!bench.recent_files().warning().empty()) {
    *context.err << "felis gui: warning: " << bench.recent_files().warning() << '\n';
  }

  if (scripted) {
    workbench::ScriptPlayer player(bench, *renderer, script_options);
    if (!document_path.empty() && bench.path() != document_path) {
      *context.err << "felis gui: the script's Save writes " << bench.path().string()
                   << " (a script writes only inside --out; " << session_path.string()
                   << " is left as it is)\n";
    }
    auto report = [&] {
      for (const auto& path : player.written()) *context.out << "wrote " << path.string() << '\n';
    };
    try {
      player.run(actions);
    } catch (...) {
      report();  // the files written before the failure are there: say which
      throw;
    }
    report();
    return;
  }
  workbench::run_window_loop(bench);
}

}  // namespace felis::app::draw
