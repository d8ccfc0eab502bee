// `felis study seeds`: the same session optimised from many seeds (in parallel on all cores): J,
// energy, terminal error and time per seed, with min / median / max, as a table, a CSV and a plot;
// with a list of methods (--method pso,pso+polish,mlsl) every seed runs with each, side by side.
#include <algorithm>
#include <array>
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
  std::string method;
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

// --method's list ("pso,pso+polish,mlsl"): each a method name, none twice.
std::vector<std::string> parse_method_list(const std::string& text) {
  std::vector<std::string> methods;
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = text.find(',', from);
    const std::string name = text.substr(from, comma == std::string::npos ? comma : comma - from);
    try {
      (void)parse_method(name);
    } catch (const std::invalid_argument& e) {
      throw SessionError("", "--method", e.what());
    }
    if (std::find(methods.begin(), methods.end(), name) != methods.end()) {
      throw SessionError("", "--method", "method '" + name + "' is listed twice");
    }
    methods.push_back(name);
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return methods;
}

// The methods of the rows, in their order of first appearance.
std::vector<std::string> methods_of(const std::vector<SeedResult>& results) {
  std::vector<std::string> methods;
  for (const SeedResult& r : results) {
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) {
      methods.push_back(r.method);
    }
  }
  return methods;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

// J per seed, log scale: each method, the PSO alone before a single method, and the paper's J
// for Table I.
ui::PlotSpec seeds_plot(const std::vector<SeedResult>& results, bool with_pso,
                        const Session& base) {
  const std::vector<std::string> methods = methods_of(results);
  ui::PlotSpec spec;
  spec.title = "J per seed: " + joined(methods);
  spec.x_label = "seed";
  spec.y_label = "J";
  spec.y_scale = ui::AxisScale::kLog;
  const std::array<ui::Colour, 4> colours = {ui::rgba(200, 60, 40, 255), ui::rgba(40, 150, 80, 255),
                                             ui::rgba(150, 80, 180, 255),
                                             ui::rgba(200, 150, 30, 255)};
  ui::PlotSeries pso{"PSO alone", {}, {}, ui::rgba(60, 90, 200, 255), 2.0f, false, true, true};
  for (const SeedResult& r : results) {
    pso.x.push_back(static_cast<double>(r.seed));
    pso.y.push_back(r.pso_cost);
  }
  if (with_pso && methods.size() == 1 && methods.front() != "pso") spec.series.push_back(pso);
  for (std::size_t m = 0; m < methods.size(); ++m) {
    ui::PlotSeries best{methods[m], {}, {}, colours[m % colours.size()], 2.0f, false, true, true};
    for (const SeedResult& r : results) {
      if (r.method != methods[m]) continue;
      best.x.push_back(static_cast<double>(r.seed));
      best.y.push_back(r.cost);
    }
    spec.series.push_back(best);
  }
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
  r.method = point.optimizer.method;
  r.seconds = seconds;
  r.seed = point.optimizer.pso.seed;
  r.cost = e.cost;
  r.pso_cost = state.swarm.empty() ? e.cost : state.swarm.global_best_cost;
  r.energy = e.energy;
  r.terminal = point.problem.penalty * e.terminal_error.squaredNorm();
  r.max_error = e.terminal_error.cwiseAbs().maxCoeff();
  r.evaluations = total_evaluations(state);
  return r;
}

void report_seeds(const std::vector<SeedResult>& results, const Session& base,
                  const std::string& headline, const std::filesystem::path& dir, Context& context) {
  const std::vector<std::string> methods = methods_of(results);
  std::ostringstream csv;
  csv << "method,seed,J,J_pso,energy,terminal_penalty,max_terminal_error,evaluations,seconds\n";
  csv.precision(17);
  for (const SeedResult& r : results) {
    csv << r.method << ',' << r.seed << ',' << r.cost << ',' << r.pso_cost << ',' << r.energy << ','
        << r.terminal << ',' << r.max_error << ',' << r.evaluations << ',' << r.seconds << '\n';
  }
  // Committed after the plot: a plot that cannot be written (a full disk) leaves no new CSV.
  io::AtomicFile csv_file(dir / "seeds.csv");
  csv_file.write(csv.str());

  std::ostream& out = *context.out;
  out << headline;
  bool with_pso = false;
  for (const std::string& name : methods) {
    const Method method = parse_method(name);
    with_pso = with_pso || uses_pso(method);
    std::vector<SeedResult> rows;
    for (const SeedResult& r : results) {
      if (r.method == name) rows.push_back(r);
    }
    if (methods.size() > 1) out << name << ":\n";
    out << "  seed          J    J (PSO alone)     energy   max|x(T)-x_f|  evaluations   time "
           "[s]\n";
    for (const SeedResult& r : rows) {
      out << format("  %4llu %10.4f %16.4f %10.4f %15.3g %12lld %10.3f\n",
                    static_cast<unsigned long long>(r.seed), r.cost, r.pso_cost, r.energy,
                    r.max_error, static_cast<long long>(r.evaluations), r.seconds);
    }
    const auto stats = [&](const char* label, const auto& field, const char* number) {
      std::vector<double> v;
      for (const SeedResult& r : rows) v.push_back(field(r));
      const std::string f =
          std::string("  %-14s min ") + number + "  median " + number + "  max " + number + "\n";
      out << format(f.c_str(), label, *std::min_element(v.begin(), v.end()), median(v),
                    *std::max_element(v.begin(), v.end()));
    };
    stats(
        "J", [](const SeedResult& r) { return r.cost; }, "%.4f");
    if (uses_pso(method) && method != Method::kPso) {
      stats(
          "J, PSO alone", [](const SeedResult& r) { return r.pso_cost; }, "%.4f");
    }
    stats(
        "energy", [](const SeedResult& r) { return r.energy; }, "%.4f");
    stats(
        "evaluations", [](const SeedResult& r) { return static_cast<double>(r.evaluations); },
        "%.0f");
    stats(
        "time [s]", [](const SeedResult& r) { return r.seconds; }, "%.4f");
  }
  if (methods.size() > 1) {
    out << "  method        J: min      median         max   evaluations: median   time [s]: "
           "median\n";
    for (const std::string& name : methods) {
      std::vector<double> j, evaluations, seconds;
      for (const SeedResult& r : results) {
        if (r.method != name) continue;
        j.push_back(r.cost);
        evaluations.push_back(static_cast<double>(r.evaluations));
        seconds.push_back(r.seconds);
      }
      out << format("  %-12s %9.4f %11.4f %11.4f %21.0f %18.4f\n", name.c_str(),
                    *std::min_element(j.begin(), j.end()), median(j),
                    *std::max_element(j.begin(), j.end()), median(evaluations), median(seconds));
    }
  }
  if (is_table_one(base)) out << format("  (paper: J = %.2f from one run)\n", kPaperCost);
  write_figure(seeds_plot(results, with_pso, base), dir / "seeds.png", base, context);
  csv_file.commit();
  out << "wrote " << (dir / "seeds.csv").string() << '\n';
}

