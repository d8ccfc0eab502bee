// Rendering speed: one 1280×800 dashboard frame headless (target ≤ 10 ms on a 2-core llvmpipe
// machine), the 3D view alone, long convergence plots, a PNG snapshot end to end, and building the
// view model.
#include <benchmark/benchmark.h>
#include <imgui.h>

#include <ctime>
#include <filesystem>
#include <memory>

#include "felis/problem.hpp"
#include "felis/ui/dashboard.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"

namespace {

felis::FlipProblem paper_problem() {
  return felis::FlipProblem(felis::ModelParams{}, felis::ProblemSettings{},
                            std::make_shared<felis::CubicSplineBasis>(2.5, 5, true));
}

// The paper's replay with a best-J history of `iterations` iterations.
felis::ui::ViewModel paper_view(int iterations = 500) {
  std::vector<double> history;
  for (int i = 0; i <= iterations; ++i) history.push_back(60.0 + 3000.0 / (1.0 + i));
  felis::ui::ViewModel view = felis::ui::make_view_model(
      paper_problem(), felis::paper_printed_optimum(), history, "paper replay");
  view.reference_cost = 64.81;
  return view;
}

// CPU time of the whole process (the calling thread and llvmpipe's rasteriser threads) [ms].
double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// Reports the process's CPU time per iteration as "cpu_all_ms": what llvmpipe's threads work for a
// frame, steadier than the wall time on a shared machine.
class ProcessCpu {
 public:
  explicit ProcessCpu(benchmark::State& state) : state_(state), start_(process_cpu_ms()) {}
  ProcessCpu(const ProcessCpu&) = delete;
  ProcessCpu& operator=(const ProcessCpu&) = delete;
  ~ProcessCpu() {
    state_.counters["cpu_all_ms"] =
        (process_cpu_ms() - start_) /
        static_cast<double>(std::max<benchmark::IterationCount>(state_.iterations(), 1));
  }

