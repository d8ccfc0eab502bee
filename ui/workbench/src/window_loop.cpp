// The window's loop: draw when something may change, rest otherwise.
#include "felis/workbench/window_loop.hpp"

#include <algorithm>
#include <chrono>

#include "felis/ui/renderer.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

void run_window_loop(Workbench& bench, const std::function<bool()>& stop) {
  ui::RenderBackend& backend = bench.renderer().backend();
  while (!bench.quit_confirmed() && !(stop && stop())) {
    const auto due = bench.frame_due_in(std::chrono::steady_clock::now());
    if (!due || *due > std::chrono::steady_clock::duration::zero()) {
      // The window's events (input into the queue, an expose) end the wait early.
      const double rest = due ? std::chrono::duration<double>(*due).count() : kMaxRestSeconds;
      backend.wait_events(std::min(rest, kMaxRestSeconds));
      continue;
    }
    bench.frame();
    bench.end_frame();
  }
}

}  // namespace felis::workbench
