// `felis study penalty`: energy against terminal error as the penalty τ of eq. 9 varies
// (log-spaced), next to the optimum of the hard-constraint problem x(T) = x_f, as a table, a CSV
// and a plot.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>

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
};

struct PenaltyPoint {
  double tau = 0.0;
  double cost = 0.0;
  double energy = 0.0;
  double error_norm = 0.0;  // ‖x(T) − x_f‖
  double max_error = 0.0;   // max_i |x_i(T) − x_f,i|
  Eigen::VectorXd decision;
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

PenaltyPoint penalty_row(const Session& point, const MethodState& state) {
  const FlipProblem problem = make_problem(point);
  const MethodBest best = best_of(state);
  const Evaluation e = problem.evaluate(best.decision);
  PenaltyPoint p;
  p.tau = point.problem.penalty;
  p.cost = e.cost;
  p.energy = e.energy;
  p.error_norm = e.terminal_error.norm();
  p.max_error = e.terminal_error.cwiseAbs().maxCoeff();
  p.decision = best.decision;
  return p;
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
  csv << "tau,J,energy,terminal_error_norm,max_terminal_error\n";
  for (const PenaltyPoint& p : points) {
    csv << p.tau << ',' << p.cost << ',' << p.energy << ',' << p.error_norm << ',' << p.max_error
        << '\n';
  }
  const Evaluation c = problem.evaluate(constrained.point);
  csv << "inf," << c.energy << ',' << c.energy << ',' << c.terminal_error.norm() << ','
      << constrained.constraint_violation << '\n';
  // Committed after the plot: a plot that cannot be written (a full disk) leaves no new CSV.
  io::AtomicFile csv_file(dir / "penalty.csv");
  csv_file.write(csv.str());

  std::ostream& out = *context.out;
  out << headline;
  out << "         tau          J     energy   |x(T)-x_f|   max|x(T)-x_f|\n";
  for (const PenaltyPoint& p : points) {
    out << format("  %10.4g %10.4f %10.4f %12.4g %15.4g\n", p.tau, p.cost, p.energy, p.error_norm,
                  p.max_error);
  }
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
  const std::vector<double> taus = parse_tau_range(options.tau, options.steps);
  session.optimizer.polish.algorithm = PolishAlgorithm::kLbfgs;
  const MethodSettings base = method_settings(session, options.session_path);
  std::vector<Session> sessions(taus.size(), session);
  for (std::size_t i = 0; i < taus.size(); ++i) sessions[i].problem.penalty = taus[i];
  validate_points(sessions, options.session_path);
  if (!options.emit_jobs.empty()) {
    emit_jobs(options.emit_jobs, "penalty", session, sessions, Json::object(),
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
  const std::vector<PenaltyPoint> finished = run.kept(points);
  if (!report_interruption("penalty", run, finished.size(), taus.size(), interrupt, context)) {
    return;
  }
  report_penalty(finished, session,
                 format("study penalty %s: %s, %zu values of tau, %d PSO iterations each, %d "
                        "threads\n",
                        options.session_path.c_str(), to_string(base.method), finished.size(),
                        uses_pso(base.method) ? session.optimizer.iterations : 0, run.threads),
                 dir.path(), context);
}

}  // namespace

void collect_penalty(const CollectedStudy& study, Context& context) {
  const OutFolder out(study.out_dir, "penalty.csv", study.inputs);
  std::vector<PenaltyPoint> rows;
  for (const CollectedPoint& p : study.points) rows.push_back(penalty_row(p.session, p.state));
  const Method method = parse_method(study.base.optimizer.method);
  report_penalty(rows, study.base,
                 format("study penalty, %s: %s, %zu values of tau, %d PSO iterations each\n",
                        study.source.c_str(), to_string(method), rows.size(),
                        uses_pso(method) ? study.base.optimizer.iterations : 0),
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
                   "pso, polish or pso+polish (default: the session's)")
      ->check(CLI::IsMember(optimizer_methods()));
  penalty->callback([options, &context] { run_penalty_study(*options, context); });
}

}  // namespace felis::app::study
