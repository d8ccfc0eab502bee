// `felis study seeds`: the same session optimised from many seeds (in parallel on all cores), J,
// energy, terminal error and time per seed, with min / median / max. `felis study penalty`: energy
// against terminal error as τ varies, next to the hard-constraint optimum. `felis study duration`:
// the lowest energy of x(T) = x_f as T varies, spline against Fourier. Each writes a CSV and a PNG
// plot drawn by the project's plot widget on the headless renderer.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include "cli_support.hpp"
#include "commands/commands.hpp"
#include "felis/polish_session.hpp"

#if FELIS_WITH_UI
#include <imgui.h>

#include "felis/ui/plot.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"
#endif

namespace felis::app {

namespace {

struct StudyOptions {
  std::string session_path;
  std::string seeds = "1..10";
  std::string method;
  std::string out_dir = "study";
  int iterations = 0;
  int threads = 0;
  CLI::Option* iterations_option = nullptr;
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

// "a..b" or "a" → the seeds a … b; SessionError naming --seeds otherwise.
std::vector<std::uint64_t> parse_seed_range(const std::string& text) {
  const std::size_t dots = text.find("..");
  const auto number = [&](const std::string& part) -> std::uint64_t {
    if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos ||
        part.size() > 19) {
      throw SessionError("", "--seeds",
                         "expected a..b with seeds in [0, 10^19), got '" + text + "'");
    }
    return std::stoull(part);
  };
  const std::uint64_t first = number(text.substr(0, dots));
  const std::uint64_t last = dots == std::string::npos ? first : number(text.substr(dots + 2));
  if (last < first || last - first >= 100000) {
    throw SessionError("", "--seeds",
                       "expected a..b with a <= b and at most 100000 seeds, got '" + text + "'");
  }
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t s = first; s <= last; ++s) seeds.push_back(s);
  return seeds;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

#if FELIS_WITH_UI
void write_plot_png(const ui::PlotSpec& spec, const std::filesystem::path& path);

void write_seeds_plot(const std::vector<SeedResult>& results, const std::string& method,
                      bool with_pso, bool table_one, const std::filesystem::path& path) {
  ui::PlotSpec spec;
  spec.title = "J per seed: " + method;
  spec.x_label = "seed";
  spec.y_label = "J";
  spec.y_scale = ui::AxisScale::kLog;
  ui::PlotSeries best{method, {}, {}, IM_COL32(200, 60, 40, 255), 2.0f, false, true, true};
  ui::PlotSeries pso{"PSO alone", {}, {}, IM_COL32(60, 90, 200, 255), 2.0f, false, true, true};
  for (const SeedResult& r : results) {
    best.x.push_back(static_cast<double>(r.seed));
    best.y.push_back(r.cost);
    pso.x.push_back(static_cast<double>(r.seed));
    pso.y.push_back(r.pso_cost);
  }
  if (with_pso && method != "pso") spec.series.push_back(pso);
  spec.series.push_back(best);
  if (table_one) spec.targets.push_back({kPaperCost, "paper 64.81", IM_COL32(90, 90, 90, 255)});
  write_plot_png(spec, path);
}

// One plot, full frame, on the headless renderer, written as PNG.
void write_plot_png(const ui::PlotSpec& spec, const std::filesystem::path& path) {
  ui::RendererOptions options;
  options.backend.kind = ui::BackendKind::kHeadless;
  options.backend.width = 900;
  options.backend.height = 520;
  options.msaa_samples = 0;
  ui::Renderer renderer(options);
  ui::PlotState state;
  ui::Image image;
  for (int frame = 0; frame < 2; ++frame) {  // auto-sized items settle on the second frame
    renderer.new_frame();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
    ImGui::Begin(
        "study", nullptr,
        ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
    ui::draw_plot("study", spec, state, ImGui::GetContentRegionAvail());
    ImGui::End();
    renderer.render();
    image = renderer.read_pixels();
    renderer.end_frame();
  }
  ui::write_png(path, image);
}
#endif

void run_seeds_study(const StudyOptions& options, Context& context) {
  Session session = load_session(options.session_path);
  if (!options.method.empty()) apply_setting(session, "optimizer.method=" + options.method);
  session.result.reset();
  const std::vector<std::uint64_t> seeds = parse_seed_range(options.seeds);
  const int iterations =
      options.iterations_option->count() > 0 ? options.iterations : session.optimizer.iterations;
  MethodSettings base = method_settings(session, options.session_path);
  base.pso.threads = 1;  // the seeds run side by side, one per core
  const FlipProblem problem = make_problem(session);
  std::optional<Eigen::VectorXd> start;
  if (base.method == Method::kPolish || session.optimizer.warm_start) {
    start = decision_vector(session);
  }
  const std::filesystem::path dir = options.out_dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw SessionError("", "--out", "cannot create " + dir.string() + ": " + ec.message());
  check_writable(dir / "seeds.csv");

  std::vector<SeedResult> results(seeds.size());
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < seeds.size(); i = next++) {
      MethodSettings settings = base;
      settings.pso.seed = seeds[i];
      MethodState state;
      const auto begin = std::chrono::steady_clock::now();
      run_method(problem, settings, state, iterations, start);
      SeedResult& r = results[i];
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
      const MethodBest best = best_of(state);
      const Evaluation e = problem.evaluate(best.decision);
      r.seed = seeds[i];
      r.cost = e.cost;
      r.pso_cost = state.swarm.empty() ? e.cost : state.swarm.global_best_cost;
      r.energy = e.energy;
      r.terminal = session.problem.penalty * e.terminal_error.squaredNorm();
      r.max_error = e.terminal_error.cwiseAbs().maxCoeff();
      r.evaluations = state.swarm.evaluations;
      for (const PolishState& p : state.polishes) r.evaluations += p.evaluations;
    }
  };
  const int threads =
      std::min<int>(resolve_threads(options.threads), static_cast<int>(seeds.size()));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();

