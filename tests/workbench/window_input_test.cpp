// The workbench in a real window (GLFW under Xvfb) driven by xdotool, as a person's keyboard and
// mouse drive it — issue 22: modifier taps inside every kind of text field never abort it (ImGui's
// "KeyMods == GetMergedKeyModFlags()" assertion), shortcuts tapped at 1 ms all take effect, and an
// idle window draws nothing. The window's events go through the one input queue; the loop is the
// one `felis gui` runs (run_window_loop).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "felis/session/files.hpp"
#include "felis/session/parameters.hpp"
#include "felis/ui/keys.hpp"
#include "felis/workbench/window_loop.hpp"
#include "fixture.hpp"

extern char** environ;

namespace felis::workbench {
namespace {

constexpr int kSentinel = 301;  // F12: nothing in the workbench uses it

struct Tool {
  pid_t pid = -1;
  std::filesystem::path log;
};

// Starts `xdotool ARGS…`, then `xdotool key F12`, with their output in a file: the sentinel key
// tells the loop when every event before it has arrived (X takes the second's after the first's).
Tool start_xdotool(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<std::string> all = {"sh", "-c", "xdotool \"$@\" && xdotool key F12", "sh"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  Tool tool;
  tool.log = log;
  const int error = posix_spawnp(&tool.pid, "sh", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  EXPECT_EQ(error, 0) << "xdotool could not start";
  return tool;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string run_and_read(const std::string& command) {
  std::string out;
  if (FILE* pipe = ::popen(command.c_str(), "r")) {
    char buffer[256];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
    ::pclose(pipe);
  }
  return out;
}

class WindowInput : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* display = std::getenv("DISPLAY");
    if (display == nullptr || *display == '\0') GTEST_SKIP() << "no DISPLAY: run under xvfb-run";
    if (std::system("command -v xdotool > /dev/null 2>&1") != 0) {
      GTEST_SKIP() << "xdotool is not installed (Debian package xdotool)";
    }
    dir = testing::scratch_dir("window-input");
    title = "felis-window-input-" + std::to_string(::getpid());
    ui::RendererOptions options;
    options.backend.kind = ui::BackendKind::kWindow;
    options.backend.width = 1280;
    options.backend.height = 800;
    options.backend.title = title;
    options.interactive = true;  // the window's input into the queue, as `felis gui` has it
    renderer = std::make_unique<ui::Renderer>(options);
    WorkbenchOptions wb;
    wb.presets_dir = testing::source_dir() / "sessions";
    wb.window = true;
    bench = std::make_unique<Workbench>(*renderer, wb);
    std::filesystem::copy_file(testing::source_dir() / "sessions" / "paper.json",
                               dir / "paper.json");
    bench->open(load_session(dir / "paper.json"), dir / "paper.json");
    settle();
    window = run_and_read("xdotool search --sync --name '^" + title + "$' | head -n 1");
    while (!window.empty() && (window.back() == '\n' || window.back() == ' ')) window.pop_back();
    ASSERT_FALSE(window.empty()) << "xdotool did not find the window " << title;
    run_and_read("xdotool windowfocus --sync " + window + " 2>&1");
  }
  void TearDown() override {
    bench.reset();
    renderer.reset();
    if (!dir.empty()) std::filesystem::remove_all(dir);
  }

  // The window's loop until nothing more is due (at most 10 s): the picture has settled.
  void settle() {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    run_window_loop(*bench, [&] {
      const auto now = std::chrono::steady_clock::now();
      return now > until || (!bench->frame_due_in(now) && renderer->input().empty());
    });
  }

  // xdotool ARGS while the window's loop runs (or, with `before_frames`, all of them before the
  // loop looks at the window again: every event arrives between two frames); returns once the
  // sentinel is seen and the picture has settled.
  void xdo(const std::vector<std::string>& args, bool before_frames = false) {
    const Tool tool = start_xdotool(args, dir / "xdotool.log");
    int status = 0;
    if (before_frames) ::waitpid(tool.pid, &status, 0);
    bool down = false;
    bool seen = false;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    run_window_loop(*bench, [&] {
      const bool now_down = renderer->frame_input().keys.test(kSentinel);
      seen = seen || (down && !now_down);
      down = now_down;
      return seen || std::chrono::steady_clock::now() > until;
    });
    if (!before_frames) ::waitpid(tool.pid, &status, 0);
    ASSERT_TRUE(seen) << "the sentinel key never arrived; xdotool said: " << read_file(tool.log);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_file(tool.log);
    settle();
  }

  // xdotool's arguments that click a widget's centre.
  std::vector<std::string> click(const std::string& widget) const {
    const ImVec2 at = testing::centre_of(*bench, widget);
    return {"mousemove",
            "--window",
            window,
            std::to_string(static_cast<int>(at.x)),
            std::to_string(static_cast<int>(at.y)),
            "click",
            "1"};
  }

  // Shows a widget: its tab clicked first when it is on one.
  void reveal(const std::string& widget) {
    if (const auto tab = Workbench::tab_of(widget)) {
      xdo(click(std::string("tab:") + tab_label(*tab)));
    }
    ASSERT_NE(bench->widgets().find(widget), nullptr) << widget << " is not shown";
  }

  std::filesystem::path dir;
  std::string title;
  std::string window;
  std::unique_ptr<ui::Renderer> renderer;
  std::unique_ptr<Workbench> bench;
};

// Every modifier, alone and in the shortcuts a text field knows, tapped at 1 ms inside each kind
// of field (an integer, a real, a knot's value, the file box): the workbench lives, and the last
// Ctrl+A selected the whole text, so what is typed next replaces it.
TEST_F(WindowInput, ModifierTapsInEveryKindOfFieldNeitherAbortNorGetLost) {
  const std::vector<std::string> taps = {
      "key",     "--delay",   "1",      "ctrl+a",       "shift",  "ctrl",   "alt",
      "super",   "ctrl+c",    "ctrl+x", "ctrl+v",       "ctrl+z", "ctrl+y", "shift+Home",
      "Shift_R", "Control_R", "Alt_L",  "ctrl+shift+z", "ctrl+a"};
  struct Field {
    std::string widget;
    std::string typed;
  };
  for (const Field& field : std::vector<Field>{{"param:optimizer.iterations", "321"},
                                               {"param:optimizer.pso.inertia", "0.625"},
                                               {"param:problem.penalty", "123.5"},
                                               {"knot-value:2:3", "1.75"}}) {
    SCOPED_TRACE(field.widget);
    reveal(field.widget);
    std::vector<std::string> args = click(field.widget);
    args.insert(args.end(), taps.begin(), taps.end());
    for (const char* s : {"type", "--delay", "1"}) args.emplace_back(s);
    args.push_back(field.typed);  // `type` takes every argument after it
    xdo(args);
    xdo({"key", "Return"});
    if (field.widget == "knot-value:2:3") {
      EXPECT_EQ(bench->session().controls.coefficients[1][3], std::stod(field.typed));
    } else {
      const Parameter& p = *find_parameter(field.widget.substr(6));
      EXPECT_EQ(format_value(p.get(bench->session())), field.typed) << bench->edit_error();
    }
  }
  // The Open box: a path typed after the taps opens that session.
  std::filesystem::copy_file(testing::source_dir() / "sessions" / "paper-replay.json",
                             dir / "replay.json");
  xdo({"key", "--delay", "1", "ctrl+o"});
  ASSERT_NE(bench->widgets().find("path"), nullptr) << "Ctrl+O did not open the file box";
  std::vector<std::string> args = click("path");
  args.insert(args.end(), taps.begin(), taps.end());
  for (const char* s : {"type", "--delay", "1"}) args.emplace_back(s);
  args.push_back((dir / "replay.json").string());
  xdo(args);
  xdo({"key", "Return"});
  // The edits above are unsaved: the workbench asks first.
  ASSERT_NE(bench->widgets().find("Discard"), nullptr) << "no unsaved-changes prompt";
  xdo(click("Discard"));
  EXPECT_EQ(bench->path(), dir / "replay.json");
}

// Ctrl+Z and Ctrl+Y twenty times each at 1 ms (17 of 20 were lost), at xdotool's default 12 ms,
// and all before one frame; Ctrl+S eight times: every one takes effect.
TEST_F(WindowInput, ShortcutsTappedAtOneMillisecondAllTakeEffect) {
  const Parameter& penalty = *find_parameter("problem.penalty");
  const double original = bench->session().problem.penalty;
  for (int i = 1; i <= 20; ++i) ASSERT_TRUE(bench->set_parameter(penalty, 100.0 + i));
  xdo({"mousemove", "--window", window, "640", "795"});  // over no field
  const auto taps = [](const char* key, int n, const char* delay) {
    std::vector<std::string> args = {"key", "--delay", delay};
    for (int i = 0; i < n; ++i) args.emplace_back(key);
    return args;
  };
  xdo(taps("ctrl+z", 20, "1"));
  EXPECT_EQ(bench->session().problem.penalty, original) << "not every Ctrl+Z was taken";
  EXPECT_FALSE(bench->document().can_undo());
  xdo(taps("ctrl+y", 20, "1"));
  EXPECT_EQ(bench->session().problem.penalty, 120.0) << "not every Ctrl+Y was taken";
  xdo(taps("ctrl+z", 12, "12"));
  EXPECT_EQ(bench->session().problem.penalty, 108.0);
  xdo(taps("ctrl+shift+z", 6, "1"), true);  // all before the loop looks again
  EXPECT_EQ(bench->session().problem.penalty, 114.0);
  for (int i = 1; i <= 8; ++i) {
    ASSERT_TRUE(bench->set_parameter(penalty, 200.0 + i));
    xdo(taps("ctrl+s", 1, i % 2 == 0 ? "1" : "12"), i % 3 == 0);
    EXPECT_EQ(load_session(dir / "paper.json").problem.penalty, 200.0 + i) << "Ctrl+S " << i;
    EXPECT_FALSE(bench->modified());
  }
}

// An idle window draws no frame (it drew 49 a second); a running optimisation is shown ten times
// a second, not at every turn of the loop.
TEST_F(WindowInput, AnIdleWindowDrawsNothingAndARunIsShownTenTimesASecond) {
  const auto frames_in = [&](std::chrono::milliseconds span) {
    const std::uint64_t before = bench->frames();
    const auto until = std::chrono::steady_clock::now() + span;
    run_window_loop(*bench, [&] { return std::chrono::steady_clock::now() > until; });
    return bench->frames() - before;
  };
  EXPECT_EQ(frames_in(std::chrono::milliseconds(1500)), 0u);
  ASSERT_TRUE(bench->set_parameter(*find_parameter("optimizer.iterations"), 100000));
  bench->send(RunCommandKind::kOptimise, 100000);
  const std::uint64_t running = frames_in(std::chrono::milliseconds(2000));
  bench->send(RunCommandKind::kStop);
  settle();
  EXPECT_GE(running, 3u) << "the run's progress was not shown";
  EXPECT_LE(running, 2 * 10 + 4u) << "more frames than the run's progress needs";
  EXPECT_EQ(frames_in(std::chrono::milliseconds(1000)), 0u);
}

}  // namespace
}  // namespace felis::workbench
