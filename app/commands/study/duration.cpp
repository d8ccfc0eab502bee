// `felis study duration`: for each flip time T, the lowest energy of the exact flip x(T) = x_f
// (pso+polish on J, then SLSQP from its optimum) with the spline and the Fourier basis, the best
// of several deterministic starts, and whether it was reached; paper Sec. V.B.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>

#include "commands/study/study.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"

namespace felis::app::study {

namespace {

// --starts and --torque-limit at most: the PSO's bounds ±limit stay inside the parameter table's
// range of optimizer.pso.bound_low/high.
constexpr int kMaxStarts = 1000;
constexpr double kMaxTorqueLimit = 1e6;

struct DurationOptions : CommonStudyOptions {
  std::string duration = "1.5..5";
  int steps = 6;
  int starts = 4;
  std::optional<double> torque_limit;
};

struct DurationPoint {
  double duration = 0.0;
  BasisKind basis = BasisKind::kSpline;
  std::uint64_t seed = 0;    // the start (PSO seed) this row's optimum came from
  double soft_cost = 0.0;    // J of pso+polish (eq. 9)
  double hard_energy = 0.0;  // energy of the x(T) = x_f optimum (SLSQP from the soft optimum)
  double violation = 0.0;    // its max |x_i(T) − x_f,i|
  double max_torque = 0.0;   // its max |u_j| over the RK4 stage times
  bool reachable = false;    // violation ≤ 1e-6 inside the domain (and within the torque limit)
  int reached = 0;           // starts (of `starts`) that reached x_f
  int starts = 1;
};

// One start of a duration point: SLSQP on x(T) = x_f from the pso+polish optimum.
DurationPoint duration_row(const Session& point, const MethodState& state,
                           std::optional<double> torque_limit) {
  const FlipProblem problem = make_problem(point);
  const MethodSettings settings = method_settings(point);
  const MethodBest best = best_of(state);
  DurationPoint p;
  p.duration = point.problem.duration;
  p.basis = point.controls.basis;
  p.seed = point.optimizer.pso.seed;
  p.soft_cost = best.cost;
  PolishSettings hard_settings = settings.polish;
  hard_settings.algorithm = PolishAlgorithm::kConstrained;
  const Polish hard(hard_settings);
  PolishState constrained = hard.initialize(problem, best.decision);
  hard.run_to_convergence(problem, constrained);
  p.hard_energy = constrained.energy;
  p.violation = constrained.constraint_violation;
  const Eigen::Map<const Eigen::MatrixXd> c(constrained.point.data(),
                                            problem.basis().coefficients_per_input(), kInputDim);
  p.max_torque = (c.transpose() * problem.stage_weights()).cwiseAbs().maxCoeff();
  p.reachable = constrained.feasible && p.violation <= 1e-6 &&
                (!torque_limit || p.max_torque <= *torque_limit);
  p.reached = p.reachable ? 1 : 0;
  return p;
}

// The best of each run of consecutive starts of one (T, basis): the lowest energy among the starts
// that reached x_f, or, when none did, the smallest violation. rows.size() is a multiple of starts.
std::vector<DurationPoint> best_of_starts(const std::vector<DurationPoint>& rows, int starts) {
  std::vector<DurationPoint> best;
  for (std::size_t first = 0; first < rows.size(); first += static_cast<std::size_t>(starts)) {
    const DurationPoint* pick = &rows[first];
    int reached = 0;
    for (std::size_t i = first; i < first + static_cast<std::size_t>(starts); ++i) {
      const DurationPoint& r = rows[i];
      reached += r.reached;
      const bool better =
          r.reachable != pick->reachable
              ? r.reachable
              : (r.reachable ? r.hard_energy < pick->hard_energy : r.violation < pick->violation);
      if (better) pick = &r;
    }
    DurationPoint p = *pick;
    p.reached = reached;
    p.starts = starts;
    best.push_back(p);
  }
  return best;
}

void report_duration(const std::vector<DurationPoint>& points, const Session& base,
                     const std::string& headline, const std::filesystem::path& dir,
                     Context& context) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "T,basis,J_soft,energy_hard,violation,max_torque,reachable,best_seed,starts_reached,"
         "starts\n";
  for (const DurationPoint& p : points) {
    csv << p.duration << ',' << (p.basis == BasisKind::kSpline ? "spline" : "fourier") << ','
        << p.soft_cost << ',' << p.hard_energy << ',' << p.violation << ',' << p.max_torque << ','
        << (p.reachable ? "true" : "false") << ',' << p.seed << ',' << p.reached << ',' << p.starts
        << '\n';
  }
  // Committed after the plot: a plot that cannot be written (a full disk) leaves no new CSV.
  io::AtomicFile csv_file(dir / "duration.csv");
  csv_file.write(csv.str());

