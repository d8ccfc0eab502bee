// `felis serve` in a real headless Chromium (tests/support/browser.hpp), as a person uses it: the
// page loads with the token and shows the workbench, Optimise is clicked, two knots are dragged on
// the torque plot, Ctrl+Z takes the second drag back and Ctrl+S saves; the file on disk holds
// exactly the optimised run with the first drag. A second tab watches, takes control, and a
// closed tab stops nothing. Where the widgets are is found by drawing the same workbench here
// at the page's size (the layout is the workbench's own code, so it is the same picture).
#include <gtest/gtest.h>
#include <stb_image.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "browser.hpp"
#include "client.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/recovery.hpp"
#include "felis/workbench/workbench.hpp"
#include "serve_process.hpp"

namespace felis::serve::testing {
namespace {

namespace fs = std::filesystem;
using felis::testing::Browser;
using felis::testing::BrowserOptions;

// The workbench drawn here, to find where a widget of the served one is.
class Mirror {
 public:
  // recovery: as served, offering a session's recovery files (its "Recovered changes" prompt).
  Mirror(int width, int height, bool recovery = false) {
    ui::RendererOptions options;
    options.backend.kind = ui::BackendKind::kHeadless;
    options.backend.width = width;
    options.backend.height = height;
    renderer_ = std::make_unique<ui::Renderer>(options);
    workbench::WorkbenchOptions wb;
    wb.presets_dir = fs::path(FELIS_SOURCE_DIR) / "sessions";
    wb.recovery.enabled = recovery;
    bench_ = std::make_unique<workbench::Workbench>(*renderer_, wb);
  }
  void show(Session session, const fs::path& path) {
    bench_->open(std::move(session), path);
    for (int i = 0; i < 4; ++i) {
      bench_->frame();
      if (i == 3) picture_ = renderer_->read_pixels();
      bench_->end_frame();
    }
  }
  // The colour of the picture shown at a point.
  [[nodiscard]] std::array<int, 3> colour(ImVec2 at) const {
    const std::size_t i =
        (static_cast<std::size_t>(at.y) * static_cast<std::size_t>(picture_.width) +
         static_cast<std::size_t>(at.x)) *
        4;
    return {picture_.rgba[i], picture_.rgba[i + 1], picture_.rgba[i + 2]};
  }
  [[nodiscard]] ImVec2 centre(const std::string& widget) const {
    const auto* rect = bench_->widgets().find(widget);
    if (rect == nullptr) throw std::runtime_error("the workbench shows no " + widget);
    return rect->centre();
  }
  [[nodiscard]] float torque_y(double value) const { return *bench_->torque_plot_y(value); }

 private:
  std::unique_ptr<ui::Renderer> renderer_;
  std::unique_ptr<workbench::Workbench> bench_;
  ui::Image picture_;
};

class BrowserTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!Browser::find_chromium()) GTEST_SKIP() << "no chromium: install the chromium package";
  }
  void open(Browser& browser, const ServeProcess& server) {
    browser.navigate(server.url());
    browser.wait_for("window.felisStats && felisStats.frames > 0 && felisStats.state !== null", 60);
    top_ = browser.evaluate("document.getElementById('screen').getBoundingClientRect().top")
               .get<double>();
    width_ = browser.evaluate("document.getElementById('screen').width").get<int>();
    height_ = browser.evaluate("document.getElementById('screen').height").get<int>();
  }
  void click(Browser& browser, ImVec2 at) { browser.click(at.x, at.y + top_); }
  void drag(Browser& browser, ImVec2 from, float to_y) {
    browser.mouse_move(from.x, from.y + top_);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    browser.mouse_down(from.x, from.y + top_);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (int i = 1; i <= 4; ++i) {
      browser.mouse_move(from.x, from.y + top_ + (to_y - from.y) * static_cast<float>(i) / 4);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    browser.mouse_up(from.x, to_y + top_);
    settle(browser);
  }
  // Until a frame shows the last input the page sent (the release of a drag ended the drag).
  static void settle(Browser& browser) {
    browser.wait_for("felisStats.acked >= felisStats.sent", 30);
  }
  // The session the served workbench shows now (its download).
  static Session shown(const ServeProcess& server) {
    const Reply reply =
        request(server.port(), http::verb::get, "/download/session.json?token=" + server.token());
    if (reply.status != 200) throw std::runtime_error("the download failed: " + reply.body);
    return parse_session(reply.body, "download");
  }
  // Polls the shown session until done(it) (at most 30 s).
  static Session wait_shown(const ServeProcess& server,
                            const std::function<bool(const Session&)>& done) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    Session s = shown(server);
    while (!done(s) && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      s = shown(server);
    }
    return s;
  }
  // The colour of the page's picture at a point of the workbench (where click() aims).
  [[nodiscard]] std::array<int, 3> page_colour(Browser& browser, ImVec2 at) const {
    const auto png = browser.screenshot_png();
    int w = 0, h = 0, n = 0;
    unsigned char* pixels =
        stbi_load_from_memory(png.data(), static_cast<int>(png.size()), &w, &h, &n, 3);
    std::array<int, 3> colour{-1000, -1000, -1000};
    const int x = static_cast<int>(at.x);
    const int y = static_cast<int>(at.y + top_);
    if (pixels != nullptr && x >= 0 && x < w && y >= 0 && y < h) {
      const unsigned char* p = pixels + (static_cast<std::size_t>(y) * w + x) * 3;
      colour = {p[0], p[1], p[2]};
    }
    stbi_image_free(pixels);
    return colour;
  }
  static void save_screenshot(Browser& browser, const std::string& name) {
    const auto png = browser.screenshot_png();
    std::ofstream(fs::path(FELIS_SHOT_DIR) / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  }
  double top_ = 0;
  int width_ = 0;
  int height_ = 0;
};

