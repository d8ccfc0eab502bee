// `felis serve` against a client that is not its page: the token, Host and Origin rules, bad
// messages of every kind closing only the connection that sent them, uploads validated and kept
// inside --root, downloads that are the session, and memory that stays flat over many
// connections. The real page in a real browser is browser_test.cpp.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

#include "client.hpp"
#include "felis/serve/protocol.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "serve_process.hpp"

namespace felis::serve::testing {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string origin(const ServeProcess& server) {
  return "http://127.0.0.1:" + std::to_string(server.port());
}

// A page's first steps: connect, hello, and the first frame.
bool first_frame(WsClient& client, const ServeProcess& server) {
  if (!client.connect(server.port(), "/ws?token=" + server.token(), origin(server))) return false;
  client.send_text(R"({"t":"hello","seq":1,"w":1280,"h":800})");
  const auto frame = client.read_until(true, std::chrono::seconds(30));
  return frame && read_frame_header(frame->data).width == 1280;
}

TEST(Serve, NoOneWithoutTheTokenTheHostOrTheOrigin) {
  const fs::path root = fresh_root("security");
  ServeProcess server(root, {});
  const unsigned short port = server.port();
  const std::string good = "/?token=" + server.token();
  EXPECT_EQ(server.token().size(), 32u);  // 128 bits as hex

  Reply page = request(port, http::verb::get, good);
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("app.js?token=" + server.token()), std::string::npos);
  EXPECT_NE(page.headers["Content-Security-Policy"].find("default-src 'none'"), std::string::npos);
  EXPECT_EQ(page.headers["X-Frame-Options"], "DENY");

  EXPECT_EQ(request(port, http::verb::get, "/").status, 403);
  EXPECT_EQ(request(port, http::verb::get, "/").body, "no token\n");
  std::string wrong = server.token();
  wrong[31] = wrong[31] == '0' ? '1' : '0';
  EXPECT_EQ(request(port, http::verb::get, "/?token=" + wrong).body, "a wrong token\n");
  EXPECT_EQ(request(port, http::verb::get, "/?token=" + server.token() + "0").status, 403);
  EXPECT_EQ(request(port, http::verb::get, "/app.js").status, 403);
  EXPECT_EQ(request(port, http::verb::get, "/download/session.json").status, 403);
  EXPECT_EQ(request(port, http::verb::post, "/upload?name=a.json", {}, "{}").status, 403);
  // DNS rebinding: a name that resolves here is not this server.
  const Reply rebound =
      request(port, http::verb::get, good, {{"Host", "evil.example:" + std::to_string(port)}});
  EXPECT_EQ(rebound.status, 403);
  EXPECT_NE(rebound.body.find("Host"), std::string::npos);
  EXPECT_EQ(request(port, http::verb::get, good, {{"Host", "127.0.0.1:1"}}).status, 403);
  EXPECT_EQ(
      request(port, http::verb::get, good, {{"Host", "localhost:" + std::to_string(port)}}).status,
      200);
  const Reply foreign = request(port, http::verb::get, good, {{"Origin", "http://evil.example"}});
  EXPECT_EQ(foreign.status, 403);
  EXPECT_NE(foreign.body.find("Origin"), std::string::npos);
  EXPECT_EQ(request(port, http::verb::get, "/nothing?token=" + server.token()).status, 404);

  // No socket without the token or from another origin.
  WsClient no_token;
  EXPECT_FALSE(no_token.connect(port, "/ws", origin(server)));
  WsClient other_origin;
  EXPECT_FALSE(other_origin.connect(port, "/ws?token=" + server.token(), "http://evil.example"));
  EXPECT_NE(server.log().find("refused GET /ws from"), std::string::npos) << server.log();
  WsClient page_client;
  EXPECT_TRUE(first_frame(page_client, server)) << server.log();
  EXPECT_TRUE(server.alive());
}

