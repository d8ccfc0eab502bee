// `felis study duration`: for each flip time T, the lowest energy of the exact flip x(T) = x_f
// (pso+polish on J, then SLSQP from its optimum) with the spline and the Fourier basis, the best
// of several deterministic starts, and whether it was reached; paper Sec. V.B.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>

#include "commands/study/continuation.hpp"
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
  bool no_continuation = false;
  std::string method = "pso+polish";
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
  std::int64_t evaluations = 0;  // this candidate's: its start's method (or polish) and SLSQP
  Eigen::VectorXd hard_point;    // the x(T) = x_f optimum's decision vector
  double from_duration = 0.0;    // > 0: the neighbouring T whose optimum, rescaled, led here
  // Filled in once the point's search is over (finish_duration_points):
  int starts_at_best = 0;     // independent starts that reached this row's optimum
  int continued = 0;          // continuation candidates tried here
  int continued_at_best = 0;  // of them, the ones that reached this row's optimum
  bool independent_reachable = false;
  double independent_energy = 0.0;  // the best of the independent starts alone
  double law_energy = 0.0;  // E(T_a)·(T_a/T)³ anchored at the basis's lowest E·T³ (0: none)
};

const char* basis_name(BasisKind basis) {
  return basis == BasisKind::kSpline ? "spline" : "fourier";
}

// One candidate of a duration point: SLSQP on x(T) = x_f from a soft optimum (decision, J).
DurationPoint duration_row_from(const Session& point, const Eigen::VectorXd& soft_point,
                                double soft_cost, std::optional<double> torque_limit) {
  const FlipProblem problem = make_problem(point);
  const MethodSettings settings = method_settings(point);
  DurationPoint p;
  p.duration = point.problem.duration;
  p.basis = point.controls.basis;
  p.seed = point.optimizer.pso.seed;
  p.soft_cost = soft_cost;
  PolishSettings hard_settings = settings.polish;
  hard_settings.algorithm = PolishAlgorithm::kConstrained;
  const Polish hard(hard_settings);
  PolishState constrained = hard.initialize(problem, soft_point);
  hard.run_to_convergence(problem, constrained);
  p.hard_energy = constrained.energy;
  p.violation = constrained.constraint_violation;
  p.hard_point = constrained.point;
  p.evaluations = constrained.evaluations;
  const Eigen::Map<const Eigen::MatrixXd> c(constrained.point.data(),
                                            problem.basis().coefficients_per_input(), kInputDim);
  p.max_torque = (c.transpose() * problem.stage_weights()).cwiseAbs().maxCoeff();
  p.reachable = constrained.feasible && p.violation <= 1e-6 &&
                (!torque_limit || p.max_torque <= *torque_limit);
  p.reached = p.reachable ? 1 : 0;
  return p;
}

// One independent start of a duration point: SLSQP from the pso+polish optimum.
DurationPoint duration_row(const Session& point, const MethodState& state,
                           std::optional<double> torque_limit) {
  const MethodBest best = best_of(state);
  DurationPoint row = duration_row_from(point, best.decision, best.cost, torque_limit);
  row.evaluations += total_evaluations(state);
  return row;
}

// a beats b: a flip that reaches x_f beats one that does not; of two that do, the lower energy;
// of two that do not, the smaller violation. `margin` (relative) keeps equal optima in place.
bool duration_better(const DurationPoint& a, const DurationPoint& b, double margin) {
  if (a.reachable != b.reachable) return a.reachable;
  return a.reachable ? a.hard_energy < b.hard_energy * (1.0 - margin)
                     : a.violation < b.violation * (1.0 - margin);
}

bool same_optimum(const DurationPoint& a, const DurationPoint& best) {
  return a.reachable && best.reachable &&
         std::abs(a.hard_energy - best.hard_energy) <= kSameOptimum * best.hard_energy;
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
      if (duration_better(r, *pick, 0.0)) pick = &r;
    }
    DurationPoint p = *pick;
    p.reached = reached;
    p.starts = starts;
    best.push_back(p);
  }
  return best;
}

