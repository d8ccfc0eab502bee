// `felis study`: studies over many optimisations, each a subcommand in its own file —
// seeds.cpp, penalty.cpp, duration.cpp — with collect (jobs.cpp) for the points --emit-jobs wrote
// and ran elsewhere. Each writes a CSV and a PNG plot (study.hpp).
#include "commands/study/study.hpp"
#include "commands/commands.hpp"

namespace felis::app {

namespace study {

void add_common_study_options(CLI::App* cmd, CommonStudyOptions& options, const std::string& point,
                              const std::string& kind) {
  cmd->add_option("SESSION", options.session_path, "Session file (JSON, or a PNG Felis wrote)")
      ->required();
  options.iterations_option =
      cmd->add_option("--iterations", options.iterations,
                      "PSO iterations per " + point + " (default: optimizer.iterations)")
          ->check(CLI::Range(0, kMaxIterations));
  cmd->add_option(
         "--threads", options.threads,
         (point == "seed" ? "Seeds" : "Points") + std::string(" run at once (0: all cores)"))
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--out", options.out_dir,
                  "Folder for " + kind + ".csv and " + kind + ".png (default: study)");
  cmd->add_option("--emit-jobs", options.emit_jobs,
                  "Write one `felis optimize` command per point to FILE (sessions in FILE.d/) "
                  "instead of running them; `felis study collect FILE.d` gathers the results")
      ->type_name("FILE");
}

}  // namespace study

void add_study_command(CLI::App& app, Context& context) {
  CLI::App* command = app.add_subcommand("study", "Studies over many optimisations: CSV and plot");
  command->require_subcommand(1, 1);
  study::add_seeds_command(*command, context);
  study::add_penalty_command(*command, context);
  study::add_duration_command(*command, context);
  study::add_collect_command(*command, context);
}

}  // namespace felis::app
