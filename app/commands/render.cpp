// `felis render`: its options. The body draws, so it is in the draw library (draw/render.cpp),
// loaded when the command runs: `felis render --help` and a mistyped option load no GL library.
#include <charconv>
#include <cmath>
#include <memory>

#include "cli_support.hpp"
#include "commands/commands.hpp"
#include "draw/draw_api.hpp"
#include "draw_library.hpp"

namespace felis::app {

void add_render_command(CLI::App& app, Context& context) {
  auto options = std::make_shared<draw::RenderOptions>();
  CLI::App* command = app.add_subcommand(
      "render", "Render a session's result to a PNG (dashboard, robot, figures) or an animation");
  command->add_option("SESSION", options->session_path, "Session file (JSON, or a PNG Felis wrote)")
      ->required();
  command
      ->add_option("-o,--output", options->output,
                   "OUT.png; with --animate a folder of PNG frames, OUT.gif or OUT.mp4")
      ->required();
  command->add_option("--size", options->size, "Image size WIDTHxHEIGHT")->capture_default_str();
  // Checked on the text as typed: 1e400 would otherwise be reported as "inf".
  command->add_option("--time", options->time, "Instant shown [s] (default: the end, T)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            double value = 0.0;
            const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
            if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
              return "expected a number of seconds, got " + shortened(text);
            }
            return {};
          },
          "SECONDS"));
  command
      ->add_option("--view", options->view,
                   "dashboard, robot, torques, angles, euler, rates or convergence")
      ->capture_default_str();
  command->add_option("--ghosts", options->ghosts,
                      "Show the flip as K poses spread over [0, T] in the 3D view (K ≥ 2)");
  command
      ->add_option("--backend", options->backend,
                   "auto (a window when a display works, else headless), window or headless")
      ->capture_default_str();
  command->add_option("--angles", options->angles, "Angle labels: radians (π fractions) or degrees")
      ->check(CLI::IsMember({"radians", "degrees"}));
  command->add_option("--camera", options->camera, "three-quarter, side, front, top or strip")
      ->check(CLI::IsMember({"three-quarter", "side", "front", "top", "strip"}));
  command->add_flag("--animate", options->animate, "Render the motion from 0 to T");
  command->add_option("--fps", options->fps, "Frames per second of motion time (--animate)")
      ->capture_default_str();
  add_set_option(*command, options->settings);
  command->callback([options, &context] { context.draw->api().render(*options, context); });
}

}  // namespace felis::app