TEST_F(BrowserTest, OptimiseDragUndoSaveReachTheFile) {
  const fs::path root = fresh_root("edit");
  fs::copy_file(fs::path(FELIS_SOURCE_DIR) / "sessions" / "paper.json", root / "work.json");
  ServeProcess server(root, {"work.json"});
  Browser browser(BrowserOptions{1280, 830, 60});
  open(browser, server);
  ASSERT_EQ(width_, 1280);

  // Not blank: the workbench's picture has many colours across the canvas.
  const auto png = browser.screenshot_png();
  int w = 0, h = 0, n = 0;
  unsigned char* pixels =
      stbi_load_from_memory(png.data(), static_cast<int>(png.size()), &w, &h, &n, 3);
  ASSERT_NE(pixels, nullptr);
  std::set<int> colours;
  for (int y = static_cast<int>(top_) + 4; y < h; y += 7) {
    for (int x = 0; x < w; x += 7) {
      const unsigned char* p = pixels + (static_cast<std::size_t>(y) * w + x) * 3;
      colours.insert(p[0] << 16 | p[1] << 8 | p[2]);
    }
  }
  stbi_image_free(pixels);
  EXPECT_GT(colours.size(), 200u) << "the page shows a nearly blank picture";

  Mirror mirror(width_, height_);
  const Session given = load_session(root / "work.json");
  mirror.show(given, root / "work.json");
  click(browser, mirror.centre("Optimise"));
  // The run is over (and unsaved) before its result is read: a session downloaded while it runs
  // holds the best so far.
  browser.wait_for("felisStats.state && felisStats.state.modified && !felisStats.state.running",
                   120);
  settle(browser);
  const Session optimised = shown(server);
  ASSERT_TRUE(optimised.result.has_value()) << server.log();
  ASSERT_GE(optimised.result->history.size(), 500u);
  ASSERT_NE(optimised.controls.coefficients, given.controls.coefficients);

  // Two drags on the torque plot, each by about two newton-metres.
  mirror.show(optimised, root / "work.json");
  const double a0 = optimised.controls.coefficients[0][2];
  drag(browser, mirror.centre("knot:1:2"), mirror.torque_y(a0 + 2.0));
  const Session first =
      wait_shown(server, [&](const Session& s) { return s.controls.coefficients[0][2] != a0; });
  const double a1 = first.controls.coefficients[0][2];
  EXPECT_NEAR(a1, a0 + 2.0, 0.5) << server.log();
  const double b0 = optimised.controls.coefficients[1][3];
  mirror.show(first, root / "work.json");
  drag(browser, mirror.centre("knot:2:3"), mirror.torque_y(b0 - 2.0));
  const Session second =
      wait_shown(server, [&](const Session& s) { return s.controls.coefficients[1][3] != b0; });
  EXPECT_NEAR(second.controls.coefficients[1][3], b0 - 2.0, 0.5);
  EXPECT_EQ(second.controls.coefficients[0][2], a1);

  // Ctrl+Z takes the second drag back; Ctrl+S saves.
  browser.key("z", "KeyZ", 90, 2);
  settle(browser);
  const Session undone =
      wait_shown(server, [&](const Session& s) { return s.controls.coefficients[1][3] == b0; });
  EXPECT_EQ(undone.controls.coefficients[1][3], b0);
  EXPECT_EQ(undone.controls.coefficients[0][2], a1);
  browser.key("s", "KeyS", 83, 2);
  browser.wait_for("felisStats.state && !felisStats.state.modified", 30);

  const Session saved = load_session(root / "work.json");
  auto expected = optimised.controls.coefficients;
  expected[0][2] = a1;
  EXPECT_EQ(saved.controls.coefficients, expected);
  ASSERT_TRUE(saved.result.has_value());
  EXPECT_EQ(saved.result->history, optimised.result->history);
  EXPECT_EQ(saved.problem.penalty, given.problem.penalty);
  save_screenshot(browser, "serve-browser.png");
  if (HasFailure()) std::cout << "felis serve's log:\n" << server.log();
  EXPECT_NE(server.log().find("wrote " + (root / "work.json").string()), std::string::npos)
      << server.log();
}