  std::ostringstream csv;
  csv << "seed,J,J_pso,energy,terminal_penalty,max_terminal_error,evaluations,seconds\n";
  csv.precision(17);
  for (const SeedResult& r : results) {
    csv << r.seed << ',' << r.cost << ',' << r.pso_cost << ',' << r.energy << ',' << r.terminal
        << ',' << r.max_error << ',' << r.evaluations << ',' << r.seconds << '\n';
  }
  write_file_atomic(dir / "seeds.csv", csv.str());

  std::ostream& out = *context.out;
  const bool with_pso = base.method != Method::kPolish;
  out << format("study seeds %s: %s, %zu seeds, %d PSO iterations each, %d threads\n",
                options.session_path.c_str(), to_string(base.method), seeds.size(),
                uses_pso(base.method) ? iterations : 0, threads);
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
  if (with_pso && base.method != Method::kPso) stats("J, PSO alone", &SeedResult::pso_cost);
  stats("energy", &SeedResult::energy);
  stats("time [s]", &SeedResult::seconds);
  if (is_table_one(session)) out << format("  (paper: J = %.2f from one run)\n", kPaperCost);
  out << "wrote " << (dir / "seeds.csv").string() << '\n';
#if FELIS_WITH_UI
  write_seeds_plot(results, to_string(base.method), with_pso, is_table_one(session),
                   dir / "seeds.png");
  out << "wrote " << (dir / "seeds.png").string() << '\n';
#else
  out << "(no plot: this felis was built without the UI)\n";
#endif
}

struct PenaltyOptions {
  std::string session_path;
  std::string tau = "10..10000";
  int steps = 7;
  std::string method;
  std::string out_dir = "study";
  int iterations = 0;
  int threads = 0;
  CLI::Option* iterations_option = nullptr;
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
      throw SessionError("", "--tau", "expected a..b with numbers 0 < a <= b, got '" + text + "'");
    }
    return v;
  };
  const double a = number(text.substr(0, dots));
  const double b = dots == std::string::npos ? a : number(text.substr(dots + 2));
  if (b < a) throw SessionError("", "--tau", "expected a <= b, got '" + text + "'");
  std::vector<double> out;
  for (int k = 0; k < steps; ++k) {
    out.push_back(steps == 1 ? a : a * std::pow(b / a, static_cast<double>(k) / (steps - 1)));
  }
  return out;
}

