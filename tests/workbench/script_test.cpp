// Scripts: every bad action is named by its index; the issue's scripted session (load paper.json,
// change τ, run 20 iterations, drag a knot, save) through the real widgets; saved sessions reopen
// exactly and continue exactly; frames keep coming while an iteration runs.
#include <gtest/gtest.h>

#include <chrono>

#include <cstdlib>
#include <fstream>

#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/ui/snapshot.hpp"
#include "felis/workbench/script.hpp"
#include "fixture.hpp"

namespace felis::workbench {
namespace {

using testing::WorkbenchFixture;

std::string script_error(const std::string& text) {
  try {
    parse_script(text, "s.json");
  } catch (const SessionError& e) {
    return e.what();
  }
  return "";
}

// Issue 16: nesting inside a value, an index beyond an int, a huge name: one short line each.
TEST(ScriptParse, DeepValuesHugeIndicesAndLongNamesGiveShortMessages) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_EQ(script_error("[{\"set\": \"problem.penalty\", \"value\": " + deep + "}]"),
            "s.json: invalid JSON at line 1, column 100: nested deeper than 64 arrays and objects");
  EXPECT_EQ(script_error(R"([{"drag_knot": {"input": 1, "knot": 99999999999, "value": 0}}])"),
            "s.json: /0/drag_knot/knot: expected a knot index in [0, 1000], got 99999999999");
  EXPECT_EQ(script_error(R"([{"drag_knot": {"input": 1, "knot": 1001, "value": 0}}])"),
            "s.json: /0/drag_knot/knot: expected a knot index in [0, 1000], got 1001");
  const std::string name(1'000'000, 'x');
  const std::string message = script_error("[{\"set\": \"" + name + "\", \"value\": 1}]");
  EXPECT_EQ(message, "s.json: /0/set: unknown parameter '" + std::string(60, 'x') +
                         "…' (felis parameters lists them)");
  EXPECT_LT(script_error("[{\"click\": \"Optimise\", \"" + name + "\": 1}]").size(), 300u);
  EXPECT_LT(script_error("[{\"set\": \"problem.dt\", \"value\": \"" + name + "\"}]").size(), 300u);
}

TEST(ScriptParse, EveryErrorNamesTheAction) {
  EXPECT_EQ(script_error(R"([{"frames": 1}, {"frames": 1}, {"frames": 2},
                            {"set": "problem.tau", "value": 3}])"),
            "s.json: /3/set: unknown parameter 'problem.tau' (did you mean 'problem.T'?)");
  EXPECT_EQ(script_error(R"([{"set": "problem.penalty", "value": -1}])"),
            "s.json: /0/value: expected a number in [0, 1000000], got \"-1\"");
  EXPECT_EQ(script_error(R"([{"set": "problem.penalty"}])"),
            "s.json: /0: \"set\" needs a \"value\"");
  EXPECT_NE(script_error(R"([{"clack": "Optimise"}])").find("/0: unknown action \"clack\""),
            std::string::npos);
  EXPECT_NE(
      script_error(R"([{"click": "Optimise", "wait": "idle"}])").find("one action per object"),
      std::string::npos);
  EXPECT_EQ(script_error(R"([{"drag_knot": {"input": 4, "knot": 1, "value": 0}}])"),
            "s.json: /0/drag_knot/input: expected the input 1, 2 or 3 (u1, u2, u3)");
  EXPECT_EQ(script_error(R"([{"snapshot": "../up.png"}])"),
            "s.json: /0/snapshot: \"../up.png\" must be a file name inside the --out directory");
  EXPECT_EQ(script_error(R"([{"save": "x.png"}])"), "s.json: /0/save: \"x.png\" must end in .json");
  EXPECT_EQ(script_error(R"([{"wait": "forever"}])"), "s.json: /0/wait: expected \"idle\"");
  EXPECT_EQ(script_error(R"([{"key": "hyper+z"}])"),
            "s.json: /0/key: unknown modifier \"hyper\" (ctrl, shift, alt)");
  EXPECT_NE(script_error(R"({"click": "Optimise"})").find("expected a JSON list"),
            std::string::npos);
  // The JSON itself is read as sessions are: where, duplicates, numbers beyond a double.
  EXPECT_EQ(script_error("[{"),
            "s.json: invalid JSON at line 1, column 3: syntax error while parsing object key - "
            "unexpected end of input; expected string literal");
  EXPECT_EQ(
      script_error(R"([{"frames": 1}, {"drag_knot": {"input": 1, "knot": 1, "value": 1e999}}])"),
      "s.json: /1/drag_knot/value: expected a finite number, got 1e999");
  EXPECT_EQ(script_error(R"([{"click": "Optimise", "click": "Stop"}])"),
            "s.json: /0/click: duplicate key \"click\": a key may appear only once in an object");
  EXPECT_EQ(script_error(" \n"),
            "s.json: empty: a script is a JSON list of actions, e.g. [{\"click\": \"Optimise\"}]");
  // A key's '/' and '~' are escaped in the path (RFC 6901), so the path leads to it.
  EXPECT_EQ(script_error(R"([{"click": "Optimise", "a/b~": 1}])"),
            "s.json: /0/a~1b~0: unexpected field in a \"click\" action");
  // Counts are capped at parse time: 10^7 frames played for about 16 h.
  EXPECT_EQ(script_error(R"([{"frames": 1}, {"frames": 10000000}])"),
            "s.json: /1/frames: expected an integer in [1, 10000]");
  EXPECT_EQ(script_error(R"([{"frames": 10001}])"),
            "s.json: /0/frames: expected an integer in [1, 10000]");
  EXPECT_EQ(script_error(R"([{"wait_iterations": 10000001}])"),
            "s.json: /0/wait_iterations: expected an integer in [1, 1000000]");
  EXPECT_EQ(parse_script(R"([{"frames": 10000}])", "s.json").at(0).count, 10000);
  // Valid values of every kind parse.
  const auto ok = parse_script(
      R"([{"set": "problem.xf.4", "value": "pi"}, {"set": "controls.zero_ends", "value": false},
          {"set": "optimizer.pso.max_velocity", "value": null}, {"key": "ctrl+shift+z"},
          {"wait_iterations": 5}])",
      "s.json");
  ASSERT_EQ(ok.size(), 5u);
  EXPECT_DOUBLE_EQ(std::get<double>(ok[0].value), kPi);
  EXPECT_EQ(ok[3].key, 'Z');
  EXPECT_TRUE(ok[3].ctrl && ok[3].shift);
  // The UI scale's keys: Ctrl+=, Ctrl+-, Ctrl+0.
  const auto scale =
      parse_script(R"([{"key": "ctrl+="}, {"key": "ctrl+-"}, {"key": "ctrl+0"}])", "s.json");
  EXPECT_EQ(scale.at(0).key, keys::kEqual);
  EXPECT_EQ(scale.at(1).key, keys::kMinus);
  EXPECT_EQ(scale.at(2).key, '0');
  EXPECT_TRUE(scale[0].ctrl && scale[1].ctrl && scale[2].ctrl);
  EXPECT_NE(script_error(R"([{"key": "ctrl+"}])").find("unknown key"), std::string::npos);
}

