// `felis study seeds`: the same session optimised from many seeds (in parallel on all cores): J,
// energy, terminal error and time per seed, with min / median / max, as a table, a CSV and a plot.
#include <algorithm>
#include <memory>
#include <sstream>

#include "commands/study/study.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"

namespace felis::app::study {

namespace {

struct StudyOptions : CommonStudyOptions {
  std::string seeds = "1..10";
  std::string method;
};

struct SeedResult {
  std::uint64_t seed = 0;
  double cost = 0.0;      // J of the method
  double pso_cost = 0.0;  // J of the PSO phase alone (pso, pso+polish)
  double energy = 0.0;
  double terminal = 0.0;   // τ‖x(T) − x_f‖²
  double max_error = 0.0;  // max_i |x_i(T) − x_f,i|
  std::int64_t evaluations = 0;
  double seconds = 0.0;
};

std::vector<std::uint64_t> parse_seed_range(const std::string& text) {
  const std::size_t dots = text.find("..");
  const auto number = [&](const std::string& part) -> std::uint64_t {
    if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos ||
        part.size() > 19) {
      throw SessionError("", "--seeds",
                         "expected a..b with seeds in [0, 10^19), got '" + shortened(text) + "'");
    }
    return std::stoull(part);
  };
  const std::uint64_t first = number(text.substr(0, dots));
  const std::uint64_t last = dots == std::string::npos ? first : number(text.substr(dots + 2));
  if (last < first || last - first >= 100000) {
    throw SessionError(
        "", "--seeds",
        "expected a..b with a <= b and at most 100000 seeds, got '" + shortened(text) + "'");
  }
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t s = first; s <= last; ++s) seeds.push_back(s);
  return seeds;
}

// J per seed, log scale: the method, the PSO alone before it, and the paper's J for Table I.
ui::PlotSpec seeds_plot(const std::vector<SeedResult>& results, const std::string& method,
                        bool with_pso, const Session& base) {
  ui::PlotSpec spec;
  spec.title = "J per seed: " + method;
  spec.x_label = "seed";
  spec.y_label = "J";
  spec.y_scale = ui::AxisScale::kLog;
  ui::PlotSeries best{method, {}, {}, ui::rgba(200, 60, 40, 255), 2.0f, false, true, true};
  ui::PlotSeries pso{"PSO alone", {}, {}, ui::rgba(60, 90, 200, 255), 2.0f, false, true, true};
  for (const SeedResult& r : results) {
    best.x.push_back(static_cast<double>(r.seed));
    best.y.push_back(r.cost);
    pso.x.push_back(static_cast<double>(r.seed));
    pso.y.push_back(r.pso_cost);
  }
  if (with_pso && method != "pso") spec.series.push_back(pso);
  spec.series.push_back(best);
  if (is_table_one(base)) {
    spec.targets.push_back({kPaperCost, "paper 64.81", ui::rgba(90, 90, 90, 255)});
  }
  return spec;
}

SeedResult seed_row(const Session& point, const MethodState& state, double seconds) {
  const FlipProblem problem = make_problem(point);
  const MethodBest best = best_of(state);
  const Evaluation e = problem.evaluate(best.decision);
  SeedResult r;
  r.seconds = seconds;
  r.seed = point.optimizer.pso.seed;
  r.cost = e.cost;
  r.pso_cost = state.swarm.empty() ? e.cost : state.swarm.global_best_cost;
  r.energy = e.energy;
  r.terminal = point.problem.penalty * e.terminal_error.squaredNorm();
  r.max_error = e.terminal_error.cwiseAbs().maxCoeff();
  r.evaluations = state.swarm.evaluations;
  for (const PolishState& p : state.polishes) r.evaluations += p.evaluations;
  return r;
}