// Continuation along T (continuation.hpp): each (T, basis)'s best is tried again from the
// neighbouring flip times' x(T) = x_f optima of the same basis, rescaled in time onto T exactly
// (rescale_in_time), polished on J (L-BFGS) and then on x(T) = x_f (SLSQP) like an independent
// start. `best` is laid out as the points are: T-major, the two bases inside; `session_of(i)` is
// point i's session. Fills `tried` (per point, the candidates).
ContinuationStats continue_durations(std::vector<DurationPoint>& best,
                                     const std::function<const Session&(std::size_t)>& session_of,
                                     std::optional<double> torque_limit, int threads,
                                     const std::atomic<bool>* stop,
                                     std::vector<std::vector<DurationPoint>>& tried) {
  tried.assign(best.size(), {});
  const auto neighbours = chain_neighbours(2, best.size() / 2, true);
  return continue_along<DurationPoint>(
      best, neighbours, threads, stop,
      [&](std::size_t i, std::size_t j, const DurationPoint& from) -> std::optional<DurationPoint> {
        if (!from.reachable) return std::nullopt;  // nothing to carry over
        const Session& point = session_of(i);
        const FlipProblem problem = make_problem(point);
        const Eigen::VectorXd start =
            rescale_in_time(*make_basis(session_of(j)), problem.basis(), from.hard_point);
        const Polish soft(method_settings(point).polish);
        PolishState polished = soft.initialize(problem, start);
        soft.run_to_convergence(problem, polished);
        DurationPoint row = duration_row_from(point, polished.point, polished.cost, torque_limit);
        row.seed = from.seed;
        row.from_duration = from.duration;
        row.evaluations += polished.evaluations;
        return row;
      },
      [](const DurationPoint& a, const DurationPoint& b) {
        return duration_better(a, b, kContinuationMargin);
      },
      &tried);
}

// After the search: each best's counts (starts and candidates that reached it) and the law
// E(T) = E(T_a)·(T_a/T)³ of its basis, anchored at the reachable point of lowest E·T³. `rows` are
// the independent starts, `starts` per point, in the points' order; `alone` their best_of_starts.
void finish_duration_points(std::vector<DurationPoint>& best,
                            const std::vector<DurationPoint>& rows, int starts,
                            const std::vector<DurationPoint>& alone,
                            const std::vector<std::vector<DurationPoint>>& tried) {
  for (std::size_t i = 0; i < best.size(); ++i) {
    DurationPoint& b = best[i];
    b.reached = alone[i].reached;  // a continued best is one row: its counts are the point's
    b.starts = alone[i].starts;
    b.independent_reachable = alone[i].reachable;
    b.independent_energy = alone[i].hard_energy;
    b.starts_at_best = 0;
    for (std::size_t s = 0; s < static_cast<std::size_t>(starts); ++s) {
      b.starts_at_best += same_optimum(rows[i * static_cast<std::size_t>(starts) + s], b) ? 1 : 0;
    }
    b.continued = i < tried.size() ? static_cast<int>(tried[i].size()) : 0;
    b.continued_at_best = 0;
    if (i < tried.size()) {
      for (const DurationPoint& c : tried[i]) b.continued_at_best += same_optimum(c, b) ? 1 : 0;
    }
  }
  for (BasisKind kind : {BasisKind::kSpline, BasisKind::kFourier}) {
    const DurationPoint* anchor = nullptr;
    for (const DurationPoint& b : best) {
      const auto scaled = [](const DurationPoint& p) {
        return p.hard_energy * p.duration * p.duration * p.duration;
      };
      if (b.basis == kind && b.reachable && (!anchor || scaled(b) < scaled(*anchor))) anchor = &b;
    }
    if (!anchor) continue;
    const double a_energy = anchor->hard_energy;
    const double a_duration = anchor->duration;
    for (DurationPoint& b : best) {
      if (b.basis != kind) continue;
      const double r = a_duration / b.duration;
      b.law_energy = a_energy * r * r * r;
    }
  }
}

// Relative distance of a reachable point from its basis's law (+∞ when it is not reachable).
double off_law(const DurationPoint& p) {
  if (!p.reachable || p.law_energy <= 0.0) return std::numeric_limits<double>::infinity();
  return p.hard_energy / p.law_energy - 1.0;
}

// Within this (relative) of the law E(T) = E(T_a)·(T_a/T)³ a point counts as on it.
constexpr double kOnLaw = 1e-3;