bool images_differ(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const std::string ca((std::istreambuf_iterator<char>(fa)), {});
  const std::string cb((std::istreambuf_iterator<char>(fb)), {});
  return !ca.empty() && !cb.empty() && ca != cb;
}

// Issue 12: a PNG opened as a session (the Open prompt opens any file load_session reads) is
// never replaced by Save: Save fails with a message and the picture stays; Save as writes JSON.
TEST_F(WorkbenchFixture, SaveNeverWritesOverAPngOpenedAsASession) {
  const auto out = testing::scratch_dir("png-open");
  const auto paper = testing::source_dir() / "sessions" / "paper.json";
  ui::Image image;
  image.width = 4;
  image.height = 4;
  image.rgba.assign(4 * 4 * 4, 200);
  const std::filesystem::path png = out / "picture.png";
  const std::string session = dump_session(load_session(paper));
  ui::write_png(png, image, {}, session);
  const std::string picture = io::read_file(png, io::kMaxSessionBytes, "a picture").text;
  bench->open(load_session(png), png);
  EXPECT_EQ(dump_session(bench->session()), session);
  try {
    bench->save();
    ADD_FAILURE() << "Save wrote over the PNG";
  } catch (const SessionError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write: is a PNG picture"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(io::read_file(png, io::kMaxSessionBytes, "a picture").text, picture);
  bench->save_as(out / "picture.json");
  // The same session, with the workbench's view settings added to its "ui" object.
  Session saved = load_session(out / "picture.json");
  Session opened = load_session(png);
  saved.ui.clear();
  opened.ui.clear();
  EXPECT_EQ(dump_session(saved), dump_session(opened));
  std::filesystem::remove_all(out);
}

// The issue's scripted test, in process, against the same widgets a person uses.
TEST_F(WorkbenchFixture, ScriptedSessionChangesTauRunsDragsAndSaves) {
  const auto out = testing::scratch_dir("scripted");
  const auto paper = testing::source_dir() / "sessions" / "paper.json";
  bench->open(load_session(paper), paper);
  const auto actions = parse_script(R"([
      {"snapshot": "before.png"},
      {"set": "problem.penalty", "value": 100},
      {"set": "optimizer.iterations", "value": 20},
      {"set": "optimizer.pso.threads", "value": 2},
      {"click": "Optimise"},
      {"wait": "idle"},
      {"drag_knot": {"input": 2, "knot": 3, "value": 1.5}},
      {"snapshot": "after.png"},
      {"save": "saved.json"}
    ])",
                                    "issue.json");
  ScriptPlayer player(*bench, *renderer, {out, 600.0, "issue.json"});
  player.run(actions);
  ASSERT_EQ(player.written().size(), 3u);

  const Session saved = load_session(out / "saved.json");
  EXPECT_EQ(saved.problem.penalty, 100.0);
  EXPECT_NEAR(saved.controls.coefficients[1][3], 1.5, 1e-9);
  ASSERT_TRUE(saved.result.has_value());
  ASSERT_TRUE(saved.result->swarm.has_value());
  EXPECT_EQ(saved.result->iterations, 20);
  EXPECT_EQ(saved.result->history.size(), 21u);
  EXPECT_TRUE(images_differ(out / "before.png", out / "after.png"));

  // The run is the one Pso gives for this seed and these settings.
  const FlipProblem problem = make_problem(saved);
  const Pso pso = make_pso(saved);
  Swarm expected = pso.initialize(problem);
  pso.run(problem, expected, 20);
  EXPECT_TRUE(*saved.result->swarm == expected);
  // The other knots are the swarm's best; the dragged one is what was dragged.
  Session best = saved;
  set_decision_vector(best, expected.global_best);
  best.controls.coefficients[1][3] = 1.5;
  EXPECT_EQ(best.controls.coefficients, saved.controls.coefficients);

  // Saved → reopened shows exactly what was saved, view settings included.
  bench->open(load_session(out / "saved.json"), out / "saved.json");
  frames(2);
  EXPECT_FALSE(bench->modified());
  EXPECT_EQ(dump_session(bench->session_with_run()), dump_session(saved));

  // Continue goes on exactly: 20 saved + 5 more equals 25 uninterrupted.
  player.run(parse_script(R"([{"set": "optimizer.iterations", "value": 5},
                              {"click": "Continue"}, {"wait": "idle"}])",
                          "continue.json"));
  Swarm uninterrupted = pso.initialize(problem);
  pso.run(problem, uninterrupted, 25);
  const auto run = bench->runner().snapshot();
  ASSERT_TRUE(run->has_swarm());
  EXPECT_TRUE(*run->swarm() == uninterrupted);
  EXPECT_TRUE(bench->modified());
  std::filesystem::remove_all(out);
}

