// `felis study seeds`: the same session optimised from many seeds (in parallel on all cores), J,
// energy, terminal error and time per seed, with min / median / max. `felis study penalty`: energy
// against terminal error as τ varies, next to the hard-constraint optimum. `felis study duration`:
// the lowest energy of x(T) = x_f as T varies, spline against Fourier, best of several starts. Each
// writes a CSV and a PNG plot drawn by the project's plot widget on the headless renderer. Every
// point is a session; `--emit-jobs FILE` writes them with one `felis optimize` command each instead
// of running them, and `felis study collect FILE.d` turns the results into the same CSV and plot.
#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "cli_support.hpp"
#include "commands/commands.hpp"
#include "felis/io/files.hpp"
#include "felis/session/session.hpp"
#include "felis/thread_pool.hpp"

#if FELIS_WITH_UI
#include <imgui.h>

#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/ui/plot.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"
#endif

namespace felis::app {

namespace {

// What every study takes: the session, where to write, the jobs file, iterations and threads.
struct CommonStudyOptions {
  std::string session_path;
  std::string out_dir = "study";
  std::string emit_jobs;
  int iterations = 0;
  int threads = 0;
  CLI::Option* iterations_option = nullptr;
};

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

// "a..b" or "a" → the seeds a … b; SessionError naming --seeds otherwise.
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

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

#if FELIS_WITH_UI
void write_plot_png(const ui::PlotSpec& spec, const std::filesystem::path& path,
                    const Session& base);

void write_seeds_plot(const std::vector<SeedResult>& results, const std::string& method,
                      bool with_pso, const Session& base, const std::filesystem::path& path) {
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
  if (is_table_one(base)) {
    spec.targets.push_back({kPaperCost, "paper 64.81", IM_COL32(90, 90, 90, 255)});
  }
  write_plot_png(spec, path, base);
}

// One plot, full frame, on the headless renderer, written as PNG. The figure is a study's, not a
// session's, but it carries the study's base session (the points' settings before each point's
// own change: what --emit-jobs writes as base.json), so the figure opens as where the study began.
void write_plot_png(const ui::PlotSpec& spec, const std::filesystem::path& path,
                    const Session& base) {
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
  ui::write_png(path, image, {}, dump_session(base));
}
#endif

// Runs fn(i) for i in [0, n) on up to `threads` threads (0: all cores); returns the count used.
// Whatever a point throws comes back to the caller (an exception leaving a std::thread would call
// std::terminate): the first failure stops the handing out of points, and of the points that
// failed the lowest index is rethrown, so the error does not depend on the thread count. A raised
// `stop` (Ctrl-C) stops the handing out too; fn then returns false for a point it did not finish.
// `done(i, finished)` (when set) runs after point i finished, one call at a time.
struct PointsRun {
  int threads = 1;
  std::vector<char> finished;  // per point
  [[nodiscard]] std::size_t count() const {
    return static_cast<std::size_t>(std::count(finished.begin(), finished.end(), 1));
  }
  // The rows of the finished points, in their order.
  template <typename Row>
  [[nodiscard]] std::vector<Row> kept(const std::vector<Row>& rows) const {
    std::vector<Row> out;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (finished[i]) out.push_back(rows[i]);
    }
    return out;
  }
};

int point_threads(std::size_t n, int requested) {
  return std::max(
      1, std::min<int>(resolve_threads(requested), static_cast<int>(std::max<std::size_t>(n, 1))));
}

PointsRun parallel_for(std::size_t n, int requested, const std::atomic<bool>* stop,
                       const std::function<bool(std::size_t)>& fn,
                       const std::function<void(std::size_t, std::size_t)>& done = {}) {
  PointsRun run;
  run.threads = point_threads(n, requested);
  run.finished.assign(n, 0);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(n);
  std::mutex done_mutex;
  std::size_t finished = 0;
  const auto stopped = [&] { return stop != nullptr && stop->load(std::memory_order_relaxed); };
  const auto work = [&] {
    for (std::size_t i = next++; i < n && !failed && !stopped(); i = next++) {
      try {
        run.finished[i] = fn(i) ? 1 : 0;
        if (run.finished[i] && done) {
          const std::lock_guard<std::mutex> lock(done_mutex);
          done(i, ++finished);
        }
      } catch (...) {
        errors[i] = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < run.threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  return run;
}

// The study's --out folder: made when the study starts (so that its outputs are checked before
// any point runs), and removed again when the study ends without writing into it (stopped before
// a point finished, a full disk) — if it is still empty and this study made it.
class OutFolder {
 public:
  OutFolder(const std::string& out_dir, const char* csv_name, const io::Inputs& inputs);
  ~OutFolder() { remove_made(); }
  OutFolder(const OutFolder&) = delete;
  OutFolder& operator=(const OutFolder&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  // The folders this study made (path_ and the parents that were missing), while still empty.
  void remove_made() const {
    std::error_code ec;
    for (const std::filesystem::path& folder : made_) {
      if (!std::filesystem::is_empty(folder, ec) || ec || !std::filesystem::remove(folder, ec)) {
        return;
      }
    }
  }

  std::filesystem::path path_;
  std::vector<std::filesystem::path> made_;  // innermost first
};

// The first line of a study that runs its points here (once its signal handlers are in place).
void announce_points(const char* study, std::size_t points, int requested, Context& context) {
  const int threads = point_threads(points, requested);
  *context.err << format(
      "study %s: %zu point%s, %d at a time (Ctrl-C stops and keeps the finished "
      "ones)\n",
      study, points, points == 1 ? "" : "s", threads);
}

// What a study says and does when a signal stopped it: the finished points are reported and
// written (a study of hours keeps what it did), and the exit code is the signal's; with none
// finished nothing is written. Returns true when there is something to report.
bool report_interruption(const char* study, const PointsRun& run, std::size_t reported,
                         std::size_t whole, const InterruptGuard& interrupt, Context& context) {
  if (!interrupt.requested() || run.count() == run.finished.size()) return true;
  context.exit_code = interrupt.exit_code();
  if (reported == 0) {
    *context.err << format("study %s: interrupted before a point finished; nothing written\n",
                           study);
    return false;
  }
  *context.err << format(
      "study %s: interrupted: %zu of %zu points finished; the results below and the files hold "
      "those alone\n",
      study, reported, whole);
  return true;
}

// The CSV and its plot (same name, .png) must not replace what the study read: a session named
// seeds.png given with --out . was overwritten by the plot after the whole study had run.
OutFolder::OutFolder(const std::string& out_dir, const char* csv_name, const io::Inputs& inputs)
    : path_(out_dir) {
  std::error_code ec;
  for (std::filesystem::path folder = std::filesystem::absolute(path_, ec).lexically_normal();
       !ec && !folder.empty() && !std::filesystem::exists(std::filesystem::symlink_status(folder));
       folder = folder.parent_path()) {
    if (folder == folder.parent_path()) break;
    made_.push_back(folder);
  }
  std::filesystem::create_directories(path_, ec);
  if (ec) {
    throw SessionError("", "--out", "cannot create " + path_.string() + ": " + ec.message());
  }
  try {
    check_writable(path_ / csv_name, inputs);
    check_writable((path_ / csv_name).replace_extension(".png"), inputs);
  } catch (...) {
    remove_made();
    throw;
  }
}

// Every point is a session `felis optimize` accepts, checked before anything runs or is written:
// a point the study made invalid (a tau above the range, a torque limit that empties the initial
// box, the polish on a dopri5 problem) is exit 2 naming its JSON pointer, not a worker's failure.
void validate_points(const std::vector<Session>& points, const std::string& source) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    try {
      validate_session(points[i], source);  // the polish settings too
    } catch (const SessionError& e) {
      throw SessionError(source, e.path(), e.message() + format(" (in point %zu of the study)", i));
    }
  }
}

// One optimisation of a study: the point's session, run the way `felis optimize` runs it (particle
// 0 at the controls with warm_start, the polish from the controls).
struct PointRun {
  MethodState state;
  double seconds = 0.0;
};

// Empty when `stop` was raised before the point's run was complete.
std::optional<PointRun> run_point(const Session& point, const std::string& name,
                                  const std::atomic<bool>* stop) {
  MethodSettings settings = method_settings(point, name);
  settings.pso.threads = 1;  // the points run side by side, one per core
  const FlipProblem problem = make_problem(point);
  std::optional<Eigen::VectorXd> start;
  if (settings.method == Method::kPolish || point.optimizer.warm_start) {
    start = decision_vector(point);
  }
  PointRun run;
  const auto begin = std::chrono::steady_clock::now();
  if (!begin_run(problem, settings, run.state, point.optimizer.iterations, start, stop)) {
    return std::nullopt;
  }
  const MethodDriver driver(settings);
  while (driver.advance(problem, run.state, stop)) {
  }
  if (has_work_left(run.state)) return std::nullopt;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return run;
}

// --emit-jobs FILE: FILE.d/ holds base.json (the study's session), one session per point and
// study.json (what collect needs); FILE one `felis optimize` command per point, its --json summary
// redirected next to its session (its progress to a .log). Paths are absolute (a shared file system
// across machines).
std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void emit_jobs(const std::string& jobs_file, const std::string& study, const Session& base,
               const std::vector<Session>& points, Json extra, const io::Inputs& inputs,
               Context& context) {
  namespace fs = std::filesystem;
  // Before anything is made: --emit-jobs naming the session replaced it by the job list.
  check_writable(jobs_file, inputs);
  const fs::path file = fs::absolute(jobs_file);
  const fs::path dir = file.string() + ".d";
  // One command a line: a path with a line break (or another control character) would split one.
  const std::string name = file.string();
  if (std::any_of(name.begin(), name.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
    throw SessionError("", "--emit-jobs",
                       "the job file's path may not hold control characters (line breaks, tabs): "
                       "the job list has one command a line");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw SessionError("", "--emit-jobs", "cannot create " + dir.string() + ": " + ec.message());
  }
  check_writable(file, inputs);
  const fs::path felis = fs::read_symlink("/proc/self/exe", ec);
  const std::string program = ec ? std::string("felis") : felis.string();
  save_session_atomic(base, dir / "base.json", inputs);
  Json manifest = Json::object();
  manifest["study"] = study;
  for (auto& [key, value] : extra.items()) manifest[key] = value;
  Json list = Json::array();
  std::ostringstream jobs;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string stem = format("point-%04zu", i);
    save_session_atomic(points[i], dir / (stem + ".json"), inputs);
    list.push_back({{"session", stem + ".json"},
                    {"output", stem + ".out.json"},
                    {"result", stem + ".result.json"}});
    jobs << shell_quote(program) << " optimize " << shell_quote((dir / (stem + ".json")).string())
         << " --iterations " << points[i].optimizer.iterations << " --threads 1 -o "
         << shell_quote((dir / (stem + ".out.json")).string()) << " --json > "
         << shell_quote((dir / (stem + ".result.json")).string()) << " 2> "
         << shell_quote((dir / (stem + ".log")).string()) << '\n';
  }
  manifest["points"] = list;
  io::write_file(dir / "study.json", manifest.dump(2) + "\n");
  io::write_file(file, jobs.str());
  std::ostream& out = *context.out;
  out << format("study %s: %zu jobs, one `felis optimize` each\n", study.c_str(), points.size());
  out << "wrote " << file.string() << " and " << dir.string() << "/\n";
  out << "run them, e.g.: parallel < " << file.string() << "\nthen: felis study collect "
      << dir.string() << '\n';
}

// A finished job read back by collect: its output session and run state, its wall time.
struct CollectedPoint {
  Session session;
  MethodState state;
  double seconds = 0.0;
};

// `missing` is said when the file cannot be read, `hint` after a parse error.
Json read_json_file(const std::filesystem::path& path, const std::string& missing,
                    const std::string& hint = {}) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw SessionError(path.string(), "", "cannot read: " + missing);
  }
  const std::string text = io::read_file(path, io::kMaxSessionBytes, "a study file").text;
  // Read as every Felis file is read: line and column, depth, duplicate keys, out-of-range numbers.
  try {
    return parse_json(text, path.string());
  } catch (const SessionError& e) {
    if (hint.empty()) throw;
    throw SessionError(e.source(), e.path(), e.message() + " (" + hint + ")");
  }
}

// A file named by study.json: a name inside DIR, as --emit-jobs writes them.
std::filesystem::path job_file(const std::filesystem::path& dir, const Json& name,
                               const std::string& where, const std::string& path) {
  const std::string text = name.get<std::string>();
  const std::filesystem::path relative(text);
  if (text.empty() || relative.is_absolute() ||
      std::any_of(relative.begin(), relative.end(),
                  [](const auto& part) { return part == ".."; })) {
    throw SessionError(where, path,
                       "expected a file name inside the folder, got \"" + shortened(text) + "\"");
  }
  return dir / relative;
}

std::vector<CollectedPoint> collect_points(const std::filesystem::path& dir, const Json& manifest) {
  const std::string where = (dir / "study.json").string();
  if (!manifest.contains("points") || !manifest["points"].is_array()) {
    throw SessionError(where, "/points", "expected an array of points");
  }
  std::vector<CollectedPoint> points;
  // Each file and each point (its session without the result) once: a point listed twice would
  // count twice in the statistics.
  std::map<std::string, std::string> files;
  std::map<std::string, std::size_t> settings;
  for (std::size_t i = 0; i < manifest["points"].size(); ++i) {
    const Json& p = manifest["points"][i];
    const std::string path = format("/points/%zu", i);
    if (!p.is_object() || !p.contains("output") || !p["output"].is_string() ||
        !p.contains("result") || !p["result"].is_string()) {
      throw SessionError(where, path, "expected {\"output\": file, \"result\": file}");
    }
    const std::filesystem::path output = job_file(dir, p["output"], where, path + "/output");
    const std::filesystem::path result = job_file(dir, p["result"], where, path + "/result");
    for (const auto& [key, file] : {std::pair{"/output", output}, std::pair{"/result", result}}) {
      const std::string name = file.lexically_normal().string();
      const auto [at, fresh] = files.emplace(name, path + key);
      if (!fresh) {
        throw SessionError(where, path + key,
                           "\"" + shortened(p[key + 1].get<std::string>()) +
                               "\" is already named at " + at->second);
      }
    }
    CollectedPoint point;
    point.session = load_session(output);
    if (!point.session.result) throw SessionError(output.string(), "/result", "no result");
    point.state = method_state(point.session, output.string());
    if (point.state.empty()) throw SessionError(output.string(), "/result", "no run state");
    Session without_result = point.session;
    without_result.result.reset();
    const auto [same, fresh] = settings.emplace(dump_session(without_result), i);
    if (!fresh) {
      throw SessionError(where, path,
                         format("the same point as /points/%zu (its session differs only in its "
                                "result)",
                                same->second));
    }
    const Json summary = read_json_file(result, "has its job run?", "did its job fail?");
    if (!summary.is_object()) {
      throw SessionError(result.string(), "", "expected the --json summary of optimize");
    }
    // The summary is the run's: J as its session holds it, a time >= 0.
    if (!summary.contains("J") || !summary["J"].is_number()) {
      throw SessionError(result.string(), "/J",
                         "expected a number (the --json summary of optimize), got " +
                             (summary.contains("J") ? shortened(summary["J"].dump()) : "nothing"));
    }
    if (summary["J"].get<double>() != point.session.result->cost) {
      throw SessionError(result.string(), "/J",
                         "expected the J of " + output.filename().string() + " (" +
                             format_value(point.session.result->cost) + "), got " +
                             shortened(summary["J"].dump()));
    }
    if (!summary.contains("seconds") || !summary["seconds"].is_number() ||
        !(summary["seconds"].get<double>() >= 0.0)) {
      throw SessionError(result.string(), "/seconds",
                         "expected a number >= 0 (the --json summary of optimize)");
    }
    point.seconds = summary["seconds"].get<double>();
    points.push_back(std::move(point));
  }
  return points;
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
#if FELIS_WITH_UI
  write_seeds_plot(results, to_string(method), with_pso, base, dir / "seeds.png");
  out << "wrote " << (dir / "seeds.png").string() << '\n';
#else
  out << "(no plot: this felis was built without the UI)\n";
#endif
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
  const OutFolder dir(options.out_dir, "seeds.csv", inputs_of({options.session_path}));
  const InterruptGuard interrupt;
  announce_points("seeds", seeds.size(), options.threads, context);
  std::vector<SeedResult> results(seeds.size());
  const PointsRun run = parallel_for(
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
#if FELIS_WITH_UI
  ui::PlotSpec spec;
  spec.title = "Energy against terminal error as tau varies (eq. 9)";
  spec.x_label = "|x(T) - x_f|";
  spec.y_label = "energy";
  ui::PlotSeries soft{"soft penalty, tau " + format("%.3g", points.front().tau) + " .. " +
                          format("%.3g", points.back().tau),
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
  write_plot_png(spec, dir / "penalty.png", session);
  out << "wrote " << (dir / "penalty.png").string() << '\n';
#else
  out << "(no plot: this felis was built without the UI)\n";
#endif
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
  const OutFolder dir(options.out_dir, "penalty.csv", inputs_of({options.session_path}));
  const InterruptGuard interrupt;
  announce_points("penalty", taus.size(), options.threads, context);
  std::vector<PenaltyPoint> points(taus.size());
  const PointsRun run = parallel_for(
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

void report_duration(const std::vector<DurationPoint>& points, [[maybe_unused]] const Session& base,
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
#if FELIS_WITH_UI
  ui::PlotSpec spec;
  spec.title = "Lowest energy of the flip x(T) = x_f against T (reachable points, best of " +
               std::to_string(points.empty() ? 1 : points.front().starts) + " starts)";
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
  write_plot_png(spec, dir / "duration.png", base);
  out << "wrote " << (dir / "duration.png").string() << '\n';
#else
  out << "(no plot: this felis was built without the UI)\n";
#endif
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
  const OutFolder dir(options.out_dir, "duration.csv", inputs_of({options.session_path}));
  const InterruptGuard interrupt;
  announce_points("duration", sessions.size(), options.threads, context);
  std::vector<DurationPoint> rows(sessions.size());
  const PointsRun run = parallel_for(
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

struct CollectOptions {
  std::string dir;
  std::string out_dir;
  int threads = 0;
};

// `felis study collect DIR`: the results of the jobs --emit-jobs wrote, as the study's CSV and
// plot.
void run_collect(const CollectOptions& options, Context& context) {
  const std::filesystem::path dir = options.dir;
  const std::string where = (dir / "study.json").string();
  const Json manifest = read_json_file(
      dir / "study.json", "DIR should be the FILE.d folder that --emit-jobs FILE wrote");
  if (!manifest.is_object() || !manifest.contains("study") || !manifest["study"].is_string() ||
      (manifest["study"] != "seeds" && manifest["study"] != "penalty" &&
       manifest["study"] != "duration")) {
    throw SessionError(where, "/study", "expected \"seeds\", \"penalty\" or \"duration\"");
  }
  const std::string study = manifest["study"].get<std::string>();
  const Session base = load_session(dir / "base.json");
  const std::vector<CollectedPoint> points = collect_points(dir, manifest);
  if (points.empty()) throw SessionError(where, "/points", "no points");
  const std::string out_dir = options.out_dir.empty() ? dir.string() : options.out_dir;
  const std::string source = "collect " + dir.string();
  // Every file collect read: a study.json naming an output seeds.csv had it replaced by the CSV.
  io::Inputs inputs = inputs_of({dir / "study.json", dir / "base.json"});
  for (std::size_t i = 0; i < manifest["points"].size(); ++i) {
    const std::string path = format("/points/%zu", i);
    for (const char* key : {"output", "result"}) {
      const auto id =
          io::file_id(job_file(dir, manifest["points"][i][key], where, path + "/" + key));
      if (id) inputs.push_back(*id);
    }
  }
  if (study == "seeds") {
    const OutFolder out(out_dir, "seeds.csv", inputs);
    std::vector<SeedResult> results;
    for (const CollectedPoint& p : points)
      results.push_back(seed_row(p.session, p.state, p.seconds));
    const Method method = parse_method(base.optimizer.method);
    report_seeds(
        results, base,
        format("study seeds, %s: %s, %zu seeds, %d PSO iterations each\n", source.c_str(),
               to_string(method), results.size(), uses_pso(method) ? base.optimizer.iterations : 0),
        out.path(), context);
  } else if (study == "penalty") {
    const OutFolder out(out_dir, "penalty.csv", inputs);
    std::vector<PenaltyPoint> rows;
    for (const CollectedPoint& p : points) rows.push_back(penalty_row(p.session, p.state));
    const Method method = parse_method(base.optimizer.method);
    report_penalty(
        rows, base,
        format("study penalty, %s: %s, %zu values of tau, %d PSO iterations each\n", source.c_str(),
               to_string(method), rows.size(), uses_pso(method) ? base.optimizer.iterations : 0),
        out.path(), context);
  } else if (study == "duration") {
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
    const OutFolder out(out_dir, "duration.csv", inputs);
    std::vector<DurationPoint> rows(points.size());
    const int threads = parallel_for(points.size(), options.threads, nullptr, [&](std::size_t i) {
                          rows[i] = duration_row(points[i].session, points[i].state, limit);
                          return true;
                        }).threads;
    report_duration(
        best_of_starts(rows, starts), base,
        duration_headline(source, base, points.size() / (2 * starts), starts, limit, threads),
        out.path(), context);
  } else {
    throw SessionError(where, "/study",
                       "expected \"seeds\", \"penalty\" or \"duration\", got \"" + study + "\"");
  }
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

// SESSION, --iterations, --threads, --out and --emit-jobs, the same on every study; `point` names
// one point of the study in the help ("seed", "tau", "point") and `kind` its files.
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

void add_study_command(CLI::App& app, Context& context) {
  CLI::App* study = app.add_subcommand("study", "Studies over many optimisations: CSV and plot");
  study->require_subcommand(1, 1);
  auto options = std::make_shared<StudyOptions>();
  CLI::App* seeds = study->add_subcommand(
      "seeds",
      "Optimise the session from each seed (in parallel): J, energy, terminal error, time");
  add_common_study_options(seeds, *options, "seed", "seeds");
  seeds->add_option("--seeds", options->seeds, "Seeds a..b (default 1..10)");
  seeds
      ->add_option("--method", options->method,
                   "pso, polish or pso+polish (default: the session's)")
      ->check(CLI::IsMember(optimizer_methods()));
  seeds->callback([options, &context] { run_seeds_study(*options, context); });

  auto penalty_options = std::make_shared<PenaltyOptions>();
  CLI::App* penalty = study->add_subcommand(
      "penalty", "Energy against terminal error as tau varies, and the x(T) = x_f optimum");
  add_common_study_options(penalty, *penalty_options, "tau", "penalty");
  penalty->add_option("--tau", penalty_options->tau,
                      "tau from a to b, log-spaced (default 10..10000)");
  penalty->add_option("--steps", penalty_options->steps, "Number of tau values (default 7)")
      ->check(CLI::Range(1, 10000));
  penalty
      ->add_option("--method", penalty_options->method,
                   "pso, polish or pso+polish (default: the session's)")
      ->check(CLI::IsMember(optimizer_methods()));
  penalty->callback([penalty_options, &context] { run_penalty_study(*penalty_options, context); });
  auto duration_options = std::make_shared<DurationOptions>();
  CLI::App* duration = study->add_subcommand(
      "duration", "Lowest energy and reachability of x(T) = x_f as T varies: spline vs Fourier");
  add_common_study_options(duration, *duration_options, "point", "duration");
  duration->add_option("--T", duration_options->duration,
                       "Flip times a..b [s], rounded to whole RK4 steps (default 1.5..5)");
  duration->add_option("--steps", duration_options->steps, "Number of flip times (default 6)")
      ->check(CLI::Range(1, 1000));
  duration
      ->add_option("--torque-limit", duration_options->torque_limit,
                   "Bound the PSO's knot values / coefficients by ±u and count a flip as "
                   "reachable only when max|u(t)| <= u")
      ->check(number_in_range(0.0, kMaxTorqueLimit, "(0, 1000000]"));
  duration
      ->add_option("--starts", duration_options->starts,
                   "Deterministic starts per point (PSO seeds seed, seed + 1, ...), the best kept "
                   "(default 4)")
      ->check(CLI::Range(1, kMaxStarts));
  duration->callback(
      [duration_options, &context] { run_duration_study(*duration_options, context); });

  auto collect_options = std::make_shared<CollectOptions>();
  CLI::App* collect = study->add_subcommand(
      "collect", "Gather the results of the jobs --emit-jobs wrote into the study's CSV and plot");
  collect->add_option("DIR", collect_options->dir, "The FILE.d folder --emit-jobs FILE wrote")
      ->required();
  collect->add_option("--out", collect_options->out_dir,
                      "Folder for the CSV and the plot (default: DIR)");
  collect
      ->add_option("--threads", collect_options->threads,
                   "Threads for the final SLSQP of duration points (0: all cores)")
      ->check(CLI::Range(0, 1024));
  collect->callback([collect_options, &context] { run_collect(*collect_options, context); });
}

}  // namespace felis::app
