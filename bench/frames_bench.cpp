// What a served frame costs to encode (felis serve, ui/serve/frames.hpp), on a real workbench
// picture at 1280×800: the whole frame as JPEG (quality 85, 4:4:4) against the whole frame as
// PNG (stb, as felis render writes it), a typical changed rectangle (the 3D view while the
// animation plays) as JPEG, and finding that rectangle. Counters: bytes per encoded picture.
//   build/bench/frames_bench
#include <benchmark/benchmark.h>

#include <memory>

#include "felis/serve/frames.hpp"
#include "felis/session/files.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"
#include "felis/workbench/workbench.hpp"

namespace {

struct Pictures {
  felis::ui::Image before;
  felis::ui::Image after;  // the animation one step on
  felis::serve::Rect changed;

  Pictures() {
    felis::ui::RendererOptions options;
    options.backend.kind = felis::ui::BackendKind::kHeadless;
    options.backend.width = 1280;
    options.backend.height = 800;
    felis::ui::Renderer renderer(options);
    felis::workbench::Workbench bench(renderer, felis::workbench::WorkbenchOptions{});
    bench.open(felis::load_session(std::string(FELIS_SOURCE_DIR) + "/sessions/paper-replay.json"),
               {});
    auto draw = [&] {
      bench.frame();
      felis::ui::Image image = renderer.read_pixels();
      bench.end_frame();
      return image;
    };
    for (int i = 0; i < 4; ++i) draw();
    bench.show_time(1.0);
    before = draw();
    bench.show_time(1.04);
    after = draw();
    changed = felis::serve::changed_rect(before, after);
  }
};

const Pictures& pictures() {
  static const Pictures p;
  return p;
}

void BM_JpegWholeFrame(benchmark::State& state) {
  felis::serve::JpegEncoder encoder(85);
  const auto& p = pictures();
  std::size_t bytes = 0;
  for (auto _ : state)
    bytes = encoder.encode(p.after, {0, 0, p.after.width, p.after.height}).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_JpegWholeFrame)->Unit(benchmark::kMillisecond);

void BM_PngWholeFrame(benchmark::State& state) {
  const auto& p = pictures();
  std::size_t bytes = 0;
  for (auto _ : state) bytes = felis::ui::encode_png(p.after).size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_PngWholeFrame)->Unit(benchmark::kMillisecond);

void BM_JpegChangedRect(benchmark::State& state) {
  felis::serve::JpegEncoder encoder(85);
  const auto& p = pictures();
  std::size_t bytes = 0;
  for (auto _ : state) bytes = encoder.encode(p.after, p.changed).size();
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["pixels"] = static_cast<double>(p.changed.w) * p.changed.h;
}
BENCHMARK(BM_JpegChangedRect)->Unit(benchmark::kMillisecond);

void BM_ChangedRect(benchmark::State& state) {
  const auto& p = pictures();
  for (auto _ : state) benchmark::DoNotOptimize(felis::serve::changed_rect(p.before, p.after));
}
BENCHMARK(BM_ChangedRect)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