TEST_F(WorkbenchFixture, ScriptKeysUndoAndRedoAndUnknownButtonsFail) {
  const auto out = testing::scratch_dir("keys");
  frames(1);
  ScriptPlayer player(*bench, *renderer, {out, 60.0, "keys.json"});
  player.run(parse_script(R"([{"set": "problem.penalty", "value": 12.5},
                              {"set": "controls.zero_ends", "value": false},
                              {"set": "problem.integrator", "value": "dopri5"},
                              {"key": "ctrl+z"}])",
                          "keys.json"));
  EXPECT_EQ(bench->session().problem.integrator, Integrator::kRk4);
  EXPECT_FALSE(bench->session().controls.zero_ends);
  player.run(parse_script(R"([{"key": "ctrl+z"}, {"key": "ctrl+z"}])", "keys.json"));
  EXPECT_EQ(bench->session().problem.penalty, Session().problem.penalty);
  EXPECT_TRUE(bench->session().controls.zero_ends);
  player.run(parse_script(R"([{"key": "ctrl+shift+z"}, {"key": "ctrl+y"}])", "keys.json"));
  EXPECT_EQ(bench->session().problem.penalty, 12.5);
  EXPECT_FALSE(bench->session().controls.zero_ends);

  try {
    player.run(parse_script(R"([{"frames": 1}, {"click": "Optimize"}])", "keys.json"));
    FAIL() << "an unknown button must fail";
  } catch (const SessionError& e) {
    EXPECT_EQ(e.path(), "/1/click");
    EXPECT_NE(e.message().find("no widget \"Optimize\""), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("Optimise"), std::string::npos) << e.message();
  }
  try {
    player.run(parse_script(R"([{"set": "controls.zero_ends", "value": true},
                                {"drag_knot": {"input": 1, "knot": 5, "value": 1}}])",
                            "keys.json"));
    FAIL() << "a fixed knot must fail";
  } catch (const SessionError& e) {
    EXPECT_EQ(e.path(), "/1/drag_knot");
    EXPECT_NE(e.message().find("fixed at 0"), std::string::npos) << e.message();
  }
  try {
    // T = 2.5 with dt = 0.3 is not an integer number of steps: the field refuses it.
    player.run(parse_script(R"([{"set": "problem.dt", "value": 0.3}])", "keys.json"));
    FAIL() << "a refused value must fail";
  } catch (const SessionError& e) {
    EXPECT_EQ(e.path(), "/0/set");
    EXPECT_NE(e.message().find("did not take problem.dt"), std::string::npos) << e.message();
  }
  std::filesystem::remove_all(out);
}