// The person's clipboard and the workbench's: a paste in the page types into the field that has
// focus; Ctrl+C in a field reaches the page (which puts it on the clipboard).
TEST_F(BrowserTest, PasteAndCopyGoThroughTheClipboard) {
  const fs::path root = fresh_root("clipboard");
  fs::copy_file(fs::path(FELIS_SOURCE_DIR) / "sessions" / "paper.json", root / "work.json");
  ServeProcess server(root, {"work.json"});
  Browser browser(BrowserOptions{1280, 830, 60});
  open(browser, server);
  Mirror mirror(width_, height_);
  mirror.show(load_session(root / "work.json"), root / "work.json");
  const ImVec2 field = mirror.centre("param:optimizer.iterations");
  click(browser, field);  // the field selects its text
  settle(browser);
  browser.evaluate(
      "(() => { const data = new DataTransfer(); data.setData('text/plain', '250');"
      " document.getElementById('screen').dispatchEvent("
      " new ClipboardEvent('paste', { clipboardData: data, bubbles: true })); })()");
  settle(browser);
  browser.key("Enter", "Enter", 13);
  const Session pasted =
      wait_shown(server, [](const Session& s) { return s.optimizer.iterations == 250; });
  EXPECT_EQ(pasted.optimizer.iterations, 250) << server.log();

  click(browser, field);
  settle(browser);
  browser.key("c", "KeyC", 67, 2);
  browser.wait_for("felisStats.clipboard === '250'", 30);
}

