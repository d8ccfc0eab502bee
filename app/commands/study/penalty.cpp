// `felis study penalty`: energy against terminal error as the penalty τ of eq. 9 varies
// (log-spaced), next to the optimum of the hard-constraint problem x(T) = x_f, as a table, a CSV
// and a plot.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>

#include "commands/study/continuation.hpp"
#include "commands/study/study.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"

namespace felis::app::study {

namespace {

struct PenaltyOptions : CommonStudyOptions {
  std::string tau = "10..10000";
  int steps = 7;
  std::string method;
  bool no_continuation = false;
};

struct PenaltyPoint {
  double tau = 0.0;
  double cost = 0.0;
  double energy = 0.0;
  double error_norm = 0.0;  // ‖x(T) − x_f‖
  double max_error = 0.0;   // max_i |x_i(T) − x_f,i|
  Eigen::VectorXd decision;
  double from_tau = 0.0;          // > 0: the neighbouring τ whose optimum, re-polished, led here
  double independent_cost = 0.0;  // J of the point's own run, before the continuation
  double independent_energy = 0.0;
  double independent_error = 0.0;  // its ‖x(T) − x_f‖
  int continued = 0;               // continuation candidates tried here
};

// "a..b" with 0 < a <= b → the `steps` values a·(b/a)^(k/(steps−1)), log-spaced.
std::vector<double> parse_tau_range(const std::string& text, int steps) {
  const std::size_t dots = text.find("..");
  const auto number = [&](const std::string& part) {
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v) || v <= 0.0) {
      throw SessionError("", "--tau",
                         "expected a..b with numbers 0 < a <= b, got '" + shortened(text) + "'");
    }
    return v;
  };
  const double a = number(text.substr(0, dots));
  const double b = dots == std::string::npos ? a : number(text.substr(dots + 2));
  if (b < a) throw SessionError("", "--tau", "expected a <= b, got '" + shortened(text) + "'");
  std::vector<double> out;
  for (int k = 0; k < steps; ++k) {
    out.push_back(steps == 1 ? a : a * std::pow(b / a, static_cast<double>(k) / (steps - 1)));
  }
  return out;
}

PenaltyPoint penalty_row_at(const Session& point, const Eigen::VectorXd& decision) {
  const FlipProblem problem = make_problem(point);
  const Evaluation e = problem.evaluate(decision);
  PenaltyPoint p;
  p.tau = point.problem.penalty;
  p.cost = e.cost;
  p.energy = e.energy;
  p.error_norm = e.terminal_error.norm();
  p.max_error = e.terminal_error.cwiseAbs().maxCoeff();
  p.decision = decision;
  p.independent_cost = p.cost;
  p.independent_energy = p.energy;
  p.independent_error = p.error_norm;
  return p;
}

PenaltyPoint penalty_row(const Session& point, const MethodState& state) {
  return penalty_row_at(point, best_of(state).decision);
}

// Continuation along τ (continuation.hpp): each τ's optimum is polished again (L-BFGS on J) from
// its neighbouring τ's optima, and the lower J kept. `points` are in order of τ.
std::optional<ContinuationStats> continue_penalties(std::vector<PenaltyPoint>& points,
                                                    const std::vector<Session>& sessions,
                                                    int threads, const std::atomic<bool>* stop,
                                                    Context& context) {
  if (points.size() < 2) return std::nullopt;
  *context.err << format("study penalty: continuation along tau over %zu points\n", points.size());
  std::vector<std::vector<PenaltyPoint>> tried(points.size());
  const ContinuationStats stats = continue_along<PenaltyPoint>(
      points, chain_neighbours(1, points.size(), false), threads, stop,
      [&](std::size_t i, std::size_t, const PenaltyPoint& from) -> std::optional<PenaltyPoint> {
        const FlipProblem problem = make_problem(sessions[i]);
        PolishSettings settings = method_settings(sessions[i]).polish;
        settings.algorithm = PolishAlgorithm::kLbfgs;
        const Polish polish(settings);
        PolishState polished = polish.initialize(problem, from.decision);
        polish.run_to_convergence(problem, polished);
        if (!polished.feasible) return std::nullopt;
        PenaltyPoint row = penalty_row_at(sessions[i], polished.point);
        row.from_tau = from.tau;
        row.independent_cost = points[i].independent_cost;
        row.independent_energy = points[i].independent_energy;
        row.independent_error = points[i].independent_error;
        return row;
      },
      [](const PenaltyPoint& a, const PenaltyPoint& b) {
        return a.cost < b.cost * (1.0 - kContinuationMargin);
      },
      &tried);
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].continued = static_cast<int>(tried[i].size());
  }
  return stats;
}