// The time limit bounds the whole script, not only its waits: with no time left, the first frame of
// any action fails, naming it (frames used to play to the end, 10^7 of them for about 16 h).
TEST_F(WorkbenchFixture, TheTimeLimitBoundsEveryAction) {
  const auto out = testing::scratch_dir("timeout");
  ScriptPlayer player(*bench, *renderer, {out, 0.0, "slow.json"});
  const std::pair<const char*, const char*> scripts[] = {
      {R"([{"frames": 3}])", "/0/frames"},
      {R"([{"key": "ctrl+z"}])", "/0/key"},
      {R"([{"click": "Optimise"}])", "/0/click"},
      {R"([{"snapshot": "x.png"}])", "/0/snapshot"}};
  for (const auto& [script, where] : scripts) {
    try {
      player.run(parse_script(script, "slow.json"));
      ADD_FAILURE() << script << " ran past the time limit";
    } catch (const SessionError& e) {
      EXPECT_EQ(e.path(), where);
      EXPECT_EQ(e.message(), "still running after 0 s, the script's time limit") << script;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(out / "x.png"));
  EXPECT_TRUE(bench->runner().idle()) << "the click went through";
  std::filesystem::remove_all(out);
}

std::string bytes_of(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// The SessionError a script fails with ("" path and message when it does not fail).
std::pair<std::string, std::string> script_failure(ScriptPlayer& player, const std::string& text) {
  try {
    player.run(parse_script(text, "s.json"));
  } catch (const SessionError& e) {
    return {e.path(), e.message()};
  }
  return {};
}

// In a script every save stays inside --out. Save of a session read from elsewhere writes
// out/<its name> and leaves the file it was read from alone (it wrote that file in place, and
// the run did not list it); Save as starts from there; a path edited in the Save as box to lead
// outside is refused, naming the key that pressed Enter.
TEST_F(WorkbenchFixture, ScriptSavesThroughTheWidgetsStayInsideOut) {
  const auto dir = testing::scratch_dir("confined");
  const auto source = dir / "paper.json";
  std::filesystem::copy_file(testing::source_dir() / "sessions" / "paper.json", source);
  const std::string original = bytes_of(source);
  const auto out = dir / "out";
  bench->open(load_session(source), source);
  ScriptPlayer player(*bench, *renderer, {out, 60.0, "s.json"});
  EXPECT_EQ(bench->path(), out / "paper.json");
  player.run(parse_script(R"([{"set": "problem.penalty", "value": 7}, {"click": "Save"},
                              {"set": "problem.penalty", "value": 8}, {"key": "ctrl+s"}])",
                          "s.json"));
  EXPECT_EQ(bytes_of(source), original);
  EXPECT_EQ(load_session(out / "paper.json").problem.penalty, 8.0);
  EXPECT_EQ(player.written(), std::vector<std::filesystem::path>{out / "paper.json"});

  player.run(parse_script(R"([{"set": "problem.penalty", "value": 9}, {"click": "Save as"},
                              {"frames": 2}, {"key": "enter"}, {"frames": 1}])",
                          "s.json"));
  EXPECT_EQ(load_session(out / "paper.json").problem.penalty, 9.0);
  EXPECT_EQ(player.written().size(), 1u);  // the same file, listed once

  // The box holds DIR/out/paper.json: End, ten times Left (before "paper.json") and four
  // Backspaces ("out/") make it DIR/paper.json, the session's own file.
  std::string edit = R"([{"set": "problem.penalty", "value": 10}, {"click": "Save as"},
                         {"frames": 2}, {"key": "end"})";
  for (int i = 0; i < 10; ++i) edit += R"(, {"key": "left"})";
  for (int i = 0; i < 4; ++i) edit += R"(, {"key": "backspace"})";
  edit += R"(, {"key": "enter"}, {"frames": 1}])";
  const auto [where, message] = script_failure(player, edit);
  EXPECT_EQ(where, "/18/key");
  EXPECT_EQ(message, source.string() + " is outside --out " + out.string());
  EXPECT_EQ(bytes_of(source), original);
  EXPECT_EQ(load_session(out / "paper.json").problem.penalty, 9.0);

  // A save through the widgets that fails fails the script (it only showed in the status line).
  std::filesystem::remove(out / "paper.json");
  std::filesystem::create_directory(out / "paper.json");
  const auto [failed_where, failed_message] = script_failure(player, R"([{"click": "Save"}])");
  EXPECT_EQ(failed_where, "/0/click");
  // (what the writer says after the path is the writer's)
  EXPECT_EQ(failed_message.rfind((out / "paper.json").string() + ": cannot ", 0), 0u)
      << failed_message;
  std::filesystem::remove_all(dir);
}

