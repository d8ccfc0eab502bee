// The felis commands: each lives in its own file and registers itself on the application with one
// call from main.cpp.
#pragma once

#include <CLI/CLI.hpp>

#include "context.hpp"

namespace felis::app {

void add_optimize_command(CLI::App& app, Context& context);
void add_simulate_command(CLI::App& app, Context& context);
void add_validate_command(CLI::App& app, Context& context);
void add_parameters_command(CLI::App& app, Context& context);
void add_study_command(CLI::App& app, Context& context);
void add_render_command(CLI::App& app, Context& context);
void add_gui_command(CLI::App& app, Context& context);
void add_serve_command(CLI::App& app, Context& context);

}  // namespace felis::app