TEST(Serve, BadMessagesCloseOnlyTheirConnection) {
  const fs::path root = fresh_root("fuzz");
  ServeProcess server(root, {});
  WsClient watcher;
  ASSERT_TRUE(first_frame(watcher, server)) << server.log();

  const std::string hello = R"({"t":"hello","seq":1,"w":1280,"h":800})";
  std::mt19937 random(20261221);
  const std::vector<std::vector<std::string>> attacks = {
      {"not json at all"},
      {hello, std::string(5000, '{')},           // over the cap
      {hello, R"({"t":"move","seq":2,"x":1,)"},  // truncated
      {R"({"t":"move","seq":1,"x":1,"y":1})"},   // before hello
      {hello, R"({"t":"move","seq":5,"x":1,"y":1})", R"({"t":"move","seq":3,"x":1,"y":1})"},
      {hello, hello},  // a second hello
      {hello, R"({"t":"key","seq":2,"k":99999,"d":1,"m":0})"},
      {hello, R"({"t":"jump","seq":2})"},
  };
  int closed = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(4);
  for (int round = 0; std::chrono::steady_clock::now() < until || round < 20; ++round) {
    WsClient attacker;
    ASSERT_TRUE(attacker.connect(server.port(), "/ws?token=" + server.token(), origin(server)))
        << attacker.why();
    if (round % 10 == 9) {
      std::string noise(1 + random() % 3000, '\0');
      for (char& c : noise) c = static_cast<char>(random());
      attacker.send_binary(noise);  // binary, random
    } else {
      for (const std::string& m : attacks[static_cast<std::size_t>(round) % attacks.size()]) {
        attacker.send_text(m);
      }
    }
    // The server closes this connection with a policy error and its reason.
    while (attacker.read(std::chrono::seconds(20))) {
    }
    if (attacker.closed() && attacker.close_code() == 1008) ++closed;
  }
  EXPECT_GE(closed, 20);
  // The watcher is still served, and a new page is too.
  EXPECT_TRUE(server.alive());
  WsClient next;
  EXPECT_TRUE(first_frame(next, server)) << server.log();
  const std::string log = server.log();
  EXPECT_NE(log.find("a message over 4096 bytes"), std::string::npos) << log;
  EXPECT_NE(log.find("out of order"), std::string::npos) << log;
  EXPECT_NE(log.find("a message before hello"), std::string::npos) << log;
  EXPECT_NE(log.find("a binary message"), std::string::npos) << log;
}

// The controlling page's size is the workbench's (at least its minimum, 800×600); a resize is
// sent whole.
TEST(Serve, ThePageSizesTheWorkbench) {
  const fs::path root = fresh_root("size");
  ServeProcess server(root, {});
  WsClient page;
  ASSERT_TRUE(page.connect(server.port(), "/ws?token=" + server.token(), origin(server)));
  // The next frame of a width (frames of the size before may still come first).
  std::optional<Message> frame;
  auto frame_of = [&](int width) {
    for (int i = 0; i < 10; ++i) {
      frame = page.read_until(true, std::chrono::seconds(30));
      if (!frame) break;
      const FrameHeader h = read_frame_header(frame->data);
      if (h.width == width) return h;
    }
    ADD_FAILURE() << "no frame " << width << " pixels wide";
    return FrameHeader{};
  };
  page.send_text(R"({"t":"hello","seq":1,"w":1000,"h":700})");
  FrameHeader h = frame_of(1000);
  EXPECT_EQ(h.height, 700);
  page.send_text(R"({"t":"size","seq":2,"w":1100,"h":650})");
  h = frame_of(1100);
  EXPECT_EQ(h.height, 650);
  EXPECT_EQ(h.x, 0);  // sent whole
  EXPECT_EQ(h.y, 0);
  EXPECT_EQ(h.w, 1100);
  EXPECT_EQ(h.h, 650);
  EXPECT_GE(h.ack, 2u);
  page.send_text(R"({"t":"size","seq":3,"w":500,"h":400})");
  h = frame_of(800);  // the workbench's minimum; the page scales it down
  EXPECT_EQ(h.height, 600);
  ASSERT_TRUE(frame);
  // The JPEG is the rectangle the header names.
  const std::string jpeg = frame->data.substr(kFrameHeaderBytes);
  EXPECT_EQ(jpeg.substr(0, 2), "\xff\xd8");
}

