// The interactive window's loop (`felis gui` with a display): a frame is drawn only when one is
// due (Workbench::frame_due_in: input, a window exposed, resized or asked to close, a run's
// progress, the animation…); otherwise the loop waits for the window's next event, so an idle
// workbench draws nothing.
#pragma once

#include <functional>

namespace felis::workbench {

class Workbench;

// At most this long between two looks at the workbench while nothing happens [s].
inline constexpr double kMaxRestSeconds = 0.5;

// Runs until the workbench has quit, or `stop` (asked after every frame and every wait) says so.
void run_window_loop(Workbench& bench, const std::function<bool()>& stop = {});

}  // namespace felis::workbench