 private:
  benchmark::State& state_;
  double start_;
};

felis::ui::RendererOptions headless(int width, int height) {
  felis::ui::RendererOptions options;
  options.backend.kind = felis::ui::BackendKind::kHeadless;
  options.backend.width = width;
  options.backend.height = height;
  return options;
}

// One frame: ImGui layout of every panel, the 3D view and the strip drawn into their textures,
// ImGui's draw lists rendered, glFinish. What a workbench frame costs.
// Argument: the 3D view's multisampling (4 for pictures, 0 for speed).
void BM_DashboardFrameHeadless(benchmark::State& state) {
  const felis::ui::ViewModel view = paper_view();
  felis::ui::RendererOptions options = headless(1280, 800);
  options.msaa_samples = static_cast<int>(state.range(0));
  felis::ui::Renderer renderer(options);
  felis::ui::DashboardState dashboard;
  int frame = 0;
  const ProcessCpu cpu(state);
  for (auto _ : state) {
    // The instant moves every frame (playback), so the 3D view is drawn anew each time; the strip
    // of poses does not change and is reused from the first frame.
    dashboard.time = 0.01 * (frame++ % 250);
    renderer.new_frame();
    felis::ui::draw_frame(renderer, view, felis::ui::View::kDashboard, dashboard);
    renderer.render();
    renderer.end_frame();
  }
  state.SetLabel("1280x800, " + std::to_string(renderer.scene().samples()) + "x MSAA");
}
BENCHMARK(BM_DashboardFrameHeadless)->Arg(4)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Nothing changes between frames (an idle workbench): both 3D views come from their textures.
void BM_DashboardStaticFrameHeadless(benchmark::State& state) {
  const felis::ui::ViewModel view = paper_view();
  felis::ui::Renderer renderer(headless(1280, 800));
  felis::ui::DashboardState dashboard;
  {
    const ProcessCpu cpu(state);
    for (auto _ : state) {
      renderer.new_frame();
      felis::ui::draw_frame(renderer, view, felis::ui::View::kDashboard, dashboard);
      renderer.render();
      renderer.end_frame();
    }
  }
  const ImDrawData* data = ImGui::GetDrawData();
  int commands = 0;
  for (int i = 0; i < data->CmdListsCount; ++i) commands += data->CmdLists[i]->CmdBuffer.Size;
  // What the frame hands llvmpipe: ImGui's vertices, indices and draw commands.
  state.counters["vertices"] = data->TotalVtxCount;
  state.counters["indices"] = data->TotalIdxCount;
  state.counters["draws"] = commands;
}
BENCHMARK(BM_DashboardStaticFrameHeadless)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_RobotViewFrameHeadless(benchmark::State& state) {
  const felis::ui::ViewModel view = paper_view();
  felis::ui::Renderer renderer(headless(1280, 800));
  felis::ui::DashboardState dashboard;
  int frame = 0;
  const ProcessCpu cpu(state);
  for (auto _ : state) {
    dashboard.time = 0.01 * (frame++ % 250);
    renderer.new_frame();
    felis::ui::draw_frame(renderer, view, felis::ui::View::kRobot, dashboard);
    renderer.render();
    renderer.end_frame();
  }
}
BENCHMARK(BM_RobotViewFrameHeadless)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The floor: an ImGui frame with nothing in it, cleared and completed.
void BM_EmptyFrameHeadless(benchmark::State& state) {
  felis::ui::Renderer renderer(headless(1280, 800));
  for (auto _ : state) {
    renderer.new_frame();
    renderer.render();
    renderer.end_frame();
  }
}
BENCHMARK(BM_EmptyFrameHeadless)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The figures without 3D: ImGui's layout and draw lists (Fig. 2 full-screen).
void BM_PlotViewFrameHeadless(benchmark::State& state) {
  const felis::ui::ViewModel view = paper_view();
  felis::ui::Renderer renderer(headless(1280, 800));
  felis::ui::DashboardState dashboard;
  for (auto _ : state) {
    renderer.new_frame();
    felis::ui::draw_frame(renderer, view, felis::ui::View::kTorques, dashboard);
    renderer.render();
    renderer.end_frame();
  }
}
BENCHMARK(BM_PlotViewFrameHeadless)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The convergence view of a history of state.range(0) iterations, full screen: the figure built
// from the view model (a copy of the history, as every workbench frame does), the series reduced
// to four samples per pixel column, the still layer compared with last frame's and reused.
void BM_ConvergenceViewFrameHeadless(benchmark::State& state) {
  const felis::ui::ViewModel view = paper_view(static_cast<int>(state.range(0)));
  felis::ui::Renderer renderer(headless(1280, 800));
  felis::ui::DashboardState dashboard;
  for (auto _ : state) {
    renderer.new_frame();
    felis::ui::draw_frame(renderer, view, felis::ui::View::kConvergence, dashboard);
    renderer.render();
    renderer.end_frame();
  }
  state.counters["layer_renders"] = renderer.layers().renders();
}
BENCHMARK(BM_ConvergenceViewFrameHeadless)
    ->Arg(500)
    ->Arg(40000)
    ->Arg(400000)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// draw_plot alone on a 400,000-point series (the figure built once): what the plot costs.
void BM_LongPlotDrawOnly(benchmark::State& state) {
  const felis::ui::ViewModel view = paper_view(static_cast<int>(state.range(0)));
  const felis::ui::PlotSpec spec = felis::ui::convergence_figure(view);
  felis::ui::Renderer renderer(headless(1280, 800));
  felis::ui::PlotState plot;
  for (auto _ : state) {
    renderer.new_frame();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
    ImGui::Begin("plot", nullptr, ImGuiWindowFlags_NoDecoration);
    felis::ui::draw_plot("convergence", spec, plot, ImGui::GetContentRegionAvail(), nullptr,
                         &renderer.layers());
    ImGui::End();
    renderer.render();
    renderer.end_frame();
  }
}
BENCHMARK(BM_LongPlotDrawOnly)->Arg(400000)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// `felis render` minus start-up: two frames, read back, PNG encoding and the atomic write.
void BM_PngSnapshotEndToEnd(benchmark::State& state) {
  const felis::ui::ViewModel view = paper_view();
  felis::ui::Renderer renderer(headless(1280, 800));
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / "felis_render_bench.png";
  felis::ui::SnapshotOptions options;
  for (auto _ : state) {
    felis::ui::write_png(out, felis::ui::render_snapshot(renderer, view, options));
  }
  std::filesystem::remove(out);
}
BENCHMARK(BM_PngSnapshotEndToEnd)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// Everything a one-shot `felis render` pays once: context, fonts, shaders, two frames, PNG.
void BM_PngSnapshotWithNewRenderer(benchmark::State& state) {
  const felis::ui::ViewModel view = paper_view();
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / "felis_render_bench_cold.png";
  felis::ui::SnapshotOptions options;
  for (auto _ : state) felis::ui::write_png(out, felis::ui::render_snapshot(view, options));
  std::filesystem::remove(out);
}
BENCHMARK(BM_PngSnapshotWithNewRenderer)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_ViewModel(benchmark::State& state) {
  const felis::FlipProblem problem = paper_problem();
  const Eigen::VectorXd z = felis::paper_printed_optimum();
  for (auto _ : state) {
    benchmark::DoNotOptimize(felis::ui::make_view_model(problem, z));
  }
}
BENCHMARK(BM_ViewModel)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