  std::ostream& out = *context.out;
  out << headline;
  out << "      T  basis      J (soft)   energy, x(T)=x_f   violation   max|u|  reachable  "
         "(starts)  seed\n";
  for (const DurationPoint& p : points) {
    out << format("  %5.2f  %-8s %10.4f %18.4f %11.2g %8.3g  %-9s  %d/%d  %6llu\n", p.duration,
                  p.basis == BasisKind::kSpline ? "spline" : "fourier", p.soft_cost, p.hard_energy,
                  p.violation, p.max_torque, p.reachable ? "yes" : "no", p.reached, p.starts,
                  static_cast<unsigned long long>(p.seed));
  }
  ui::PlotSpec spec;
  spec.title = "Lowest energy of the flip x(T) = x_f against T (reachable points, best of " +
               std::to_string(points.empty() ? 1 : points.front().starts) + " starts)";
  spec.x_label = "T [s]";
  spec.y_label = "energy";
  spec.y_scale = ui::AxisScale::kLog;
  ui::PlotSeries spline{"spline", {}, {}, ui::rgba(200, 60, 40, 255), 2.0f, true, true, true};
  ui::PlotSeries fourier{"Fourier", {}, {}, ui::rgba(60, 90, 200, 255), 2.0f, true, true, true};
  for (const DurationPoint& p : points) {
    if (!p.reachable) continue;
    ui::PlotSeries& series = p.basis == BasisKind::kSpline ? spline : fourier;
    series.x.push_back(p.duration);
    series.y.push_back(p.hard_energy);
  }
  if (spline.x.empty() && fourier.x.empty()) spec.note = "no flip time reaches x(T) = x_f";
  spec.series.push_back(spline);
  spec.series.push_back(fourier);
  write_figure(spec, dir / "duration.png", base, context);
  csv_file.commit();
  out << "wrote " << (dir / "duration.csv").string() << '\n';
}

std::string duration_headline(const std::string& source, const Session& session, std::size_t times,
                              int starts, std::optional<double> torque_limit, int threads) {
  const std::string limit = torque_limit ? format(", |u| <= %g", *torque_limit) : std::string();
  const ControlsConfig& controls = session.controls;
  return format(
      "study duration %s: spline N = %d%s vs Fourier K = %d, %zu flip times, best of %d "
      "starts (seeds %llu..), %d PSO iterations + polish each%s, %d threads\n",
      source.c_str(), controls.intervals, controls.zero_ends ? " (zero ends)" : "",
      controls.harmonics, times, starts,
      static_cast<unsigned long long>(session.optimizer.pso.seed), session.optimizer.iterations,
      limit.c_str(), threads);
}

// The lowest energy of the flip, and whether x(T) = x_f is reachable, as the flip time T varies:
// spline (the session's N and ends) against Fourier (the session's K), paper Sec. V.B. Each
// (T, basis) is the best of `starts` deterministic starts (PSO seeds seed, seed + 1, …).
void run_duration_study(const DurationOptions& options, Context& context) {
  Session session = load_session(options.session_path);
  session.result.reset();
  const double dt = session.problem.dt;
  const auto parse = [&](const std::string& part) {
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v) || v <= 0.0) {
      throw SessionError(
          "", "--T",
          "expected a..b with times 0 < a <= b [s], got '" + shortened(options.duration) + "'");
    }
    return v;
  };
  const std::size_t dots = options.duration.find("..");
  const double a = parse(options.duration.substr(0, dots));
  const double b = dots == std::string::npos ? a : parse(options.duration.substr(dots + 2));
  if (b < a)
    throw SessionError("", "--T", "expected a <= b, got '" + shortened(options.duration) + "'");
  // Every T a whole number of RK4 steps: rounded to a multiple of dt, duplicates dropped.
  std::vector<double> durations;
  for (int k = 0; k < options.steps; ++k) {
    const double t = options.steps == 1 ? a : a + (b - a) * k / (options.steps - 1);
    const double rounded = std::max(1.0, std::round(t / dt)) * dt;
    if (durations.empty() || rounded > durations.back() + 0.5 * dt) durations.push_back(rounded);
  }
  if (options.iterations_option->count() > 0) session.optimizer.iterations = options.iterations;
  session.optimizer.method = "pso+polish";
  session.optimizer.warm_start = false;
  session.optimizer.polish.algorithm = PolishAlgorithm::kLbfgs;
  (void)method_settings(session, options.session_path);  // invalid settings are refused here
  if (options.torque_limit) {  // the PSO searches knot values / coefficients within ±limit
    PsoSettings& pso = session.optimizer.pso;
    pso.bound_low = -*options.torque_limit;
    pso.bound_high = *options.torque_limit;
    pso.init_low = std::max(pso.init_low, -*options.torque_limit);
    pso.init_high = std::min(pso.init_high, *options.torque_limit);
  }
  const ControlsConfig controls = session.controls;
  std::vector<Session> sessions;
  for (double t : durations) {
    for (BasisKind kind : {BasisKind::kSpline, BasisKind::kFourier}) {
      for (int s = 0; s < options.starts; ++s) {
        Session point = session;
        point.problem.duration = t;
        point.optimizer.pso.seed = session.optimizer.pso.seed + static_cast<std::uint64_t>(s);
        reshape_controls(point, kind, controls.intervals, controls.zero_ends, controls.harmonics);
        sessions.push_back(std::move(point));
      }
    }
  }
  validate_points(sessions, options.session_path);
  if (!options.emit_jobs.empty()) {
    Json extra = Json::object();
    extra["starts"] = options.starts;
    extra["flip_times"] = durations.size();
    if (options.torque_limit) extra["torque_limit"] = *options.torque_limit;
    emit_jobs(options.emit_jobs, "duration", session, sessions, extra,
              inputs_of({options.session_path}), context);
    return;
  }
  check_figure_writer();
  const OutFolder dir(options.out_dir, "duration.csv", inputs_of({options.session_path}));
  const InterruptGuard interrupt;
  announce_points("duration", sessions.size(), options.threads, context);
  std::vector<DurationPoint> rows(sessions.size());
  const PointsRun run = run_points(
      sessions.size(), options.threads, interrupt.stop_flag(),
      [&](std::size_t i) {
        const std::optional<PointRun> point =
            run_point(sessions[i], options.session_path, interrupt.stop_flag());
        if (point) rows[i] = duration_row(sessions[i], point->state, options.torque_limit);
        return point.has_value();
      },
      [&](std::size_t i, std::size_t finished) {
        *context.err << format(
            "study duration: %zu of %zu points done (T = %g s, %s, seed %llu)\n", finished,
            sessions.size(), sessions[i].problem.duration,
            sessions[i].controls.basis == BasisKind::kSpline ? "spline" : "fourier",
            static_cast<unsigned long long>(sessions[i].optimizer.pso.seed));
      });
  // A (T, basis) counts when all its starts finished.
  const auto starts = static_cast<std::size_t>(options.starts);
  std::vector<DurationPoint> finished;
  for (std::size_t first = 0; first < rows.size(); first += starts) {
    const auto begin = run.finished.begin() + static_cast<std::ptrdiff_t>(first);
    if (std::all_of(begin, begin + static_cast<std::ptrdiff_t>(starts), [](char f) { return f; })) {
      finished.insert(finished.end(), rows.begin() + static_cast<std::ptrdiff_t>(first),
                      rows.begin() + static_cast<std::ptrdiff_t>(first + starts));
    }
  }
  if (!report_interruption("duration", run, finished.size() / starts, rows.size() / starts,
                           interrupt, context)) {
    return;
  }
  report_duration(best_of_starts(finished, options.starts), session,
                  duration_headline(options.session_path, session, durations.size(), options.starts,
                                    options.torque_limit, run.threads),
                  dir.path(), context);
}