void report_duration(const std::vector<DurationPoint>& points, const Session& base,
                     const std::string& headline, const std::filesystem::path& dir,
                     Context& context) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "T,basis,J_soft,energy_hard,violation,max_torque,reachable,best_seed,starts_reached,"
         "starts,starts_at_best,continued,continued_at_best,from_T,independent_reachable,"
         "independent_energy,law_energy,off_law\n";
  for (const DurationPoint& p : points) {
    csv << p.duration << ',' << basis_name(p.basis) << ',' << p.soft_cost << ',' << p.hard_energy
        << ',' << p.violation << ',' << p.max_torque << ',' << (p.reachable ? "true" : "false")
        << ',' << p.seed << ',' << p.reached << ',' << p.starts << ',' << p.starts_at_best << ','
        << p.continued << ',' << p.continued_at_best << ',' << p.from_duration << ','
        << (p.independent_reachable ? "true" : "false") << ',' << p.independent_energy << ','
        << p.law_energy << ',' << (p.reachable ? off_law(p) : 0.0) << '\n';
  }
  // Committed after the plot: a plot that cannot be written (a full disk) leaves no new CSV.
  io::AtomicFile csv_file(dir / "duration.csv");
  csv_file.write(csv.str());

  std::ostream& out = *context.out;
  out << headline;
  out << "      T  basis      J (soft)   energy, x(T)=x_f   violation   max|u|  reachable  "
         "x_f reached  at best: starts  continued  from T    seed  independent alone  "
         "off law\n";
  for (const DurationPoint& p : points) {
    const std::string from = p.from_duration > 0.0 ? format("%6.2f", p.from_duration) : "     -";
    const std::string alone =
        p.independent_reachable ? format("%17.4f", p.independent_energy) : "      not reached";
    const std::string law = p.reachable ? format("%8.1e", off_law(p)) : "       -";
    out << format(
        "  %5.2f  %-8s %10.4f %18.4f %11.2g %8.3g  %-9s  %5d/%-5d  %9d/%-5d %5d/%-4d  %s  %6llu  "
        "%s  %s\n",
        p.duration, basis_name(p.basis), p.soft_cost, p.hard_energy, p.violation, p.max_torque,
        p.reachable ? "yes" : "no", p.reached, p.starts, p.starts_at_best, p.starts,
        p.continued_at_best, p.continued, from.c_str(), static_cast<unsigned long long>(p.seed),
        alone.c_str(), law.c_str());
  }
  for (BasisKind kind : {BasisKind::kSpline, BasisKind::kFourier}) {
    std::size_t total = 0;
    std::size_t on = 0;
    std::size_t alone = 0;
    const DurationPoint* anchor = nullptr;
    for (const DurationPoint& p : points) {
      if (p.basis != kind) continue;
      ++total;
      on += off_law(p) <= kOnLaw ? 1 : 0;
      alone += p.independent_reachable && p.law_energy > 0.0 &&
                       p.independent_energy / p.law_energy - 1.0 <= kOnLaw
                   ? 1
                   : 0;
      if (p.reachable && std::abs(off_law(p)) == 0.0) anchor = &p;
    }
    if (total == 0) continue;
    out << format("  %s: %zu of %zu flip times within %.0e of the law E(T) = E(T_a)(T_a/T)^3",
                  basis_name(kind), on, total, kOnLaw);
    if (anchor) out << format(" (T_a = %g s, E = %.4f)", anchor->duration, anchor->hard_energy);
    out << format("; the independent starts alone: %zu of %zu\n", alone, total);
  }
  ui::PlotSpec spec;
  spec.title = "Lowest energy of the flip x(T) = x_f against T (best of " +
               std::to_string(points.empty() ? 1 : points.front().starts) +
               " starts and the continuation along T)";
  spec.x_label = "T [s]";
  spec.y_label = "energy";
  spec.y_scale = ui::AxisScale::kLog;
  const ui::Colour spline_colour = ui::rgba(200, 60, 40, 255);
  const ui::Colour fourier_colour = ui::rgba(60, 90, 200, 255);
  ui::PlotSeries spline{"spline", {}, {}, spline_colour, 2.0f, true, true, true};
  ui::PlotSeries fourier{"Fourier", {}, {}, fourier_colour, 2.0f, true, true, true};
  ui::PlotSeries spline_alone{"spline, independent starts alone",
                              {},
                              {},
                              ui::rgba(240, 150, 120, 255),
                              1.0f,
                              false,
                              true,
                              true};
  ui::PlotSeries fourier_alone{"Fourier, independent starts alone",
                               {},
                               {},
                               ui::rgba(130, 160, 240, 255),
                               1.0f,
                               false,
                               true,
                               true};
  ui::PlotSeries law{
      "law E(T_a)(T_a/T)^3", {}, {}, ui::rgba(90, 90, 90, 255), 1.0f, true, false, true};
  ui::PlotSeries fourier_law{
      "law (Fourier)",      {}, {}, ui::rgba(90, 90, 90, 255), 1.0f, true, false, false,
      "law E(T_a)(T_a/T)^3"};
  for (const DurationPoint& p : points) {
    const bool is_spline = p.basis == BasisKind::kSpline;
    if (p.law_energy > 0.0) {
      (is_spline ? law : fourier_law).x.push_back(p.duration);
      (is_spline ? law : fourier_law).y.push_back(p.law_energy);
    }
    if (p.independent_reachable) {
      (is_spline ? spline_alone : fourier_alone).x.push_back(p.duration);
      (is_spline ? spline_alone : fourier_alone).y.push_back(p.independent_energy);
    }
    if (!p.reachable) continue;
    ui::PlotSeries& series = is_spline ? spline : fourier;
    series.x.push_back(p.duration);
    series.y.push_back(p.hard_energy);
  }
  if (spline.x.empty() && fourier.x.empty()) spec.note = "no flip time reaches x(T) = x_f";
  for (ui::PlotSeries* s : {&law, &fourier_law, &spline_alone, &fourier_alone, &spline, &fourier}) {
    spec.series.push_back(*s);
  }
  write_figure(spec, dir / "duration.png", base, context);
  csv_file.commit();
  out << "wrote " << (dir / "duration.csv").string() << '\n';
}

