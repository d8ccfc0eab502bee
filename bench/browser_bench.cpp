// What the headless-Chromium driver of the browser tests costs (tests/support/browser.hpp): a
// whole start, load and close, one evaluate round trip, one 1280×800 screenshot, one click.
#include <benchmark/benchmark.h>

#include "browser.hpp"

namespace {

using felis::testing::Browser;

constexpr const char* kPage =
    "data:text/html,<body style='margin:0'><button style='width:200px;height:100px'>b</button>";

void BM_StartNavigateClose(benchmark::State& state) {
  for (auto _ : state) {
    Browser browser;
    browser.navigate(kPage);
  }
}
BENCHMARK(BM_StartNavigateClose)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_EvaluateRoundTrip(benchmark::State& state) {
  Browser browser;
  browser.navigate(kPage);
  for (auto _ : state) benchmark::DoNotOptimize(browser.evaluate("1 + 1"));
}
BENCHMARK(BM_EvaluateRoundTrip)->Unit(benchmark::kMicrosecond);

void BM_Screenshot1280x800(benchmark::State& state) {
  Browser browser;
  browser.navigate(kPage);
  std::size_t bytes = 0;
  for (auto _ : state) bytes = browser.screenshot_png().size();
  state.counters["png_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_Screenshot1280x800)->Unit(benchmark::kMillisecond);

void BM_Click(benchmark::State& state) {
  Browser browser;
  browser.navigate(kPage);
  for (auto _ : state) browser.click(100, 50);
}
BENCHMARK(BM_Click)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