TEST(Serve, FiftyConnectionsLeaveTheMemoryFlat) {
  const fs::path root = fresh_root("cycles");
  // In an AddressSanitizer build the allocator's quarantine holds freed memory back (RSS grew by
  // 55 MB over these 50 cycles with it): without it, freed memory is reused as in a plain build,
  // and a leak still shows. (A plain build ignores ASAN_OPTIONS.)
  const char* asan = std::getenv("ASAN_OPTIONS");
  std::string options = asan != nullptr ? std::string(asan) + ":" : std::string();
  options += "quarantine_size_mb=0:thread_local_quarantine_size_kb=0";
  ServeProcess server(root, {}, {"ASAN_OPTIONS=" + options});
  auto cycle = [&] {
    WsClient client;
    ASSERT_TRUE(first_frame(client, server)) << server.log();
    client.close();
  };
  for (int i = 0; i < 10; ++i) cycle();  // the first frames allocate what the later reuse
  const long before = server.rss_kb();
  for (int i = 0; i < 50; ++i) cycle();
  const long after = server.rss_kb();
  std::cout << "felis serve RSS: " << before << " kB after 10 connections, " << after
            << " kB after 60\n";
  EXPECT_LT(after - before, 8192) << "RSS grew from " << before << " to " << after << " kB";
  EXPECT_TRUE(server.alive());
}

TEST(Serve, UploadsAreValidatedAndStayInTheRoot) {
  const fs::path root = fresh_root("upload");
  ServeProcess server(root, {});
  const std::string paper = read_text(FELIS_SOURCE_DIR "/sessions/paper.json");
  const std::string up = "/upload?token=" + server.token() + "&name=";
  Reply ok = request(server.port(), http::verb::post, up + "..%2F..%2Fescape.json", {}, paper);
  EXPECT_EQ(ok.status, 200) << ok.body;
  EXPECT_TRUE(fs::exists(root / "escape.json"));
  EXPECT_FALSE(fs::exists(root.parent_path() / "escape.json"));
  EXPECT_FALSE(fs::exists(root.parent_path().parent_path() / "escape.json"));
  // The same name again is kept beside, never over the first.
  EXPECT_EQ(request(server.port(), http::verb::post, up + "escape.json", {}, paper).status, 200);
  EXPECT_TRUE(fs::exists(root / "escape-2.json"));

  const Reply bad = request(server.port(), http::verb::post, up + "bad.json", {},
                            R"({"version": 1, "problem": {"x0": [0, 0, 0, "x"]}})");
  EXPECT_EQ(bad.status, 400);
  EXPECT_FALSE(fs::exists(root / "bad.json"));
  EXPECT_EQ(request(server.port(), http::verb::post, up + "notes.txt", {}, paper).status, 400);
  const Reply big = request(server.port(), http::verb::post, up + "big.json", {},
                            std::string((std::size_t{16} << 20) + 1, ' '));
  EXPECT_EQ(big.status, 413);
  EXPECT_FALSE(fs::exists(root / "big.json"));
  EXPECT_TRUE(server.alive());
}

