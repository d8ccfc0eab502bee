// The felis command line: owns the application context, registers the commands and maps every
// error to its exit code (0 ok, 2 bad input, 1 internal error).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "commands/commands.hpp"
#include "context.hpp"
#include "draw_library.hpp"
#include "felis/session/parameters.hpp"
#include "felis/session/session.hpp"

namespace {

// A command-line error as one line: CLI11's reason, prefixed with the command it is about, an
// unknown command named with the nearest known one, and where the usage is.
std::string argument_error(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  std::vector<std::string> commands;
  for (const CLI::App* command : app.get_subcommands([](const CLI::App*) { return true; })) {
    commands.push_back(command->get_name());
  }
  const std::string first = argc > 1 ? argv[1] : "";
  const bool is_command = std::find(commands.begin(), commands.end(), first) != commands.end();
  if (!is_command && !first.empty() && first.front() != '-') {
    const std::string near = felis::nearest_key(first, commands);
    std::string known;
    for (const std::string& name : commands) known += (known.empty() ? "" : ", ") + name;
    return "unknown command \"" + first + "\" (" +
           (near.empty() ? "commands: " + known : "did you mean \"" + near + "\"?") + ")";
  }
  if (is_command) return first + ": " + e.what() + " (felis " + first + " --help shows its usage)";
  return std::string(e.what()) + " (felis --help shows the usage)";
}

}  // namespace

int main(int argc, char** argv) {
  felis::app::Context context;
  felis::app::DrawLibrary draw_library;
  context.draw = &draw_library;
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
  felis::app::add_serve_command(app, context);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version exit 0; every other parse error is bad input, told on one line.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "felis: error: " << argument_error(app, e, argc, argv) << '\n';
    return 2;
  } catch (const felis::SessionError& e) {
    std::cerr << "felis: error: " << e.what() << '\n';
    return 2;
  } catch (const felis::app::DrawLibraryError& e) {
    // An installation problem, not bad input and not a bug: said as it is, exit 1.
    std::cerr << "felis: error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "felis: internal error: " << e.what() << '\n';
    return 1;
  }
  return context.exit_code;
}