std::string duration_headline(const std::string& source, const Session& session, std::size_t times,
                              int starts, std::optional<double> torque_limit, int threads,
                              const std::optional<ContinuationStats>& continuation) {
  const std::string limit = torque_limit ? format(", |u| <= %g", *torque_limit) : std::string();
  const ControlsConfig& controls = session.controls;
  std::string along = "no continuation";
  if (continuation) {
    along = format("continuation along T: %d wave%s, %zu candidates, %zu better%s",
                   continuation->waves, continuation->waves == 1 ? "" : "s", continuation->tries,
                   continuation->improved, continuation->stopped ? ", stopped by a signal" : "");
  }
  const std::string& method = session.optimizer.method;
  const std::string iterations =
      uses_pso(parse_method(method)) ? format(", %d iterations", session.optimizer.iterations) : "";
  return format(
      "study duration %s: spline N = %d%s vs Fourier K = %d, %zu flip times, best of %d "
      "starts (seeds %llu..), %s%s each, then slsqp%s; %s; %d threads\n",
      source.c_str(), controls.intervals, controls.zero_ends ? " (zero ends)" : "",
      controls.harmonics, times, starts,
      static_cast<unsigned long long>(session.optimizer.pso.seed), method.c_str(),
      iterations.c_str(), limit.c_str(), along.c_str(), threads);
}

// The independent starts' rows → the points' bests, the continuation along T (unless off), and
// the report: what the in-process study and collect share.
void finish_duration_study(const std::vector<DurationPoint>& rows, int starts,
                           const std::function<const Session&(std::size_t)>& session_of,
                           bool continuation, std::optional<double> torque_limit, int threads,
                           const std::atomic<bool>* stop, const Session& base,
                           const std::string& source, const std::filesystem::path& dir,
                           Context& context) {
  const std::vector<DurationPoint> alone = best_of_starts(rows, starts);
  std::vector<DurationPoint> best = alone;
  std::vector<std::vector<DurationPoint>> tried;
  std::optional<ContinuationStats> stats;
  if (continuation && best.size() >= 4) {  // a chain of two flip times at least
    *context.err << format("study duration: continuation along T over %zu points\n", best.size());
    stats = continue_durations(
        best,
        [&](std::size_t i) -> const Session& {
          return session_of(i * static_cast<std::size_t>(starts));
        },
        torque_limit, threads, stop, tried);
  }
  finish_duration_points(best, rows, starts, alone, tried);
  std::int64_t by_starts = 0;
  std::int64_t by_continuation = 0;
  for (const DurationPoint& r : rows) by_starts += r.evaluations;
  for (const auto& candidates : tried) {
    for (const DurationPoint& c : candidates) by_continuation += c.evaluations;
  }
  report_duration(
      best, base,
      duration_headline(source, base, best.size() / 2, starts, torque_limit, threads, stats) +
          format("  evaluations: %lld by the independent starts (their method and "
                 "SLSQP), %lld by the continuation\n",
                 static_cast<long long>(by_starts), static_cast<long long>(by_continuation)),
      dir, context);
}