void run_seeds_study(const StudyOptions& options, Context& context) {
  Session session = load_session(options.session_path);
  const std::vector<std::string> methods = options.method.empty()
                                               ? std::vector<std::string>{session.optimizer.method}
                                               : parse_method_list(options.method);
  apply_setting(session, "optimizer.method=" + methods.front());
  session.result.reset();
  if (options.iterations_option->count() > 0) session.optimizer.iterations = options.iterations;
  const std::vector<std::uint64_t> seeds = parse_seed_range(options.seeds);
  (void)method_settings(session, options.session_path);
  // One point per method and seed, method by method. An mlsl point runs optimizer.mlsl.units
  // units, as `felis optimize` does (its runs are given optimizer.iterations).
  std::vector<Session> points;
  for (const std::string& method : methods) {
    for (const std::uint64_t seed : seeds) {
      Session point = session;
      point.optimizer.method = method;
      point.optimizer.pso.seed = seed;
      if (method == "mlsl") point.optimizer.iterations = point.optimizer.mlsl.units;
      points.push_back(std::move(point));
    }
  }
  validate_points(points, options.session_path);
  if (!options.emit_jobs.empty()) {
    emit_jobs(options.emit_jobs, "seeds", session, points, Json::object(),
              inputs_of({options.session_path}), context);
    return;
  }
  check_figure_writer();
  const OutFolder dir(options.out_dir, "seeds.csv", inputs_of({options.session_path}));
  const InterruptGuard interrupt;
  announce_points("seeds", points.size(), options.threads, context);
  std::vector<SeedResult> results(points.size());
  const PointsRun run = run_points(
      points.size(), options.threads, interrupt.stop_flag(),
      [&](std::size_t i) {
        const std::optional<PointRun> point =
            run_point(points[i], options.session_path, interrupt.stop_flag());
        if (point) results[i] = seed_row(points[i], point->state, point->seconds);
        return point.has_value();
      },
      [&](std::size_t i, std::size_t finished) {
        *context.err << format("study seeds: %zu of %zu points done (%s, seed %llu: J = %.4f)\n",
                               finished, points.size(), results[i].method.c_str(),
                               static_cast<unsigned long long>(results[i].seed), results[i].cost);
      });
  const std::vector<SeedResult> finished = run.kept(results);
  if (!report_interruption("seeds", run, finished.size(), points.size(), interrupt, context)) {
    return;
  }
  report_seeds(finished, session,
               format("study seeds %s: %s, %zu seeds, %d PSO iterations each, %d threads\n",
                      options.session_path.c_str(), joined(methods).c_str(), seeds.size(),
                      session.optimizer.iterations, run.threads),
               dir.path(), context);
}

}  // namespace

void collect_seeds(const CollectedStudy& study, Context& context) {
  const OutFolder out(study.out_dir, "seeds.csv", study.inputs);
  std::vector<SeedResult> results;
  for (const CollectedPoint& p : study.points) {
    results.push_back(seed_row(p.session, p.state, p.seconds));
  }
  const std::vector<std::string> methods = methods_of(results);
  report_seeds(
      results, study.base,
      format("study seeds, %s: %s, %zu points, %d PSO iterations each\n", study.source.c_str(),
             joined(methods).c_str(), results.size(), study.base.optimizer.iterations),
      out.path(), context);
}

void add_seeds_command(CLI::App& study, Context& context) {
  auto options = std::make_shared<StudyOptions>();
  CLI::App* seeds = study.add_subcommand(
      "seeds",
      "Optimise the session from each seed (in parallel): J, energy, terminal error, time");
  add_common_study_options(seeds, *options, "seed", "seeds");
  seeds->add_option("--seeds", options->seeds, "Seeds a..b (default 1..10)");
  seeds->add_option("--method", options->method,
                    "pso, polish, pso+polish or mlsl, or a list of them side by side "
                    "(pso,pso+polish,mlsl; default: the session's)");
  seeds->callback([options, &context] { run_seeds_study(*options, context); });
}

}  // namespace felis::app::study
