// `felis serve [SESSION]`: its options. The body draws (off-screen), so it is in the draw library
// (draw/serve.cpp), loaded when the command runs.
#include <memory>

#include "commands/commands.hpp"
#include "draw/draw_api.hpp"
#include "draw_library.hpp"

namespace felis::app {

void add_serve_command(CLI::App& app, Context& context) {
  auto options = std::make_shared<draw::ServeOptions>();
  options->presets_dir = FELIS_PRESETS_DIR;
  CLI::App* command = app.add_subcommand(
      "serve",
      "The workbench in a browser: serves it headless on 127.0.0.1 and prints the URL to open");
  command->add_option("SESSION", options->session_path,
                      "Session file to open, or a PNG Felis wrote (default: Table I with zero "
                      "controls)");
  command->add_option("--port", options->port, "TCP port (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  command
      ->add_option("--bind", options->bind,
                   "Address to listen on; anything but loopback makes the workbench reachable "
                   "from the network (prefer ssh -L)")
      ->capture_default_str();
  command
      ->add_option("--root", options->root,
                   "Folder the page may open and save in: paths that leave it are refused")
      ->capture_default_str();
  command
      ->add_option("--scale", options->scale, "UI scale, 0.8 to 3 (default: the session's, else 1)")
      ->check(CLI::Range(0.8, 3.0));
  command
      ->add_option("--max-connections", options->max_connections,
                   "Connections open at once (pages, downloads, uploads)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  command
      ->add_option("--idle-timeout", options->idle_timeout,
                   "Seconds a page may stay silent (it answers pings) before it is dropped")
      ->check(CLI::Range(5.0, 86400.0))
      ->capture_default_str();
  command->add_option("--jpeg-quality", options->jpeg_quality, "Quality of the frames, 30 to 100")
      ->check(CLI::Range(30, 100))
      ->capture_default_str();
  command->add_option("--presets", options->presets_dir, "Folder of preset sessions for New")
      ->capture_default_str();
  command->callback([options, &context] { context.draw->api().serve(*options, context); });
}

}  // namespace felis::app