// Energy against terminal error as τ varies (the trade-off behind eq. 9), next to the optimum of
// the hard-constraint problem x(T) = x_f (SLSQP from the point of the largest τ).
void run_penalty_study(const PenaltyOptions& options, Context& context) {
  Session session = load_session(options.session_path);
  if (!options.method.empty()) apply_setting(session, "optimizer.method=" + options.method);
  session.result.reset();
  const std::vector<double> taus = parse_tau_range(options.tau, options.steps);
  const int iterations =
      options.iterations_option->count() > 0 ? options.iterations : session.optimizer.iterations;
  MethodSettings base = method_settings(session, options.session_path);
  base.pso.threads = 1;  // the τ points run side by side, one per core
  base.polish.algorithm = PolishAlgorithm::kLbfgs;
  std::optional<Eigen::VectorXd> start;
  if (base.method == Method::kPolish || session.optimizer.warm_start) {
    start = decision_vector(session);
  }
  const std::filesystem::path dir = options.out_dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw SessionError("", "--out", "cannot create " + dir.string() + ": " + ec.message());
  check_writable(dir / "penalty.csv");

  std::vector<PenaltyPoint> points(taus.size());
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < taus.size(); i = next++) {
      Session point_session = session;
      point_session.problem.penalty = taus[i];
      const FlipProblem problem = make_problem(point_session);
      MethodState state;
      run_method(problem, base, state, iterations, start);
      const MethodBest best = best_of(state);
      const Evaluation e = problem.evaluate(best.decision);
      PenaltyPoint& p = points[i];
      p.tau = taus[i];
      p.cost = e.cost;
      p.energy = e.energy;
      p.error_norm = e.terminal_error.norm();
      p.max_error = e.terminal_error.cwiseAbs().maxCoeff();
      p.decision = best.decision;
    }
  };
  const int threads =
      std::min<int>(resolve_threads(options.threads), static_cast<int>(taus.size()));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();

  // The hard constraint, from the soft optimum nearest to it (the largest τ).
  const FlipProblem problem = make_problem(session);
  PolishSettings hard_settings = base.polish;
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
  write_file_atomic(dir / "penalty.csv", csv.str());

  std::ostream& out = *context.out;
  out << format("study penalty %s: %s, %zu values of tau, %d PSO iterations each, %d threads\n",
                options.session_path.c_str(), to_string(base.method), taus.size(),
                uses_pso(base.method) ? iterations : 0, threads);
  out << "         tau          J     energy   |x(T)-x_f|   max|x(T)-x_f|\n";
  for (const PenaltyPoint& p : points) {
    out << format("  %10.4g %10.4f %10.4f %12.4g %15.4g\n", p.tau, p.cost, p.energy, p.error_norm,
                  p.max_error);
  }
  out << format("  x(T) = x_f (slsqp): energy %.4f, constraint violation %.3g (%s)\n",
                constrained.energy, constrained.constraint_violation, constrained.status.c_str());
  out << "wrote " << (dir / "penalty.csv").string() << '\n';
#if FELIS_WITH_UI
  ui::PlotSpec spec;
  spec.title = "Energy against terminal error as tau varies (eq. 9)";
  spec.x_label = "|x(T) - x_f|";
  spec.y_label = "energy";
  ui::PlotSeries soft{
      "soft penalty, tau " + format("%.3g", taus.front()) + " .. " + format("%.3g", taus.back()),
      {},
      {},
      IM_COL32(200, 60, 40, 255),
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
                          IM_COL32(60, 90, 200, 255)});
  write_plot_png(spec, dir / "penalty.png");
  out << "wrote " << (dir / "penalty.png").string() << '\n';
