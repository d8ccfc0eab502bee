// The felis command line: owns the application context, registers the commands and maps every
// error to its exit code (0 ok, 2 bad input, 1 internal error).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands/commands.hpp"
#include "context.hpp"
#include "felis/session.hpp"

int main(int argc, char** argv) {
  felis::app::Context context;
  context.err_is_terminal = ::isatty(STDERR_FILENO) == 1;

  CLI::App app{"Felis: plan how a falling-cat robot rights itself in mid-air", "felis"};
  app.set_version_flag("--version", std::string("felis ") + FELIS_VERSION);
  app.require_subcommand(1, 1);
  felis::app::add_optimize_command(app, context);
  felis::app::add_simulate_command(app, context);
  felis::app::add_validate_command(app, context);
  felis::app::add_parameters_command(app, context);
  felis::app::add_study_command(app, context);
#if FELIS_WITH_UI
  felis::app::add_render_command(app, context);
  felis::app::add_gui_command(app, context);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version exit 0; every other parse error is bad input.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const felis::SessionError& e) {
    std::cerr << "felis: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "felis: internal error: " << e.what() << '\n';
    return 1;
  }
  return context.exit_code;
}