TEST_F(BrowserTest, OneTabControlsAndAClosedTabStopsNothing) {
  const fs::path root = fresh_root("tabs");
  fs::copy_file(fs::path(FELIS_SOURCE_DIR) / "sessions" / "paper.json", root / "work.json");
  ServeProcess server(root, {"work.json"});
  auto first = std::make_unique<Browser>(BrowserOptions{1280, 830, 60});
  open(*first, server);
  first->wait_for("felisStats.state.control", 30);
  EXPECT_EQ(first->evaluate("document.getElementById('role').textContent").get<std::string>(),
            "You control");

  // A second tab (a client of its own) watches; when it takes control, the first says so.
  WsClient second;
  ASSERT_TRUE(second.connect(server.port(), "/ws?token=" + server.token(),
                             "http://127.0.0.1:" + std::to_string(server.port())));
  second.send_text(R"({"t":"hello","seq":1,"w":1280,"h":801})");
  first->wait_for("felisStats.state.clients === 2", 30);
  EXPECT_EQ(first->evaluate("document.getElementById('role').textContent").get<std::string>(),
            "You control (1 other tab watching)");
  second.send_text(R"({"t":"take","seq":2})");
  first->wait_for("!felisStats.state.control", 30);
  EXPECT_EQ(first->evaluate("document.getElementById('role').textContent").get<std::string>(),
            "Watching: tab 2 controls");
  EXPECT_FALSE(first->evaluate("document.getElementById('take').hidden").get<bool>());
  // The watching tab's clicks move nothing; "Take control" gives it back.
  first->click(640, 400);
  first->click(first->evaluate("document.getElementById('take').getBoundingClientRect().x + 5")
                   .get<double>(),
               10);
  first->wait_for("felisStats.state.control", 30);

  // A long run, started from the first tab, goes on when the tab closes.
  Mirror mirror(width_, height_);
  mirror.show(load_session(root / "work.json"), root / "work.json");
  click(*first, mirror.centre("param:optimizer.iterations"));
  first->key("a", "KeyA", 65, 2);  // the field's text selected, then replaced
  for (const char digit : std::string("100000")) {
    first->key(std::string(1, digit), std::string("Digit") + digit, digit);
  }
  first->key("Enter", "Enter", 13);
  click(*first, mirror.centre("Optimise"));
  first->wait_for("felisStats.state.running", 30);
  first.reset();  // the tab closes
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const Session later = shown(server);
  ASSERT_TRUE(later.result.has_value());
  const std::size_t done = later.result->history.size();
  EXPECT_GT(done, 0u);
  // A new tab shows the run as it is now: still running, further on.
  Browser again(BrowserOptions{1280, 830, 60});
  open(again, server);
  again.wait_for("felisStats.state.running", 30);
  EXPECT_GT(shown(server).result->history.size(), done);
  save_screenshot(again, "serve-reconnected.png");
}

// Issue 22, item 5 in the browser: a session served again after its server was killed offers its
// recovered changes in the page; Restore shows them, unsaved, and Ctrl+S writes them to the file.
TEST_F(BrowserTest, RecoveredChangesAreOfferedInThePageAndRestored) {
  const fs::path root = fresh_root("recovery");
  fs::copy_file(fs::path(FELIS_SOURCE_DIR) / "sessions" / "paper.json", root / "work.json");
  // What a killed server left beside the session: its changes (τ = 100) in the recovery file.
  Session recovered = load_session(root / "work.json");
  const double penalty = recovered.problem.penalty;
  recovered.problem.penalty = 100;
  workbench::RecoveryHeader header;
  header.of = root / "work.json";
  header.original = workbench::file_stamp(root / "work.json");
  header.saved_ms = 1710250325000;
  workbench::put_recovery_header(recovered, header);
  save_session_atomic(recovered, root / "work.recovery.json");

  ServeProcess server(root, {"work.json"});
  Browser browser(BrowserOptions{1280, 830, 60});
  open(browser, server);
  browser.wait_for("felisStats.state && felisStats.state.recovery === 'work.recovery.json'", 60);
  EXPECT_EQ(shown(server).problem.penalty, penalty);  // offered, not applied
  Mirror mirror(width_, height_, true);
  mirror.show(load_session(root / "work.json"), root / "work.json");
  // Until the page shows the prompt (Restore where the mirror draws it, in its colour: the
  // picture is JPEG), then a click on it.
  const ImVec2 restore = mirror.centre("Restore");
  const std::array<int, 3> expected = mirror.colour(restore);
  const auto shows_restore = [&] {
    const std::array<int, 3> seen = page_colour(browser, restore);
    for (int c = 0; c < 3; ++c) {
      if (std::abs(seen[c] - expected[c]) > 24) return false;
    }
    return true;
  };
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!shows_restore() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  save_screenshot(browser, "serve-recovery.png");
  ASSERT_TRUE(shows_restore()) << "the page shows no Restore button\n" << server.log();
  click(browser, restore);
  browser.wait_for("felisStats.state.recovery === '' && felisStats.state.modified", 30);
  EXPECT_EQ(shown(server).problem.penalty, 100.0);
  browser.key("s", "KeyS", 83, 2);
  browser.wait_for("felisStats.state && !felisStats.state.modified", 30);
  EXPECT_EQ(load_session(root / "work.json").problem.penalty, 100.0) << server.log();
  EXPECT_FALSE(fs::exists(root / "work.recovery.json"));
  save_screenshot(browser, "serve-restored.png");
}

}  // namespace
}  // namespace felis::serve::testing