TEST(Serve, DownloadsAreTheSessionShown) {
  const fs::path root = fresh_root("download");
  fs::copy_file(FELIS_SOURCE_DIR "/sessions/paper-replay.json", root / "replay.json");
  ServeProcess server(root, {"replay.json"});
  Reply json =
      request(server.port(), http::verb::get, "/download/session.json?token=" + server.token());
  ASSERT_EQ(json.status, 200);
  EXPECT_EQ(json.headers["Content-Disposition"], "attachment; filename=\"replay.json\"");
  const Session shown = parse_session(json.body, "download");
  const Session given = load_session(root / "replay.json");
  EXPECT_EQ(shown.controls.coefficients, given.controls.coefficients);
  EXPECT_EQ(shown.problem.penalty, given.problem.penalty);
  const Reply csv =
      request(server.port(), http::verb::get, "/download/trajectory.csv?token=" + server.token());
  EXPECT_EQ(csv.status, 200);
  EXPECT_EQ(csv.body.rfind("t,", 0), 0u) << csv.body.substr(0, 80);
  const Reply png =
      request(server.port(), http::verb::get, "/download/dashboard.png?token=" + server.token());
  EXPECT_EQ(png.status, 200);
  EXPECT_EQ(png.body.substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_EQ(session_text(png.body, "png"), dump_session(parse_session(json.body, "d")));
  Reply robot =
      request(server.port(), http::verb::get, "/download/robot.png?token=" + server.token());
  EXPECT_EQ(robot.status, 200);
  EXPECT_EQ(robot.headers["Content-Disposition"], "attachment; filename=\"replay-robot.png\"");
  EXPECT_NE(robot.body, png.body);
  EXPECT_EQ(request(server.port(), http::verb::get, "/download/nothing.png?token=" + server.token())
                .status,
            404);
  EXPECT_EQ(request(server.port(), http::verb::get,
                    "/download/..%2F..%2Fetc%2Fpasswd?token=" + server.token())
                .status,
            404);
}

TEST(Serve, ConnectionsAreCapped) {
  const fs::path root = fresh_root("cap");
  ServeProcess server(root, {"--max-connections", "3"});
  std::vector<std::unique_ptr<WsClient>> pages;
  for (int i = 0; i < 3; ++i) {
    pages.push_back(std::make_unique<WsClient>());
    ASSERT_TRUE(first_frame(*pages.back(), server)) << server.log();
  }
  WsClient fourth;
  EXPECT_FALSE(fourth.connect(server.port(), "/ws?token=" + server.token(), origin(server)));
  pages.pop_back();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  WsClient again;
  EXPECT_TRUE(first_frame(again, server)) << server.log();
  EXPECT_NE(server.log().find("are open (the cap)"), std::string::npos);
}

// Reads the page's messages until a state message for which done(state) holds (true), or 60 s
// have passed (false). One read waits the whole time that is left: a read given up leaves the
// client's socket unusable (WsClient::read cancels it).
bool wait_for_state(WsClient& page, const std::function<bool(const nlohmann::json&)>& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::string seen;  // printed when none came
  int frames = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto m = page.read(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!m) break;
    if (m->binary) {
      ++frames;
      continue;
    }
    seen += "  " + m->data + "\n";
    const nlohmann::json state = nlohmann::json::parse(m->data, nullptr, false);
    if (state.is_object() && state.value("t", "") == "state" && done(state)) return true;
  }
  std::cout << "no such state came; the page was sent " << frames << " frames and:\n"
            << seen << (page.closed() ? "  (closed: " + page.close_reason() + ")\n" : "");
  return false;
}

// A click on Step 1 (the Run tab's second row) makes a run: unsaved work. Returns once the page
// is told the run is over and the session is modified (a fixed second was too short on a loaded
// machine).
bool make_unsaved_run(WsClient& page) {
  page.send_text(R"({"t":"move","seq":2,"x":57,"y":109})");
  page.send_text(R"({"t":"button","seq":3,"x":57,"y":109,"b":0,"d":1,"m":0})");
  page.send_text(R"({"t":"button","seq":4,"x":57,"y":109,"b":0,"d":0,"m":0})");
  return wait_for_state(page, [](const nlohmann::json& state) {
    return state.value("modified", false) && !state.value("running", true);
  });
}

// The recovery file a new page's state names as offered (the state may come before the first
// frame), waited for; "" when none comes.
std::string offered_recovery(const ServeProcess& server) {
  WsClient page;
  if (!page.connect(server.port(), "/ws?token=" + server.token(), origin(server))) return {};
  page.send_text(R"({"t":"hello","seq":1,"w":1280,"h":800})");
  std::string offered;
  wait_for_state(page, [&](const nlohmann::json& state) {
    offered = state.value("recovery", std::string());
    return !offered.empty();
  });
  return offered;
}

// The recovery files in root (NAME.recovery.json, unsaved-TIME.recovery.json …).
std::vector<fs::path> recovery_files(const fs::path& root) {
  std::vector<fs::path> found;
  for (const auto& entry : fs::directory_iterator(root)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".recovery") != std::string::npos && name.ends_with(".json")) {
      found.push_back(entry.path());
    }
  }
  return found;
}