#else
  out << "(no plot: this felis was built without the UI)\n";
#endif
}

struct DurationOptions {
  std::string session_path;
  std::string duration = "1.5..5";
  int steps = 6;
  std::optional<double> torque_limit;
  std::string out_dir = "study";
  int iterations = 0;
  int threads = 0;
  CLI::Option* iterations_option = nullptr;
};

struct DurationPoint {
  double duration = 0.0;
  BasisKind basis = BasisKind::kSpline;
  double soft_cost = 0.0;    // J of pso+polish (eq. 9)
  double hard_energy = 0.0;  // energy of the x(T) = x_f optimum (SLSQP from the soft optimum)
  double violation = 0.0;    // its max |x_i(T) − x_f,i|
  double max_torque = 0.0;   // its max |u_j| over the RK4 stage times
  bool reachable = false;    // violation ≤ 1e-6 inside the domain (and within the torque limit)
};

// The lowest energy of the flip, and whether x(T) = x_f is reachable, as the flip time T varies:
// spline (the session's N and ends) against Fourier (the session's K), paper Sec. V.B.
void run_duration_study(const DurationOptions& options, Context& context) {
  Session session = load_session(options.session_path);
  session.result.reset();
  const double dt = session.problem.dt;
  const auto parse = [&](const std::string& part) {
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v) || v <= 0.0) {
      throw SessionError("", "--T",
                         "expected a..b with times 0 < a <= b [s], got '" + options.duration + "'");
    }
    return v;
  };
  const std::size_t dots = options.duration.find("..");
  const double a = parse(options.duration.substr(0, dots));
  const double b = dots == std::string::npos ? a : parse(options.duration.substr(dots + 2));
  if (b < a) throw SessionError("", "--T", "expected a <= b, got '" + options.duration + "'");
  // Every T a whole number of RK4 steps: rounded to a multiple of dt, duplicates dropped.
  std::vector<double> durations;
  for (int k = 0; k < options.steps; ++k) {
    const double t = options.steps == 1 ? a : a + (b - a) * k / (options.steps - 1);
    const double rounded = std::max(1.0, std::round(t / dt)) * dt;
    if (durations.empty() || rounded > durations.back() + 0.5 * dt) durations.push_back(rounded);
  }
  const int iterations =
      options.iterations_option->count() > 0 ? options.iterations : session.optimizer.iterations;
  session.optimizer.method = "pso+polish";
  MethodSettings base = method_settings(session, options.session_path);
  base.pso.threads = 1;
  base.polish.algorithm = PolishAlgorithm::kLbfgs;
  if (options.torque_limit) {  // the PSO searches knot values / coefficients within ±limit
    base.pso.bound_low = -*options.torque_limit;
    base.pso.bound_high = *options.torque_limit;
    base.pso.init_low = std::max(base.pso.init_low, -*options.torque_limit);
    base.pso.init_high = std::min(base.pso.init_high, *options.torque_limit);
  }
  const std::filesystem::path dir = options.out_dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw SessionError("", "--out", "cannot create " + dir.string() + ": " + ec.message());
  check_writable(dir / "duration.csv");

  const ControlsConfig controls = session.controls;
  std::vector<DurationPoint> points;
  for (double t : durations) {
    for (BasisKind kind : {BasisKind::kSpline, BasisKind::kFourier}) {
      DurationPoint p;
      p.duration = t;
      p.basis = kind;
      points.push_back(p);
    }
  }
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < points.size(); i = next++) {
      DurationPoint& p = points[i];
      Session point = session;
      point.problem.duration = p.duration;
      reshape_controls(point, p.basis, controls.intervals, controls.zero_ends, controls.harmonics);
      const FlipProblem problem = make_problem(point);
      MethodState state;
      run_method(problem, base, state, iterations, std::nullopt);
      const MethodBest best = best_of(state);
      p.soft_cost = best.cost;
      PolishSettings hard_settings = base.polish;
      hard_settings.algorithm = PolishAlgorithm::kConstrained;
      const Polish hard(hard_settings);
      PolishState constrained = hard.initialize(problem, best.decision);
      hard.run_to_convergence(problem, constrained);
      p.hard_energy = constrained.energy;
      p.violation = constrained.constraint_violation;
      const Eigen::Map<const Eigen::MatrixXd> c(
          constrained.point.data(), problem.basis().coefficients_per_input(), kInputDim);
      p.max_torque = (c.transpose() * problem.stage_weights()).cwiseAbs().maxCoeff();
      p.reachable = constrained.feasible && p.violation <= 1e-6 &&
                    (!options.torque_limit || p.max_torque <= *options.torque_limit);
    }
  };
  const int threads =
      std::min<int>(resolve_threads(options.threads), static_cast<int>(points.size()));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();

  std::ostringstream csv;
  csv.precision(17);
  csv << "T,basis,J_soft,energy_hard,violation,max_torque,reachable\n";
  for (const DurationPoint& p : points) {
    csv << p.duration << ',' << (p.basis == BasisKind::kSpline ? "spline" : "fourier") << ','
        << p.soft_cost << ',' << p.hard_energy << ',' << p.violation << ',' << p.max_torque << ','
        << (p.reachable ? "true" : "false") << '\n';
  }
  write_file_atomic(dir / "duration.csv", csv.str());

  std::ostream& out = *context.out;
  const std::string limit =
      options.torque_limit ? format(", |u| <= %g", *options.torque_limit) : std::string();
  out << format(
      "study duration %s: spline N = %d%s vs Fourier K = %d, %zu flip times, %d PSO "
      "iterations + polish each%s, %d threads\n",
      options.session_path.c_str(), controls.intervals, controls.zero_ends ? " (zero ends)" : "",
      controls.harmonics, durations.size(), iterations, limit.c_str(), threads);
  out << "      T  basis      J (soft)   energy, x(T)=x_f   violation   max|u|  reachable\n";
  for (const DurationPoint& p : points) {
    out << format("  %5.2f  %-8s %10.4f %18.4f %11.2g %8.3g  %s\n", p.duration,
                  p.basis == BasisKind::kSpline ? "spline" : "fourier", p.soft_cost, p.hard_energy,
                  p.violation, p.max_torque, p.reachable ? "yes" : "no");
  }
  out << "wrote " << (dir / "duration.csv").string() << '\n';
