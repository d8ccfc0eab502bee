// What `felis serve` costs and how it feels, measured in a real headless Chromium at 1280×800:
// frames per second shown in the page while the animation plays and while an optimisation runs,
// input-to-picture latency (an event to the first drawn frame that shows it, measured in the
// page), bytes per frame and per second, and the server's CPU while nothing happens.
//   build/bench/serve_bench [SECONDS]      (default 5 s per measurement)
// A whole-process benchmark (like bench/process_bench.py), not a Google Benchmark: the figures
// are of one server and one browser over seconds, printed as a table for the README.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "browser.hpp"
#include "felis/session/files.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/workbench.hpp"
#include "serve_process.hpp"

namespace {

namespace fs = std::filesystem;
using felis::serve::testing::ServeProcess;
using felis::testing::Browser;

// The server's CPU time so far [s] (utime + stime from /proc/PID/stat).
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(text.substr(text.rfind(')') + 2));
  std::string field;
  long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i == 14) utime = std::stol(field);
    if (i == 15) stime = std::stol(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

struct Window {
  double fps = 0;
  double bytes_per_second = 0;
  double bytes_per_frame = 0;
  double cpu = 0;  // server CPU, fraction of one core
};

Window measure(Browser& browser, const ServeProcess& server, double seconds) {
  const double frames0 = browser.evaluate("felisStats.frames").get<double>();
  const double bytes0 = browser.evaluate("felisStats.bytes").get<double>();
  const double cpu0 = cpu_seconds(server.pid());
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const double frames = browser.evaluate("felisStats.frames").get<double>() - frames0;
  const double bytes = browser.evaluate("felisStats.bytes").get<double>() - bytes0;
  Window w;
  w.fps = frames / seconds;
  w.bytes_per_second = bytes / seconds;
  w.bytes_per_frame = frames > 0 ? bytes / frames : 0;
  w.cpu = (cpu_seconds(server.pid()) - cpu0) / seconds;
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 5.0;
  if (!Browser::find_chromium()) {
    std::cerr << "serve_bench: no chromium (install the chromium package)\n";
    return 1;
  }
  const fs::path root =
      fs::temp_directory_path() / ("felis-serve-bench-" + std::to_string(::getpid())) / "root";
  fs::create_directories(root);
  fs::copy_file(fs::path(FELIS_SOURCE_DIR) / "sessions" / "paper-replay.json", root / "replay.json",
                fs::copy_options::overwrite_existing);
  ServeProcess server(root, {"replay.json"});
  Browser browser(felis::testing::BrowserOptions{1280, 829, 60});
  browser.navigate(server.url());
  browser.wait_for("window.felisStats && felisStats.frames > 0 && felisStats.state", 60);
  const double top =
      browser.evaluate("document.getElementById('screen').getBoundingClientRect().top")
          .get<double>();
  const int width = browser.evaluate("document.getElementById('screen').width").get<int>();
  const int height = browser.evaluate("document.getElementById('screen').height").get<int>();

  // Where the widgets are: the same workbench drawn here at the page's size.
  felis::ui::RendererOptions options;
  options.backend.kind = felis::ui::BackendKind::kHeadless;
  options.backend.width = width;
  options.backend.height = height;
  felis::ui::Renderer renderer(options);
  felis::workbench::WorkbenchOptions wb;
  felis::workbench::Workbench mirror(renderer, wb);
  mirror.open(felis::load_session(root / "replay.json"), root / "replay.json");
  for (int i = 0; i < 4; ++i) {
    mirror.frame();
    mirror.end_frame();
  }
  auto centre = [&](const std::string& widget) {
    const auto* rect = mirror.widgets().find(widget);
    if (rect == nullptr) throw std::runtime_error("no widget " + widget);
    return rect->centre();
  };
  auto click = [&](ImVec2 at) { browser.click(at.x, at.y + top); };

  std::this_thread::sleep_for(std::chrono::seconds(2));
  const Window idle = measure(browser, server, seconds);

  // Latency: tab changes, each a click whose press and release both change the picture.
  browser.evaluate("felisStats.latencies.length = 0");
  const ImVec2 tabs[2] = {centre("tab:Controls"), centre("tab:Run")};
  for (int i = 0; i < 30; ++i) {
    click(tabs[i % 2]);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  const auto latencies = browser.evaluate("felisStats.latencies.slice().sort((a, b) => a - b)")
                             .get<std::vector<double>>();
  const double median = latencies.empty() ? 0 : latencies[latencies.size() / 2];
  const double p90 = latencies.empty() ? 0 : latencies[latencies.size() * 9 / 10];

  click(centre("Play"));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const Window playing = measure(browser, server, seconds);
  click(centre("Play"));  // the same button, now Pause

  // A long optimisation.
  click(centre("param:optimizer.iterations"));
  for (const char digit : std::string("100000")) {
    browser.key(std::string(1, digit), std::string("Digit") + digit, digit);
  }
  browser.key("Enter", "Enter", 13);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  click(centre("Optimise"));
  browser.wait_for("felisStats.state.running", 30);
  const Window optimising = measure(browser, server, seconds);
  click(centre("Stop"));

  std::printf(
      "felis serve at %dx%d in headless Chromium, %.0f s per row (build/bench/serve_bench)\n\n",
      width, height, seconds);
  std::printf("| state | frames/s shown | kB/s | kB/frame | server CPU |\n|---|---|---|---|---|\n");
  auto row = [](const char* name, const Window& w) {
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f %% |\n", name, w.fps, w.bytes_per_second / 1024,
                w.bytes_per_frame / 1024, 100 * w.cpu);
  };
  row("idle", idle);
  row("animation playing", playing);
  row("optimising", optimising);
  std::printf("\ninput to picture: median %.1f ms, 90th percentile %.1f ms (%zu events)\n", median,
              p90, latencies.size());
  server.stop();
  std::istringstream log(server.log());
  for (std::string line; std::getline(log, line);) {
    if (line.find("frames drawn") != std::string::npos) std::printf("%s\n", line.c_str());
  }
  fs::remove_all(root.parent_path());
  return 0;
}