// Issue 12, defect 3: Save as onto another file that exists asks first; Cancel keeps the file, and
// Replace writes the session over it. Save as onto the session's own file is Save.
TEST_F(WorkbenchFixture, SaveAsOntoAnotherFileAsksFirst) {
  const auto dir = testing::scratch_dir("replace");
  const auto out = dir / "out";
  std::filesystem::create_directories(out);
  const auto own = out / "paper.json";
  std::filesystem::copy_file(testing::source_dir() / "sessions" / "paper.json", own);
  const auto other = out / "paper";
  { std::ofstream(other) << "keep me"; }
  bench->open(load_session(own), own);
  ScriptPlayer player(*bench, *renderer, {out, 60.0, "s.json"});
  // The box holds OUT/paper.json; five Backspaces make it OUT/paper, the other file.
  std::string to_other = R"([{"set": "problem.penalty", "value": 10}, {"click": "Save as"},
                             {"frames": 2}, {"key": "end"})";
  for (int i = 0; i < 5; ++i) to_other += R"(, {"key": "backspace"})";
  to_other += R"(, {"key": "enter"}, {"frames": 2}])";
  player.run(parse_script(to_other, "s.json"));
  EXPECT_EQ(bytes_of(other), "keep me");
  ASSERT_NE(bench->widgets().find("Replace"), nullptr) << "no question asked";
  player.run(parse_script(R"([{"click": "Cancel"}, {"frames": 2}])", "s.json"));
  EXPECT_EQ(bytes_of(other), "keep me");
  EXPECT_EQ(bench->widgets().find("Replace"), nullptr);
  EXPECT_TRUE(bench->modified());
  EXPECT_EQ(bench->path(), own);

  player.run(parse_script(to_other, "s.json"));
  player.run(parse_script(R"([{"click": "Replace"}, {"frames": 1}])", "s.json"));
  EXPECT_EQ(load_session(other).problem.penalty, 10.0);
  EXPECT_EQ(bench->path(), other);
  EXPECT_FALSE(bench->modified());

  // Its own file: saved at once.
  player.run(parse_script(R"([{"set": "problem.penalty", "value": 11}, {"click": "Save as"},
                              {"frames": 2}, {"key": "enter"}, {"frames": 2}])",
                          "s.json"));
  EXPECT_EQ(bench->widgets().find("Replace"), nullptr);
  EXPECT_EQ(load_session(other).problem.penalty, 11.0);
  std::filesystem::remove_all(dir);
}

