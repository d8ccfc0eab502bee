// `felis parameters`: lists the session parameters of the one table (key, default, range, unit),
// the keys `--set` accepts.
#include <memory>

#include "cli_support.hpp"
#include "commands/commands.hpp"
#include "felis/session/parameters.hpp"

namespace felis::app {

void add_parameters_command(CLI::App& app, Context& context) {
  CLI::App* command =
      app.add_subcommand("parameters", "List the session parameters that --set KEY=VALUE accepts");
  command->callback([&context] {
    std::ostream& out = *context.out;
    for (const Parameter& p : parameters()) {
      out << p.key << " = " << format_value(p.default_value) << (p.unit.empty() ? "" : " " + p.unit)
          << "\n    " << p.tooltip << "; expects " << p.expectation()
          << (p.resets_run ? "; starts a new run" : "") << '\n';
    }
  });
}

}  // namespace felis::app
