// How fast the workbench optimises while it is shown (issue 22, item 14): the optimiser's
// evaluations per second of the wall clock, the frames drawn and the process's CPU, for
//   - the runner alone (no frame drawn: the engine's own rate in the workbench),
//   - the window's resting loop (run_window_loop: a run's progress is drawn ten times a second),
//   - a frame at every turn of the loop (what the window did before it rested).
//   build/bench/run_rate_bench [SECONDS] [--headless]   (default 8 s a row; a window needs a
//   display, e.g. xvfb-run -a -s '-screen 0 1280x800x24' build/bench/run_rate_bench)
// A whole-run measurement printed as a table for the README, not a Google Benchmark.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>

#include "felis/session/files.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/window_loop.hpp"
#include "felis/workbench/workbench.hpp"

namespace {

using felis::workbench::RunCommandKind;
using Clock = std::chrono::steady_clock;

double cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

enum class Mode { kRunnerAlone, kRestingLoop, kEveryTurn };

struct Row {
  double evaluations_per_second = 0.0;
  double frames_per_second = 0.0;
  double cpu = 0.0;  // the process's CPU, in cores
};

Row measure(felis::ui::Renderer& renderer, Mode mode, double seconds) {
  felis::workbench::WorkbenchOptions options;
  options.window = !renderer.backend().is_headless();
  felis::workbench::Workbench bench(renderer, options);
  felis::Session session =
      felis::load_session(std::string(FELIS_SOURCE_DIR) + "/sessions/paper.json");
  session.optimizer.iterations = 10'000'000;  // longer than any row
  bench.open(session, {});
  for (int i = 0; i < 3; ++i) {
    bench.frame();
    bench.end_frame();
  }
  bench.send(RunCommandKind::kOptimise, session.optimizer.iterations);
  // The first second is not counted: the swarm starts and the UI takes up the run.
  const auto warm = Clock::now() + std::chrono::seconds(1);
  while (Clock::now() < warm) {
    bench.frame();
    bench.end_frame();
  }
  const std::int64_t evaluations0 = bench.runner().snapshot()->run_evaluations;
  const std::uint64_t frames0 = bench.frames();
  const double cpu0 = cpu_seconds();
  const auto start = Clock::now();
  const auto until =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  switch (mode) {
    case Mode::kRunnerAlone:
      while (Clock::now() < until) ::usleep(20'000);
      break;
    case Mode::kRestingLoop:
      felis::workbench::run_window_loop(bench, [&] { return Clock::now() >= until; });
      break;
    case Mode::kEveryTurn:
      while (Clock::now() < until) {
        bench.frame();
        bench.end_frame();
      }
      break;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const auto snapshot = bench.runner().snapshot();
  Row row;
  // Per second of the wall clock: what the person waiting sees (the runner's own rate leaves out
  // the time it spends publishing its snapshots and waiting for a core).
  row.evaluations_per_second = static_cast<double>(snapshot->run_evaluations - evaluations0) / wall;
  row.frames_per_second = static_cast<double>(bench.frames() - frames0) / wall;
  row.cpu = (cpu_seconds() - cpu0) / wall;
  bench.send(RunCommandKind::kStop);
  bench.runner().wait_idle(60.0);
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 8.0;
  bool headless = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--headless") == 0) {
      headless = true;
    } else {
      seconds = std::atof(argv[i]);
    }
  }
  felis::ui::RendererOptions options;
  options.backend.kind =
      headless ? felis::ui::BackendKind::kHeadless : felis::ui::BackendKind::kAuto;
  options.backend.width = 1280;
  options.backend.height = 800;
  options.interactive = true;  // a window's input and real time, as `felis gui` has them
  felis::ui::Renderer renderer(options);
  std::printf("run_rate_bench: %s, paper preset (20 particles, threads = cores), %.0f s a row\n",
              renderer.backend_reason().c_str(), seconds);
  std::printf("| while a run goes on | evaluations/s | frames/s | process CPU |\n");
  std::printf("|---|---|---|---|\n");
  const struct {
    Mode mode;
    const char* name;
  } rows[] = {{Mode::kRunnerAlone, "no frame drawn (the runner alone)"},
              {Mode::kRestingLoop, "the window's loop (run_window_loop)"},
              {Mode::kEveryTurn, "a frame at every turn (before)"}};
  for (const auto& r : rows) {
    const Row row = measure(renderer, r.mode, seconds);
    std::printf("| %s | %.0f | %.1f | %.0f %% |\n", r.name, row.evaluations_per_second,
                row.frames_per_second, 100.0 * row.cpu);
    std::fflush(stdout);
  }
  return 0;
}