TEST(Serve, StoppingKeepsUnsavedWorkAndTellsTheNonLoopbackRisk) {
  const fs::path root = fresh_root("stop");
  {
    ServeProcess server(root, {"--bind", "0.0.0.0"});
    EXPECT_NE(server.log().find("reachable from the network"), std::string::npos);
    WsClient page;
    ASSERT_TRUE(first_frame(page, server));
    ASSERT_TRUE(make_unsaved_run(page)) << "the click on Step 1 made no run";
    EXPECT_EQ(server.stop(), 0);
    EXPECT_NE(server.log().find("unsaved changes: kept in"), std::string::npos) << server.log();
  }
  // Kept as the recovery of a session with no file, in the root, with the run.
  const std::vector<fs::path> kept = recovery_files(root);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].filename().string().rfind("unsaved-", 0), 0u) << kept[0];
  EXPECT_EQ(load_session(kept[0]).result.has_value(), true);
  // Started again with no session: offered.
  ServeProcess again(root, {});
  EXPECT_EQ(offered_recovery(again), kept[0].filename().string()) << again.log();
}

// Killed (nothing runs after SIGKILL): the last autosave is there, and starting again on the same
// session offers it. On the way: undo back to the file removes it, and a redo with the page idle
// afterwards is autosaved all the same.
TEST(Serve, AKilledServerOffersTheUnsavedWorkWhenStartedAgain) {
  const fs::path root = fresh_root("killed");
  fs::copy_file(fs::path(FELIS_SOURCE_DIR) / "sessions" / "paper.json", root / "paper.json");
  const std::string original = read_text(root / "paper.json");
  {
    ServeProcess server(root, {"paper.json"});
    WsClient page;
    ASSERT_TRUE(first_frame(page, server));
    ASSERT_TRUE(make_unsaved_run(page)) << "the click on Step 1 made no run";
    // A run's end is autosaved at once (beside the session, in the root): in the frame that
    // showed it, before the state that said so.
    ASSERT_TRUE(fs::exists(root / "paper.recovery.json")) << server.log();
    // Ctrl+Z goes back to the file: nothing is unsaved, the recovery file goes. Ctrl+Y brings the
    // run back, and the page then sends nothing: the autosave comes from the loop's tick, with no
    // frame drawn.
    // (The file is watched, the page's messages left unread meanwhile: a few frames wait.)
    const auto wait_for = [&](bool exists) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      while (fs::exists(root / "paper.recovery.json") != exists &&
             std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      return fs::exists(root / "paper.recovery.json") == exists;
    };
    ASSERT_TRUE(page.send_text(R"({"t":"key","seq":5,"k":90,"d":1,"m":1})"));
    ASSERT_TRUE(page.send_text(R"({"t":"key","seq":6,"k":90,"d":0,"m":1})"));
    ASSERT_TRUE(wait_for(false)) << "undone to the file, the recovery file stays\n" << server.log();
    ASSERT_TRUE(page.send_text(R"({"t":"key","seq":7,"k":89,"d":1,"m":1})"));
    ASSERT_TRUE(page.send_text(R"({"t":"key","seq":8,"k":89,"d":0,"m":1})"));
    ASSERT_TRUE(wait_for(true)) << "redone, the run is not autosaved\n" << server.log();
    EXPECT_EQ(server.kill(), 128 + SIGKILL);
  }
  EXPECT_EQ(read_text(root / "paper.json"), original);
  const Session kept = load_session(root / "paper.recovery.json");
  ASSERT_TRUE(kept.result.has_value());
  EXPECT_EQ(kept.result->iterations, 1);
  ServeProcess again(root, {"paper.json"});
  EXPECT_EQ(offered_recovery(again), "paper.recovery.json") << again.log();
  // Offered, not applied: the session shown is the file's until the answer.
  EXPECT_TRUE(fs::exists(root / "paper.recovery.json"));
}

}  // namespace
}  // namespace felis::serve::testing