// A number low < x <= high, checked on the text as typed: CLI11's PositiveNumber writes its range
// as "0.000000 to 1797…" (309 digits).
CLI::Validator number_in_range(double low, double high, const std::string& range) {
  return CLI::Validator(
      [low, high, range](std::string& text) -> std::string {
        double value = 0.0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (ec != std::errc() || end != text.data() + text.size() || !(value > low) ||
            !(value <= high)) {
          return "expected a number in " + range + ", got " + shortened(text);
        }
        return {};
      },
      "NUMBER in " + range);
}

}  // namespace

void collect_duration(const CollectedStudy& study, Context& context) {
  const Json& manifest = study.manifest;
  const std::string& where = study.where;
  const std::vector<CollectedPoint>& points = study.points;
  // Compared as JSON numbers before the int conversion, which would wrap 99999999999.
  if (!manifest.contains("starts") || !manifest["starts"].is_number_integer() ||
      manifest["starts"] < 1 || manifest["starts"] > kMaxStarts ||
      points.size() % manifest["starts"].get<std::size_t>() != 0) {
    throw SessionError(
        where, "/starts",
        format("expected a whole number of starts per point, in [1, %d]", kMaxStarts));
  }
  const int starts = manifest["starts"].get<int>();
  std::optional<double> limit;
  if (manifest.contains("torque_limit")) {
    if (!manifest["torque_limit"].is_number()) {
      throw SessionError(where, "/torque_limit", "expected a number");
    }
    limit = manifest["torque_limit"].get<double>();
    if (!(*limit > 0.0 && *limit <= kMaxTorqueLimit)) {
      throw SessionError(
          where, "/torque_limit",
          "expected a number in (0, 1000000], got " + shortened(manifest["torque_limit"].dump()));
    }
  }
  const OutFolder out(study.out_dir, "duration.csv", study.inputs);
  std::vector<DurationPoint> rows(points.size());
  const int threads = run_points(points.size(), study.threads, nullptr, [&](std::size_t i) {
                        rows[i] = duration_row(points[i].session, points[i].state, limit);
                        return true;
                      }).threads;
  report_duration(best_of_starts(rows, starts), study.base,
                  duration_headline(study.source, study.base, points.size() / (2 * starts), starts,
                                    limit, threads),
                  out.path(), context);
}

void add_duration_command(CLI::App& study, Context& context) {
  auto options = std::make_shared<DurationOptions>();
  CLI::App* duration = study.add_subcommand(
      "duration", "Lowest energy and reachability of x(T) = x_f as T varies: spline vs Fourier");
  add_common_study_options(duration, *options, "point", "duration");
  duration->add_option("--T", options->duration,
                       "Flip times a..b [s], rounded to whole RK4 steps (default 1.5..5)");
  duration->add_option("--steps", options->steps, "Number of flip times (default 6)")
      ->check(CLI::Range(1, 1000));
  duration
      ->add_option("--torque-limit", options->torque_limit,
                   "Bound the PSO's knot values / coefficients by ±u and count a flip as "
                   "reachable only when max|u(t)| <= u")
      ->check(number_in_range(0.0, kMaxTorqueLimit, "(0, 1000000]"));
  duration
      ->add_option("--starts", options->starts,
                   "Deterministic starts per point (PSO seeds seed, seed + 1, ...), the best kept "
                   "(default 4)")
      ->check(CLI::Range(1, kMaxStarts));
  duration->callback([options, &context] { run_duration_study(*options, context); });
}

}  // namespace felis::app::study
