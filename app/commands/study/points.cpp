// The points of a study, run side by side on the engine's ThreadPool, and what every study does
// around them: its --out folder, its messages when a signal stops it, the check of its points and
// the figure it writes through the draw library (study.hpp).
#include <algorithm>
#include <chrono>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <system_error>

#include "commands/study/study.hpp"
#include "draw/draw_api.hpp"
#include "draw_library.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/thread_pool.hpp"

namespace felis::app::study {

std::size_t PointsRun::count() const {
  return static_cast<std::size_t>(std::count(finished.begin(), finished.end(), 1));
}

int point_threads(std::size_t n, int requested) {
  return std::max(
      1, std::min<int>(resolve_threads(requested), static_cast<int>(std::max<std::size_t>(n, 1))));
}

PointsRun run_points(std::size_t n, int requested, const std::atomic<bool>* stop,
                     const std::function<bool(std::size_t)>& fn,
                     const std::function<void(std::size_t, std::size_t)>& done) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::length_error(format("a study of %zu points is more than the pool hands out", n));
  }
  PointsRun run;
  run.threads = point_threads(n, requested);
  run.finished.assign(n, 0);
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(n);
  std::mutex done_mutex;
  std::size_t finished = 0;
  const auto stopped = [&] { return stop != nullptr && stop->load(std::memory_order_relaxed); };
  // The pool hands out the indices in order; a point handed out after a failure or a stop is
  // skipped, as one never handed out. The pool's tasks must not throw: each point's error is kept.
  ThreadPool pool(run.threads);
  pool.parallel_for(static_cast<int>(n), [&](int task) {
    const auto i = static_cast<std::size_t>(task);
    if (failed || stopped()) return;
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
  });
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  return run;
}

void OutFolder::remove_made() const {
  std::error_code ec;
  for (const std::filesystem::path& folder : made_) {
    if (!std::filesystem::is_empty(folder, ec) || ec || !std::filesystem::remove(folder, ec)) {
      return;
    }
  }
}

void announce_points(const char* study, std::size_t points, int requested, Context& context) {
  const int threads = point_threads(points, requested);
  *context.err << format(
      "study %s: %zu point%s, %d at a time (Ctrl-C stops and keeps the finished "
      "ones)\n",
      study, points, points == 1 ? "" : "s", threads);
}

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

// A session named seeds.png given with --out . was once overwritten by the plot after the whole
// study had run: the CSV and the plot are checked against the inputs first.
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

void validate_points(const std::vector<Session>& points, const std::string& source) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    try {
      validate_session(points[i], source);  // the polish settings too
    } catch (const SessionError& e) {
      throw SessionError(source, e.path(), e.message() + format(" (in point %zu of the study)", i));
    }
  }
}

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

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

void check_figure_writer() {
  if (DrawLibrary::built()) DrawLibrary::check_present();
}

void write_figure(const ui::PlotSpec& spec, const std::filesystem::path& path, const Session& base,
                  Context& context) {
  if (!DrawLibrary::built()) {
    *context.out << "(no plot: this felis was built without the UI)\n";
    return;
  }
  context.draw->api().write_plot_png(path, spec, {}, dump_session(base));
  *context.out << "wrote " << path.string() << '\n';
}

}  // namespace felis::app::study