// Whether the continuation re-polishes the points of a study run with this method: every method
// that ends with the exact-gradient L-BFGS (the polish, or mlsl's local searches).
bool repolishes(Method method) {
  return uses_polish(method) || method == Method::kMlsl;
}

// The headline's words for the continuation.
std::string continuation_text(const std::optional<ContinuationStats>& stats, Method method) {
  if (!stats) {
    return repolishes(method) ? "no continuation" : "no continuation (the method does not polish)";
  }
  return format("continuation along tau: %d wave%s, %zu candidates, %zu better%s", stats->waves,
                stats->waves == 1 ? "" : "s", stats->tries, stats->improved,
                stats->stopped ? ", stopped by a signal" : "");
}

// Whether J and the energy grow with τ (they must for exact optima: J_τ'(x) ≥ J_τ(x) for τ' > τ,
// and the energy by the exchange argument of the penalty method), said in one line.
std::string monotone_line(const std::vector<PenaltyPoint>& points) {
  std::size_t cost_drops = 0;
  std::size_t energy_drops = 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    cost_drops += points[i].cost < points[i - 1].cost ? 1 : 0;
    energy_drops += points[i].energy < points[i - 1].energy ? 1 : 0;
  }
  return format(
      "  as tau grows: J %s, energy %s\n",
      cost_drops == 0 ? "never falls" : format("falls %zu times", cost_drops).c_str(),
      energy_drops == 0 ? "never falls" : format("falls %zu times", energy_drops).c_str());
}

