// What the studies share (`felis study seeds|penalty|duration|collect`): their common options, the
// points run side by side on the engine's ThreadPool, the --out folder, the jobs --emit-jobs writes
// and collect reads back, and the figure each writes through the draw library. One file per study
// (seeds.cpp, penalty.cpp, duration.cpp) holds its rows, its report and its command; points.cpp
// and jobs.cpp the rest.
//
// [SECTION] options and commands
// [SECTION] points (points.cpp)
// [SECTION] jobs and collect (jobs.cpp)
// [SECTION] the studies, as collect calls them (seeds.cpp, penalty.cpp, duration.cpp)
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "context.hpp"
#include "felis/session/format.hpp"
#include "felis/session/session.hpp"
#include "felis/ui/plot_spec.hpp"

namespace felis::app::study {

// [SECTION] options and commands

// What every study takes: the session, where to write, the jobs file, iterations and threads.
struct CommonStudyOptions {
  std::string session_path;
  std::string out_dir = "study";
  std::string emit_jobs;
  int iterations = 0;
  int threads = 0;
  CLI::Option* iterations_option = nullptr;
};

// SESSION, --iterations, --threads, --out and --emit-jobs, the same on every study; `point` names
// one point of the study in the help ("seed", "tau", "point") and `kind` its files.
void add_common_study_options(CLI::App* cmd, CommonStudyOptions& options, const std::string& point,
                              const std::string& kind);

void add_seeds_command(CLI::App& study, Context& context);
void add_penalty_command(CLI::App& study, Context& context);
void add_duration_command(CLI::App& study, Context& context);
void add_collect_command(CLI::App& study, Context& context);

// [SECTION] points (points.cpp)

// The outcome of run_points: how many threads ran the points and which of them finished.
struct PointsRun {
  int threads = 1;
  std::vector<char> finished;  // per point
  [[nodiscard]] std::size_t count() const;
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

// The threads a study of n points runs on: `requested` (0: all cores), at most n, at least 1.
int point_threads(std::size_t n, int requested);

// Runs fn(i) for i in [0, n) on a ThreadPool of point_threads(n, requested) threads, the caller's
// included. Whatever a point throws comes back to the caller: the first failure stops the handing
// out of points, and of the points that failed the lowest index is rethrown, so the error does not
// depend on the thread count. A raised `stop` (Ctrl-C) stops the handing out too; fn then returns
// false for a point it did not finish. `done(i, finished)` (when set) runs after point i finished,
// one call at a time.
PointsRun run_points(std::size_t n, int requested, const std::atomic<bool>* stop,
                     const std::function<bool(std::size_t)>& fn,
                     const std::function<void(std::size_t, std::size_t)>& done = {});

// The study's --out folder: made when the study starts (so that its outputs are checked before
// any point runs), and removed again when the study ends without writing into it (stopped before
// a point finished, a full disk) — if it is still empty and this study made it. The CSV and its
// plot (same name, .png) must not replace what the study read (`inputs`).
class OutFolder {
 public:
  OutFolder(const std::string& out_dir, const char* csv_name, const io::Inputs& inputs);
  ~OutFolder() { remove_made(); }
  OutFolder(const OutFolder&) = delete;
  OutFolder& operator=(const OutFolder&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  // The folders this study made (path_ and the parents that were missing), while still empty.
  void remove_made() const;

  std::filesystem::path path_;
  std::vector<std::filesystem::path> made_;  // innermost first
};

// The first line of a study that runs its points here (once its signal handlers are in place).
void announce_points(const char* study, std::size_t points, int requested, Context& context);

// What a study says and does when a signal stopped it: the finished points are reported and
// written (a study of hours keeps what it did), and the exit code is the signal's; with none
// finished nothing is written. Returns true when there is something to report.
bool report_interruption(const char* study, const PointsRun& run, std::size_t reported,
                         std::size_t whole, const InterruptGuard& interrupt, Context& context);

// Every point is a session `felis optimize` accepts, checked before anything runs or is written:
// a point the study made invalid (a tau above the range, a torque limit that empties the initial
// box, the polish on a dopri5 problem) is exit 2 naming its JSON pointer, not a worker's failure.
void validate_points(const std::vector<Session>& points, const std::string& source);

// One optimisation of a study: the point's session, run the way `felis optimize` runs it (particle
// 0 at the controls with warm_start, the polish from the controls).
struct PointRun {
  MethodState state;
  double seconds = 0.0;
};

// Empty when `stop` was raised before the point's run was complete.
std::optional<PointRun> run_point(const Session& point, const std::string& name,
                                  const std::atomic<bool>* stop);

double median(std::vector<double> values);

// Before a study runs its points: the library that will draw its figure is there (a study of hours
// does not end in a missing library). Throws DrawLibraryError; nothing in a build without the UI.
void check_figure_writer();

// The study's figure at `path`, drawn by the draw library (loaded now), and "wrote PATH"; in a
// build without the UI only a note that there is no plot. The figure is a study's, not a
// session's, but it carries the study's base session (the points' settings before each point's
// own change: what --emit-jobs writes as base.json), so the figure opens as where the study began.
void write_figure(const ui::PlotSpec& spec, const std::filesystem::path& path, const Session& base,
                  Context& context);

// [SECTION] jobs and collect (jobs.cpp)

// --emit-jobs FILE: FILE.d/ holds base.json (the study's session), one session per point and
// study.json (what collect needs, with `extra`'s keys); FILE one `felis optimize` command per
// point, its --json summary redirected next to its session (its progress to a .log). Paths are
// absolute (a shared file system across machines).
void emit_jobs(const std::string& jobs_file, const std::string& study, const Session& base,
               const std::vector<Session>& points, Json extra, const io::Inputs& inputs,
               Context& context);

// A finished job read back by collect: its output session and run state, its wall time.
struct CollectedPoint {
  Session session;
  MethodState state;
  double seconds = 0.0;
};

// What collect read from a FILE.d folder, for the study that wrote it.
struct CollectedStudy {
  std::string where;  // FILE.d/study.json, for messages
  Json manifest;      // study.json
  Session base;       // base.json
  std::vector<CollectedPoint> points;
  std::string out_dir;  // --out, else FILE.d
  std::string source;   // "collect FILE.d", for the headline
  io::Inputs inputs;    // every file collect read: no output may replace one
  int threads = 0;      // --threads
};

// [SECTION] the studies, as collect calls them (seeds.cpp, penalty.cpp, duration.cpp)

void collect_seeds(const CollectedStudy& study, Context& context);
void collect_penalty(const CollectedStudy& study, Context& context);
void collect_duration(const CollectedStudy& study, Context& context);

}  // namespace felis::app::study