// The files that snapshot and save name resolve inside --out through symlinks (also dangling
// ones), are refused before anything is written when they lead out, and are never the same file
// twice.
TEST_F(WorkbenchFixture, ScriptOutputsStayInsideOutThroughSymlinksAndDoNotRepeat) {
  namespace fs = std::filesystem;
  const auto dir = testing::scratch_dir("symlinks");
  const auto out = dir / "out";
  fs::create_directories(out / "sub");
  fs::create_directories(dir / "elsewhere");
  fs::create_directory_symlink("../elsewhere", out / "link");
  fs::create_directory_symlink("sub", out / "inner");
  fs::create_symlink(dir / "missing.json", out / "dangling.json");
  ScriptPlayer player(*bench, *renderer, {out, 60.0, "s.json"});

  auto failure = script_failure(player, R"([{"snapshot": "a.png"}, {"save": "link/x.json"}])");
  EXPECT_EQ(failure.first, "/1/save");
  EXPECT_EQ(failure.second, (out / "link/x.json").string() + " leaves --out " + out.string() +
                                ": " + (out / "link").string() + " is a symlink to ../elsewhere");
  EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));
  EXPECT_FALSE(fs::exists(out / "a.png"));  // refused before the first action
  failure = script_failure(player, R"([{"save": "link/deeper/x.json"}])");
  EXPECT_EQ(failure.first, "/0/save");
  EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));  // no folder made out there either
  failure = script_failure(player, R"([{"save": "dangling.json"}])");
  EXPECT_EQ(failure.second, (out / "dangling.json").string() + " leaves --out " + out.string() +
                                ": " + (out / "dangling.json").string() + " is a symlink to " +
                                (dir / "missing.json").string());
  EXPECT_FALSE(fs::exists(dir / "missing.json"));

  // A symlink that stays inside is fine, and the same file under two names is found.
  failure = script_failure(player, R"([{"snapshot": "sub/b.png"}, {"snapshot": "inner/b.png"}])");
  EXPECT_EQ(failure.first, "/1/snapshot");
  EXPECT_EQ(failure.second, (out / "inner/b.png").string() +
                                " is also written by /0/snapshot: give each output its own name");
  player.run(parse_script(R"([{"snapshot": "inner/c.png"}, {"save": "new/d.json"}])", "s.json"));
  EXPECT_TRUE(fs::exists(out / "sub" / "c.png"));
  EXPECT_TRUE(fs::exists(out / "new" / "d.json"));
  EXPECT_EQ(player.written(), (std::vector<fs::path>{out / "inner/c.png", out / "new/d.json"}));
  fs::remove_all(dir);
}

// A recent list inside --out is written by a save and listed; one outside is refused before the
// save writes anything.
TEST_F(WorkbenchFixture, ScriptListsTheRecentListAndRefusesOneOutsideOut) {
  const auto dir = testing::scratch_dir("recent-out");
  const auto out = dir / "out";
  WorkbenchOptions options;
  options.recent_file = out / "recent.txt";
  bench.reset();
  bench = std::make_unique<Workbench>(*renderer, options);
  {
    ScriptPlayer player(*bench, *renderer, {out, 60.0, "s.json"});
    player.run(parse_script(R"([{"save": "a.json"}])", "s.json"));
    EXPECT_EQ(player.written(),
              (std::vector<std::filesystem::path>{out / "a.json", out / "recent.txt"}));
  }
  options.recent_file = dir / "recent.txt";
  bench.reset();
  bench = std::make_unique<Workbench>(*renderer, options);
  ScriptPlayer player(*bench, *renderer, {out, 60.0, "s.json"});
  const auto [where, message] = script_failure(player, R"([{"save": "b.json"}])");
  EXPECT_EQ(where, "/0/save");
  EXPECT_EQ(message, "the recent list " + (dir / "recent.txt").string() + " is outside --out " +
                         out.string());
  EXPECT_FALSE(std::filesystem::exists(dir / "recent.txt"));
  EXPECT_FALSE(std::filesystem::exists(out / "b.json"));
  EXPECT_TRUE(player.written().empty());
  std::filesystem::remove_all(dir);
}