// The lowest energy of the flip, and whether x(T) = x_f is reachable, as the flip time T varies:
// spline (the session's N and ends) against Fourier (the session's K), paper Sec. V.B. Each
// (T, basis) is the best of `starts` deterministic starts (PSO seeds seed, seed + 1, …) and of the
// continuation along T from its neighbours' optima.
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
  session.optimizer.method = options.method;  // one of optimizer_methods() (CLI11 checked it)
  // An mlsl start runs optimizer.mlsl.units units, as `felis optimize` does, unless --iterations.
  if (options.method == "mlsl" && options.iterations_option->count() == 0) {
    session.optimizer.iterations = session.optimizer.mlsl.units;
  }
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
  const bool continuation = !options.no_continuation;
  if (!options.emit_jobs.empty()) {
    Json extra = Json::object();
    extra["starts"] = options.starts;
    extra["flip_times"] = durations.size();
    extra["continuation"] = continuation;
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
        *context.err << format("study duration: %zu of %zu points done (T = %g s, %s, seed %llu)\n",
                               finished, sessions.size(), sessions[i].problem.duration,
                               basis_name(sessions[i].controls.basis),
                               static_cast<unsigned long long>(sessions[i].optimizer.pso.seed));
      });
  // A (T, basis) counts when all its starts finished.
  const auto starts = static_cast<std::size_t>(options.starts);
  std::vector<DurationPoint> finished;
  std::vector<std::size_t> finished_sessions;  // the session index of each finished row
  for (std::size_t first = 0; first < rows.size(); first += starts) {
    const auto begin = run.finished.begin() + static_cast<std::ptrdiff_t>(first);
    if (std::all_of(begin, begin + static_cast<std::ptrdiff_t>(starts), [](char f) { return f; })) {
      for (std::size_t s = 0; s < starts; ++s) {
        finished.push_back(rows[first + s]);
        finished_sessions.push_back(first + s);
      }
    }
  }
  if (!report_interruption("duration", run, finished.size() / starts, rows.size() / starts,
                           interrupt, context)) {
    return;
  }
  // An interrupted study reports its finished points as they are: the continuation needs the
  // whole chain.
  const bool whole = finished.size() == rows.size();
  if (!whole && continuation) {
    *context.err << "study duration: no continuation along T: the study was interrupted\n";
  }
  finish_duration_study(
      finished, options.starts,
      [&](std::size_t i) -> const Session& { return sessions[finished_sessions[i]]; },
      continuation&& whole, options.torque_limit, run.threads, interrupt.stop_flag(), session,
      options.session_path, dir.path(), context);
  if (interrupt.requested()) context.exit_code = interrupt.exit_code();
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
  bool continuation = true;  // absent in the jobs of a felis before the continuation: on
  if (manifest.contains("continuation")) {
    if (!manifest["continuation"].is_boolean()) {
      throw SessionError(
          where, "/continuation",
          "expected true or false, got " + shortened(manifest["continuation"].dump()));
    }
    continuation = manifest["continuation"].get<bool>();
  }
  const OutFolder out(study.out_dir, "duration.csv", study.inputs);
  std::vector<DurationPoint> rows(points.size());
  const int threads = run_points(points.size(), study.threads, nullptr, [&](std::size_t i) {
                        rows[i] = duration_row(points[i].session, points[i].state, limit);
                        return true;
                      }).threads;
  finish_duration_study(
      rows, starts, [&](std::size_t i) -> const Session& { return points[i].session; },
      continuation, limit, threads, nullptr, study.base, study.source, out.path(), context);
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
  duration
      ->add_option("--method", options->method,
                   "The optimiser of every start, before its SLSQP on x(T) = x_f (default "
                   "pso+polish)")
      ->check(CLI::IsMember(optimizer_methods()));
  duration->add_flag("--no-continuation", options->no_continuation,
                     "Only the independent starts: no continuation along T from the neighbouring "
                     "flip times' optima");
  duration->callback([options, &context] { run_duration_study(*options, context); });
}

}  // namespace felis::app::study
