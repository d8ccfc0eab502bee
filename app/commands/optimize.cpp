// `felis optimize`: runs (or continues) the session's optimiser and writes the updated session.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>

#include "cli_support.hpp"
#include "commands/commands.hpp"
#include "commands/optimize_method.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"

namespace felis::app {

namespace {

struct OptimizeOptions {
  std::string session_path;
  std::string output_path;
  int iterations = 0;
  std::string seed;  // parsed by the parameter table: a 64-bit unsigned integer
  int threads = 0;
  bool restart = false;
  bool json = false;
  std::vector<std::string> settings;
  std::string method;
  CLI::Option* output_option = nullptr;
  CLI::Option* iterations_option = nullptr;
  CLI::Option* seed_option = nullptr;
  CLI::Option* threads_option = nullptr;
};

void print_summary(const Session& session, const OptimizeOptions& options, const OptimizeRun& run,
                   const std::string& output, const Context& context) {
  const int iterations = run.iterations;
  const RunResult& r = *session.result;
  std::ostream& out = *context.out;
  if (options.json) {
    Json summary = Json::object();
    summary["J"] = r.cost;
    summary["energy"] = r.energy;
    summary["terminal_error"] =
        std::vector<double>(r.terminal_error.begin(), r.terminal_error.end());
    summary["xT"] = std::vector<double>(r.final_state.begin(), r.final_state.end());
    summary["iterations"] = r.iterations;
    summary["evaluations"] = r.evaluations;
    summary["seconds"] = r.seconds;
    summary["feasible"] = r.feasible;
    summary["seed"] = session.optimizer.pso.seed;
    summary["output"] = output;
    if (run.report.method != Method::kPso) summary["method"] = report_json(run.report);
    out << summary.dump(2) << '\n';
    return;
  }
  out << format("optimized %s: %d iteration%s of %s (%d in total), %lld evaluations, %.3f s\n",
                options.session_path.c_str(), iterations, iterations == 1 ? "" : "s",
                session.optimizer.method.c_str(), r.iterations,
                static_cast<long long>(r.evaluations), r.seconds);
  std::string headline = format("J = %.2f", r.cost);
  if (is_table_one(session)) headline += format(" (paper: %.2f)", kPaperCost);
  if (!r.feasible) headline += " (infeasible: the best candidate leaves the model's domain)";
  out << headline << '\n';
  out << format("  energy      ∫u·u dt = %.4f\n", r.energy);
  out << format("  terminal    τ‖x(T) − x_f‖² = %.4f\n",
                session.problem.penalty * r.terminal_error.squaredNorm());
  out << "  x(T)           = " << vector_text(r.final_state, 4) << '\n';
  out << "  x(T) − x_f     = " << vector_text(r.terminal_error, 4) << '\n';
  out << "wrote " << output << '\n';
  out << report_text(run.report);
}

// A closed pipe on stdout or stderr (e.g. `felis optimize s.json | head -c1`) made some writes fail
// but not the run: say on stderr, if it is still open, that the session is saved, and exit 141
// (128 + SIGPIPE, what a shell reports for a program a closed pipe ended). An interrupt's code
// wins.
void report_closed_output(const std::string& output, Context& context) {
  context.out->flush();
  const bool out_closed = !*context.out;
  const bool err_closed = !*context.err;
  if (!out_closed && !err_closed) return;
  context.err->clear();
  *context.err << "optimize: " << (out_closed ? "stdout" : "stderr")
               << " is closed (a broken pipe): output was lost, but the session is saved in "
               << output << '\n'
               << std::flush;
  if (context.exit_code == 0) context.exit_code = kClosedPipeExitCode;
}

void run_optimize(const OptimizeOptions& options, Context& context) {
  if (options.output_option->count() > 0 && options.output_path.empty()) {
    throw SessionError("-o", "", "no file name given (leave -o out to write in place)");
  }
  const std::string output =
      options.output_path.empty() ? options.session_path : options.output_path;
  // The file this run replaces is locked while it runs, so two runs on one session cannot lose
  // each other's iterations; when it is the input, the session is read under that lock.
  // Checked before the lock opens it (a link or a FIFO is refused, not opened) and before a long
  // run, so the run does not end in a failed save.
  check_writable(output);
  // A session opened from a PNG is written as JSON elsewhere, never over the picture.
  check_session_output(output);
  std::optional<io::FileLock> lock;
  if (io::file_id(output)) lock.emplace(output, io::kMaxSessionBytes, "a session");
  Session session = lock && io::file_id(options.session_path) == lock->content().id
                        ? parse_session(session_text(lock->content().text, options.session_path),
                                        options.session_path)
                        : load_session(options.session_path);
  const bool has_swarm = session.result && session.result->swarm;
  if (options.seed_option->count() > 0 && has_swarm && !options.restart) {
    throw SessionError(options.session_path, "--seed",
                       "the session holds a swarm at iteration " +
                           std::to_string(session.result->swarm->iteration) + " (seed " +
                           std::to_string(session.optimizer.pso.seed) +
                           "); add --restart to discard it and start again with the new seed");
  }
  if (options.restart) session.result.reset();
  apply_settings(session, options.settings, options.restart);
  if (options.seed_option->count() > 0) {
    try {
      apply_setting(session, "optimizer.pso.seed=" + options.seed);
    } catch (const SessionError& e) {
      throw SessionError("", "--seed", e.message());
    }
  }
  if (!options.method.empty()) apply_setting(session, "optimizer.method=" + options.method);
  // mlsl's units default to optimizer.mlsl.units (optimizer.iterations counts PSO iterations).
  const int iterations = options.iterations_option->count() > 0 ? options.iterations
                         : session.optimizer.method == "mlsl"   ? session.optimizer.mlsl.units
                                                                : session.optimizer.iterations;
  // What is written must load: a session keeps at most kMaxIterations iterations, and within what
  // a load reads: a swarm stores three D × M matrices and the history two numbers an iteration,
  // each at most 26 bytes as written. Refused now, not after a long run whose save would have to
  // refuse it.
  if (session.optimizer.method != "polish") {
    const int stored =
        session.result && session.result->swarm ? session.result->swarm->iteration : 0;
    if (static_cast<long long>(stored) + iterations > kMaxIterations) {
      throw SessionError("--iterations", "",
                         format("the session holds %d iterations; %d more would pass the %d a "
                                "session keeps (start again with --restart)",
                                stored, iterations, kMaxIterations));
    }
    const auto dimension = static_cast<int>(decision_vector(session).size());
    const int particles = session.optimizer.pso.particles;
    const double numbers = 3.0 * dimension * particles + 2.0 * (stored + iterations + 1.0);
    if (numbers * 26.0 > static_cast<double>(io::kMaxSessionBytes)) {
      throw SessionError(
          options.session_path, "/optimizer/pso/particles",
          format("a swarm of %d particles in %d dimensions and a history of %d iterations "
                 "would be written as up to %.0f MiB, more than the %zu MiB a session may hold: "
                 "use fewer particles or knots",
                 particles, dimension, stored + iterations, numbers * 26.0 / (1 << 20),
                 io::kMaxSessionBytes >> 20));
    }
  }

  // From here until the summary is written, signals ask the run to stop and save, and a closed
  // stdout or stderr cannot end felis before the save (see InterruptGuard).
  const InterruptGuard interrupt;
  const std::optional<int> threads =
      options.threads_option->count() > 0 ? std::optional<int>(options.threads) : std::nullopt;
  const std::optional<OptimizeRun> run =
      run_method_optimize(session, options.session_path, iterations, threads, interrupt, context);
  if (!run) {
    *context.err << "optimize: interrupted while initialising the swarm; nothing written ("
                 << options.session_path << " is unchanged)\n"
                 << std::flush;
    context.exit_code = interrupt.exit_code();
    return;
  }
  save_session_atomic(session, output);
  print_summary(session, options, *run, output, context);
  report_closed_output(output, context);
}

}  // namespace

void add_optimize_command(CLI::App& app, Context& context) {
  auto options = std::make_shared<OptimizeOptions>();
  CLI::App* command = app.add_subcommand(
      "optimize",
      "Run the session's optimiser (or continue its stored swarm) and write the updated session");
  command->add_option("SESSION", options->session_path, "Session file (JSON, or a PNG Felis wrote)")
      ->required();
  options->output_option = command->add_option(
      "-o,--output", options->output_path, "Write the updated session here instead of in place");
  options->iterations_option =
      command
          ->add_option("--iterations", options->iterations,
                       "Iterations to run now (default: optimizer.iterations); a stored swarm "
                       "continues for this many more")
          ->check(CLI::Range(0, kMaxIterations));
  options->seed_option =
      command
          ->add_option("--seed", options->seed,
                       "Seed of a new run, 0 to 2^64 - 1 (with a stored swarm: needs --restart)")
          ->type_name("UINT64");
  options->threads_option =
      command
          ->add_option("--threads", options->threads,
                       "Threads for this run (0: all cores); never changes the result")
          ->check(CLI::Range(0, 1024));
  command->add_flag("--restart", options->restart,
                    "Discard the stored swarm and result and start a new run");
  command->add_flag("--json", options->json, "Print a JSON summary on stdout");
  command
      ->add_option("--method", options->method,
                   "pso, polish (gradient-based, from the current controls; continues a stored "
                   "polish) or pso+polish (PSO, then polish its best points); sets "
                   "optimizer.method")
      ->check(CLI::IsMember(optimizer_methods()));
  add_set_option(*command, options->settings);
  command->callback([options, &context] { run_optimize(*options, context); });
}

}  // namespace felis::app