// The hard constraint x(T) = x_f (SLSQP from the soft optimum nearest to it, the largest τ), then
// the CSV, the table and the plot.
void report_penalty(const std::vector<PenaltyPoint>& points, const Session& session,
                    const std::string& headline, const std::filesystem::path& dir,
                    Context& context) {
  const FlipProblem problem = make_problem(session);
  PolishSettings hard_settings = session.optimizer.polish;
  hard_settings.algorithm = PolishAlgorithm::kConstrained;
  const Polish hard(hard_settings);
  PolishState constrained = hard.initialize(problem, points.back().decision);
  hard.run_to_convergence(problem, constrained);

  std::ostringstream csv;
  csv.precision(17);
  csv << "tau,J,energy,terminal_error_norm,max_terminal_error,from_tau,independent_J,continued\n";
  for (const PenaltyPoint& p : points) {
    csv << p.tau << ',' << p.cost << ',' << p.energy << ',' << p.error_norm << ',' << p.max_error
        << ',' << p.from_tau << ',' << p.independent_cost << ',' << p.continued << '\n';
  }
  const Evaluation c = problem.evaluate(constrained.point);
  csv << "inf," << c.energy << ',' << c.energy << ',' << c.terminal_error.norm() << ','
      << constrained.constraint_violation << ",0," << c.energy << ",0\n";
  // Committed after the plot: a plot that cannot be written (a full disk) leaves no new CSV.
  io::AtomicFile csv_file(dir / "penalty.csv");
  csv_file.write(csv.str());

  std::ostream& out = *context.out;
  out << headline;
  out << "         tau          J     energy   |x(T)-x_f|   max|x(T)-x_f|   from tau   J of its "
         "own "
         "run\n";
  for (const PenaltyPoint& p : points) {
    const std::string from = p.from_tau > 0.0 ? format("%9.4g", p.from_tau) : "        -";
    out << format("  %10.4g %10.4f %10.4f %12.4g %15.4g  %s  %15.4f\n", p.tau, p.cost, p.energy,
                  p.error_norm, p.max_error, from.c_str(), p.independent_cost);
  }
  out << monotone_line(points);
  out << format("  x(T) = x_f (slsqp): energy %.4f, constraint violation %.3g (%s)\n",
                constrained.energy, constrained.constraint_violation, constrained.status.c_str());
  ui::PlotSpec spec;
  spec.title = "Energy against terminal error as tau varies (eq. 9)";
  spec.x_label = "|x(T) - x_f|";
  spec.y_label = "energy";
  ui::PlotSeries soft{"soft penalty, tau " + format("%.3g", points.front().tau) + " .. " +
                          format("%.3g", points.back().tau),
                      {},
                      {},
                      ui::rgba(200, 60, 40, 255),
                      2.0f,
                      true,
                      true,
                      true};
  std::vector<const PenaltyPoint*> by_error;
  for (const PenaltyPoint& p : points) by_error.push_back(&p);
  std::stable_sort(
      by_error.begin(), by_error.end(),
      [](const PenaltyPoint* a, const PenaltyPoint* b) { return a->error_norm < b->error_norm; });
  for (const PenaltyPoint* p : by_error) {
    soft.x.push_back(p->error_norm);
    soft.y.push_back(p->energy);
  }
  ui::PlotSeries alone{"each tau's own run, before the continuation",
                       {},
                       {},
                       ui::rgba(240, 150, 120, 255),
                       1.0f,
                       false,
                       true,
                       true};
  std::stable_sort(by_error.begin(), by_error.end(),
                   [](const PenaltyPoint* a, const PenaltyPoint* b) {
                     return a->independent_error < b->independent_error;
                   });
  for (const PenaltyPoint* p : by_error) {
    alone.x.push_back(p->independent_error);
    alone.y.push_back(p->independent_energy);
  }
  spec.series.push_back(alone);
  spec.series.push_back(soft);
  spec.targets.push_back({constrained.energy, format("x(T) = x_f: energy %.4f", constrained.energy),
                          ui::rgba(60, 90, 200, 255)});
  write_figure(spec, dir / "penalty.png", session, context);
  csv_file.commit();
  out << "wrote " << (dir / "penalty.csv").string() << '\n';
}

// Energy against terminal error as τ varies (the trade-off behind eq. 9), next to the optimum of
// the hard-constraint problem x(T) = x_f.
void run_penalty_study(const PenaltyOptions& options, Context& context) {
  Session session = load_session(options.session_path);
  if (!options.method.empty()) apply_setting(session, "optimizer.method=" + options.method);
  session.result.reset();
  if (options.iterations_option->count() > 0) session.optimizer.iterations = options.iterations;
  // An mlsl point runs optimizer.mlsl.units units, as `felis optimize` does, unless --iterations.
  if (session.optimizer.method == "mlsl" && options.iterations_option->count() == 0) {
    session.optimizer.iterations = session.optimizer.mlsl.units;
  }
  const std::vector<double> taus = parse_tau_range(options.tau, options.steps);
  session.optimizer.polish.algorithm = PolishAlgorithm::kLbfgs;
  const MethodSettings base = method_settings(session, options.session_path);
  std::vector<Session> sessions(taus.size(), session);
  for (std::size_t i = 0; i < taus.size(); ++i) sessions[i].problem.penalty = taus[i];
  validate_points(sessions, options.session_path);
  if (!options.emit_jobs.empty()) {
    Json extra = Json::object();
    extra["continuation"] = !options.no_continuation;
    emit_jobs(options.emit_jobs, "penalty", session, sessions, extra,
              inputs_of({options.session_path}), context);
    return;
  }
  check_figure_writer();
  const OutFolder dir(options.out_dir, "penalty.csv", inputs_of({options.session_path}));
  const InterruptGuard interrupt;
  announce_points("penalty", taus.size(), options.threads, context);
  std::vector<PenaltyPoint> points(taus.size());
  const PointsRun run = run_points(
      taus.size(), options.threads, interrupt.stop_flag(),
      [&](std::size_t i) {
        const std::optional<PointRun> point =
            run_point(sessions[i], options.session_path, interrupt.stop_flag());
        if (point) points[i] = penalty_row(sessions[i], point->state);
        return point.has_value();
      },
      [&](std::size_t i, std::size_t finished) {
        *context.err << format("study penalty: %zu of %zu points done (tau = %g: J = %.4f)\n",
                               finished, taus.size(), taus[i], points[i].cost);
      });
  std::vector<PenaltyPoint> finished = run.kept(points);
  if (!report_interruption("penalty", run, finished.size(), taus.size(), interrupt, context)) {
    return;
  }
  std::optional<ContinuationStats> stats;
  const bool whole = finished.size() == taus.size();
  if (!whole && !options.no_continuation) {
    *context.err << "study penalty: no continuation along tau: the study was interrupted\n";
  }
  if (whole && !options.no_continuation && repolishes(base.method)) {
    stats = continue_penalties(finished, sessions, run.threads, interrupt.stop_flag(), context);
  }
  report_penalty(finished, session,
                 format("study penalty %s: %s, %zu values of tau, %d PSO iterations each; %s; %d "
                        "threads\n",
                        options.session_path.c_str(), to_string(base.method), finished.size(),
                        uses_pso(base.method) ? session.optimizer.iterations : 0,
                        continuation_text(stats, base.method).c_str(), run.threads),
                 dir.path(), context);
  if (interrupt.requested()) context.exit_code = interrupt.exit_code();
}

}  // namespace