#if FELIS_WITH_UI
  ui::PlotSpec spec;
  spec.title = "Lowest energy of the flip x(T) = x_f against T (reachable points)";
  spec.x_label = "T [s]";
  spec.y_label = "energy";
  spec.y_scale = ui::AxisScale::kLog;
  ui::PlotSeries spline{"spline", {}, {}, IM_COL32(200, 60, 40, 255), 2.0f, true, true, true};
  ui::PlotSeries fourier{"Fourier", {}, {}, IM_COL32(60, 90, 200, 255), 2.0f, true, true, true};
  for (const DurationPoint& p : points) {
    if (!p.reachable) continue;
    ui::PlotSeries& series = p.basis == BasisKind::kSpline ? spline : fourier;
    series.x.push_back(p.duration);
    series.y.push_back(p.hard_energy);
  }
  if (spline.x.empty() && fourier.x.empty()) spec.note = "no flip time reaches x(T) = x_f";
  spec.series.push_back(spline);
  spec.series.push_back(fourier);
  write_plot_png(spec, dir / "duration.png");
  out << "wrote " << (dir / "duration.png").string() << '\n';
#else
  out << "(no plot: this felis was built without the UI)\n";
#endif
}

}  // namespace

void add_study_command(CLI::App& app, Context& context) {
  CLI::App* study = app.add_subcommand("study", "Studies over many optimisations: CSV and plot");
  study->require_subcommand(1, 1);
  auto options = std::make_shared<StudyOptions>();
  CLI::App* seeds = study->add_subcommand(
      "seeds",
      "Optimise the session from each seed (in parallel): J, energy, terminal error, time");
  seeds->add_option("SESSION", options->session_path, "Session file (JSON)")->required();
  seeds->add_option("--seeds", options->seeds, "Seeds a..b (default 1..10)");
  seeds
      ->add_option("--method", options->method,
                   "pso, polish or pso+polish (default: the session's)")
      ->check(CLI::IsMember(optimizer_methods()));
  options->iterations_option =
      seeds
          ->add_option("--iterations", options->iterations,
                       "PSO iterations per seed (default: optimizer.iterations)")
          ->check(CLI::Range(0, 10'000'000));
  seeds->add_option("--threads", options->threads, "Seeds run at once (0: all cores)")
      ->check(CLI::Range(0, 1024));
  seeds->add_option("--out", options->out_dir,
                    "Folder for seeds.csv and seeds.png (default: study)");
  seeds->callback([options, &context] { run_seeds_study(*options, context); });

  auto penalty_options = std::make_shared<PenaltyOptions>();
  CLI::App* penalty = study->add_subcommand(
      "penalty", "Energy against terminal error as tau varies, and the x(T) = x_f optimum");
  penalty->add_option("SESSION", penalty_options->session_path, "Session file (JSON)")->required();
  penalty->add_option("--tau", penalty_options->tau,
                      "tau from a to b, log-spaced (default 10..10000)");
  penalty->add_option("--steps", penalty_options->steps, "Number of tau values (default 7)")
      ->check(CLI::Range(1, 10000));
  penalty
      ->add_option("--method", penalty_options->method,
                   "pso, polish or pso+polish (default: the session's)")
      ->check(CLI::IsMember(optimizer_methods()));
  penalty_options->iterations_option =
      penalty
          ->add_option("--iterations", penalty_options->iterations,
                       "PSO iterations per tau (default: optimizer.iterations)")
          ->check(CLI::Range(0, 10'000'000));
  penalty->add_option("--threads", penalty_options->threads, "Points run at once (0: all cores)")
      ->check(CLI::Range(0, 1024));
  penalty->add_option("--out", penalty_options->out_dir,
                      "Folder for penalty.csv and penalty.png (default: study)");
  penalty->callback([penalty_options, &context] { run_penalty_study(*penalty_options, context); });
  auto duration_options = std::make_shared<DurationOptions>();
  CLI::App* duration = study->add_subcommand(
      "duration", "Lowest energy and reachability of x(T) = x_f as T varies: spline vs Fourier");
  duration->add_option("SESSION", duration_options->session_path, "Session file (JSON)")
      ->required();
  duration->add_option("--T", duration_options->duration,
                       "Flip times a..b [s], rounded to whole RK4 steps (default 1.5..5)");
  duration->add_option("--steps", duration_options->steps, "Number of flip times (default 6)")
      ->check(CLI::Range(1, 1000));
  duration
      ->add_option("--torque-limit", duration_options->torque_limit,
                   "Bound the PSO's knot values / coefficients by ±u and count a flip as "
                   "reachable only when max|u(t)| <= u")
      ->check(CLI::PositiveNumber);
  duration_options->iterations_option =
      duration
          ->add_option("--iterations", duration_options->iterations,
                       "PSO iterations per point (default: optimizer.iterations)")
          ->check(CLI::Range(0, 10'000'000));
  duration->add_option("--threads", duration_options->threads, "Points run at once (0: all cores)")
      ->check(CLI::Range(0, 1024));
  duration->add_option("--out", duration_options->out_dir,
                       "Folder for duration.csv and duration.png (default: study)");
  duration->callback(
      [duration_options, &context] { run_duration_study(*duration_options, context); });
}

}  // namespace felis::app
