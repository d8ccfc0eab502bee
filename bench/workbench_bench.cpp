// Frame time of the workbench at 1280×800 (headless, OSMesa): idle, and while an optimisation runs
// in the background thread (the target is ≤ 16 ms a frame: the UI never waits for the optimiser).
#include <benchmark/benchmark.h>

#include <memory>

#include "felis/session/files.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/workbench.hpp"

namespace {

using felis::workbench::RunCommand;
using felis::workbench::RunCommandKind;

struct Bench {
  std::unique_ptr<felis::ui::Renderer> renderer;
  std::unique_ptr<felis::workbench::Workbench> workbench;

  Bench() {
    felis::ui::RendererOptions options;
    options.backend.kind = felis::ui::BackendKind::kHeadless;
    options.backend.width = 1280;
    options.backend.height = 800;
    renderer = std::make_unique<felis::ui::Renderer>(options);
    workbench = std::make_unique<felis::workbench::Workbench>(*renderer,
                                                              felis::workbench::WorkbenchOptions{});
    workbench->open(felis::load_session(std::string(FELIS_SOURCE_DIR) + "/sessions/paper.json"),
                    {});
  }
  void frame() {
    workbench->frame();
    workbench->end_frame();
  }
};

void BM_FrameIdle(benchmark::State& state) {
  Bench bench;
  for (int i = 0; i < 3; ++i) bench.frame();
  for (auto _ : state) bench.frame();
}
BENCHMARK(BM_FrameIdle)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// The optimiser runs all the time (a new snapshot nearly every frame: the plots, 3D view and
// knots follow the best), with `threads` PSO threads besides the UI thread.
void BM_FrameWhileOptimising(benchmark::State& state) {
  Bench bench;
  felis::Session session = bench.workbench->session();
  session.optimizer.pso.threads = static_cast<int>(state.range(0));
  bench.workbench->open(session, {});
  RunCommand optimise;
  optimise.kind = RunCommandKind::kOptimise;
  optimise.iterations = 100'000'000;
  bench.workbench->runner().send(optimise);
  for (int i = 0; i < 3; ++i) bench.frame();
  const int before = bench.workbench->runner().snapshot()->iteration();
  for (auto _ : state) bench.frame();
  state.counters["iterations_per_frame"] = benchmark::Counter(
      static_cast<double>(bench.workbench->runner().snapshot()->iteration() - before) /
      static_cast<double>(state.iterations()));
  RunCommand stop;
  stop.kind = RunCommandKind::kStop;
  bench.workbench->runner().send(stop);
  bench.workbench->runner().wait_idle(60.0);
}
BENCHMARK(BM_FrameWhileOptimising)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