void collect_penalty(const CollectedStudy& study, Context& context) {
  bool continuation = true;  // absent in the jobs of a felis before the continuation: on
  if (study.manifest.contains("continuation")) {
    if (!study.manifest["continuation"].is_boolean()) {
      throw SessionError(
          study.where, "/continuation",
          "expected true or false, got " + shortened(study.manifest["continuation"].dump()));
    }
    continuation = study.manifest["continuation"].get<bool>();
  }
  const OutFolder out(study.out_dir, "penalty.csv", study.inputs);
  std::vector<PenaltyPoint> rows;
  std::vector<Session> sessions;
  for (const CollectedPoint& p : study.points) {
    rows.push_back(penalty_row(p.session, p.state));
    sessions.push_back(p.session);
  }
  const Method method = parse_method(study.base.optimizer.method);
  std::optional<ContinuationStats> stats;
  if (continuation && repolishes(method)) {
    stats = continue_penalties(rows, sessions, point_threads(rows.size(), study.threads), nullptr,
                               context);
  }
  report_penalty(rows, study.base,
                 format("study penalty, %s: %s, %zu values of tau, %d PSO iterations each; %s\n",
                        study.source.c_str(), to_string(method), rows.size(),
                        uses_pso(method) ? study.base.optimizer.iterations : 0,
                        continuation_text(stats, method).c_str()),
                 out.path(), context);
}

void add_penalty_command(CLI::App& study, Context& context) {
  auto options = std::make_shared<PenaltyOptions>();
  CLI::App* penalty = study.add_subcommand(
      "penalty", "Energy against terminal error as tau varies, and the x(T) = x_f optimum");
  add_common_study_options(penalty, *options, "tau", "penalty");
  penalty->add_option("--tau", options->tau, "tau from a to b, log-spaced (default 10..10000)");
  penalty->add_option("--steps", options->steps, "Number of tau values (default 7)")
      ->check(CLI::Range(1, 10000));
  penalty
      ->add_option("--method", options->method,
                   "pso, polish, pso+polish or mlsl (default: the session's)")
      ->check(CLI::IsMember(optimizer_methods()));
  penalty->add_flag("--no-continuation", options->no_continuation,
                    "Only each tau's own run: no continuation from the neighbouring tau's optima");
  penalty->callback([options, &context] { run_penalty_study(*options, context); });
}

}  // namespace felis::app::study