// No frame waits for an iteration: with one iteration taking long (many particles, dopri5), many
// frames are drawn while the iteration count stays the same.
TEST_F(WorkbenchFixture, ARunningOptimisationIsShownTenTimesASecondAndAWaitShowsItsEnd) {
  const auto out = testing::scratch_dir("live");
  Session session = load_session(testing::source_dir() / "sessions" / "paper.json");
  session.optimizer.iterations = 1'000'000;
  session.optimizer.pso.threads = 1;
  bench->open(session, {});
  frames(1);
  ScriptPlayer player(*bench, *renderer, {out, 600.0, "live.json"});
  player.run(parse_script(
      R"([{"click": "Optimise"}, {"wait_iterations": 40}, {"save": "mid.json"}])", "live.json"));
  // What the wait waited for is what the workbench shows and saves, though the run goes on.
  const Session mid = load_session(out / "mid.json");
  ASSERT_TRUE(mid.result.has_value());
  EXPECT_GE(mid.result->iterations, 40);
  EXPECT_TRUE(bench->runner().snapshot()->running);

  // Frames back to back: the shown iteration changes at most once per kLiveInterval (100 ms),
  // and it does change while the run goes on.
  const auto start = std::chrono::steady_clock::now();
  int changes = 0;
  int shown = bench->session_with_run().result->iterations;
  double elapsed = 0.0;
  while (elapsed < 0.5) {
    bench->frame();
    bench->end_frame();
    const int now = bench->session_with_run().result->iterations;
    if (now != shown) ++changes;
    shown = now;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  EXPECT_GE(changes, 1);
  EXPECT_LE(changes, static_cast<int>(elapsed / 0.1) + 1);
  RunCommand stop;
  stop.kind = RunCommandKind::kStop;
  bench->runner().send(stop);
  EXPECT_TRUE(bench->runner().wait_idle(60.0));
  frames(1);
  // Stopped: the end is taken up at once.
  EXPECT_EQ(bench->session_with_run().result->iterations, bench->runner().snapshot()->iteration());
  std::filesystem::remove_all(out);
}

TEST_F(WorkbenchFixture, FramesKeepComingWhileAnIterationRuns) {
  // One iteration of 200 particles under dopri5 at rtol 1e-12 lasts ~40 frames in a release build
  // and about as many under the sanitizers, which slow frames and iterations alike; every
  // iteration started must end before the test does, so it is kept that short.
  Session slow;
  slow.optimizer.pso.particles = 200;
  slow.optimizer.pso.threads = 1;
  slow.problem.integrator = Integrator::kDopri5;
  slow.problem.dopri5.rtol = 1e-12;
  slow.problem.dopri5.atol = 1e-14;
  bench->open(slow, {});
  frames(1);
  RunCommand optimise;
  optimise.kind = RunCommandKind::kOptimise;
  optimise.iterations = 3;
  bench->runner().send(optimise);
  int frames_during_one_iteration = 0;
  int best_streak = 0;
  int last_iteration = -1;
  for (int i = 0; i < 20000 && best_streak < 5; ++i) {
    bench->frame();
    bench->end_frame();
    const auto run = bench->runner().snapshot();
    if (!run->running) {
      frames_during_one_iteration = 0;
      continue;
    }
    if (run->iteration() == last_iteration) {
      best_streak = std::max(best_streak, ++frames_during_one_iteration);
    } else {
      last_iteration = run->iteration();
      frames_during_one_iteration = 0;
    }
  }
  EXPECT_GE(best_streak, 5) << "frames were drawn only between iterations";
  RunCommand stop;
  stop.kind = RunCommandKind::kStop;
  bench->runner().send(stop);
  EXPECT_TRUE(bench->runner().wait_idle(300.0));
}

}  // namespace
}  // namespace felis::workbench