void report_seeds(const std::vector<SeedResult>& results, const Session& base,
                  const std::string& headline, const std::filesystem::path& dir, Context& context) {
  const Method method = parse_method(base.optimizer.method);
  std::ostringstream csv;
  csv << "seed,J,J_pso,energy,terminal_penalty,max_terminal_error,evaluations,seconds\n";
  csv.precision(17);
  for (const SeedResult& r : results) {
    csv << r.seed << ',' << r.cost << ',' << r.pso_cost << ',' << r.energy << ',' << r.terminal
        << ',' << r.max_error << ',' << r.evaluations << ',' << r.seconds << '\n';
  }
  // Committed after the plot: a plot that cannot be written (a full disk) leaves no new CSV.
  io::AtomicFile csv_file(dir / "seeds.csv");
  csv_file.write(csv.str());

  std::ostream& out = *context.out;
  const bool with_pso = method != Method::kPolish;
  out << headline;
  out << "  seed          J    J (PSO alone)     energy   max|x(T)-x_f|   time [s]\n";
  for (const SeedResult& r : results) {
    out << format("  %4llu %10.4f %16.4f %10.4f %15.3g %10.3f\n",
                  static_cast<unsigned long long>(r.seed), r.cost, r.pso_cost, r.energy,
                  r.max_error, r.seconds);
  }
  const auto stats = [&](const char* name, double SeedResult::*field) {
    std::vector<double> v;
    for (const SeedResult& r : results) v.push_back(r.*field);
    out << format("  %-14s min %.4f  median %.4f  max %.4f\n", name,
                  *std::min_element(v.begin(), v.end()), median(v),
                  *std::max_element(v.begin(), v.end()));
  };
  stats("J", &SeedResult::cost);
  if (with_pso && method != Method::kPso) stats("J, PSO alone", &SeedResult::pso_cost);
  stats("energy", &SeedResult::energy);
  stats("time [s]", &SeedResult::seconds);
  if (is_table_one(base)) out << format("  (paper: J = %.2f from one run)\n", kPaperCost);
  write_figure(seeds_plot(results, to_string(method), with_pso, base), dir / "seeds.png", base,
               context);
  csv_file.commit();
  out << "wrote " << (dir / "seeds.csv").string() << '\n';
}

void run_seeds_study(const StudyOptions& options, Context& context) {
  Session session = load_session(options.session_path);
  if (!options.method.empty()) apply_setting(session, "optimizer.method=" + options.method);
  session.result.reset();
  if (options.iterations_option->count() > 0) session.optimizer.iterations = options.iterations;
  const std::vector<std::uint64_t> seeds = parse_seed_range(options.seeds);
  const MethodSettings base = method_settings(session, options.session_path);
  std::vector<Session> points(seeds.size(), session);
  for (std::size_t i = 0; i < seeds.size(); ++i) points[i].optimizer.pso.seed = seeds[i];
  validate_points(points, options.session_path);
  if (!options.emit_jobs.empty()) {
    emit_jobs(options.emit_jobs, "seeds", session, points, Json::object(),
              inputs_of({options.session_path}), context);
    return;
  }
  check_figure_writer();
  const OutFolder dir(options.out_dir, "seeds.csv", inputs_of({options.session_path}));
  const InterruptGuard interrupt;
  announce_points("seeds", seeds.size(), options.threads, context);
  std::vector<SeedResult> results(seeds.size());
  const PointsRun run = run_points(
      seeds.size(), options.threads, interrupt.stop_flag(),
      [&](std::size_t i) {
        const std::optional<PointRun> point =
            run_point(points[i], options.session_path, interrupt.stop_flag());
        if (point) results[i] = seed_row(points[i], point->state, point->seconds);
        return point.has_value();
      },
      [&](std::size_t i, std::size_t finished) {
        *context.err << format("study seeds: %zu of %zu points done (seed %llu: J = %.4f)\n",
                               finished, seeds.size(), static_cast<unsigned long long>(seeds[i]),
                               results[i].cost);
      });
  const std::vector<SeedResult> finished = run.kept(results);
  if (!report_interruption("seeds", run, finished.size(), seeds.size(), interrupt, context)) {
    return;
  }
  report_seeds(finished, session,
               format("study seeds %s: %s, %zu seeds, %d PSO iterations each, %d threads\n",
                      options.session_path.c_str(), to_string(base.method), finished.size(),
                      uses_pso(base.method) ? session.optimizer.iterations : 0, run.threads),
               dir.path(), context);
}

}  // namespace

void collect_seeds(const CollectedStudy& study, Context& context) {
  const OutFolder out(study.out_dir, "seeds.csv", study.inputs);
  std::vector<SeedResult> results;
  for (const CollectedPoint& p : study.points) {
    results.push_back(seed_row(p.session, p.state, p.seconds));
  }
  const Method method = parse_method(study.base.optimizer.method);
  report_seeds(results, study.base,
               format("study seeds, %s: %s, %zu seeds, %d PSO iterations each\n",
                      study.source.c_str(), to_string(method), results.size(),
                      uses_pso(method) ? study.base.optimizer.iterations : 0),
               out.path(), context);
}

void add_seeds_command(CLI::App& study, Context& context) {
  auto options = std::make_shared<StudyOptions>();
  CLI::App* seeds = study.add_subcommand(
      "seeds",
      "Optimise the session from each seed (in parallel): J, energy, terminal error, time");
  add_common_study_options(seeds, *options, "seed", "seeds");
  seeds->add_option("--seeds", options->seeds, "Seeds a..b (default 1..10)");
  seeds
      ->add_option("--method", options->method,
                   "pso, polish or pso+polish (default: the session's)")
      ->check(CLI::IsMember(optimizer_methods()));
  seeds->callback([options, &context] { run_seeds_study(*options, context); });
}

}  // namespace felis::app::study
