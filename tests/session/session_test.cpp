// Session format: round trips (bit-exact doubles, 64-bit seeds, the swarm), every bad-input class
// with its JSON path, atomic saving, the presets and the paper replay of MODEL.md.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "felis/pso.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "png_files.hpp"

namespace felis {
namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::filesystem::path preset(const std::string& name) {
  return std::filesystem::path(FELIS_SESSIONS_DIR) / name;
}

Json preset_json(const std::string& name) {
  return Json::parse(read_text(preset(name)));
}

std::uint64_t bits(double v) {
  std::uint64_t out = 0;
  std::memcpy(&out, &v, sizeof out);
  return out;
}

// A session with a short PSO run stored in it, as `felis optimize` writes it.
Session optimized_session(int iterations) {
  Session session = load_session(preset("paper.json"));
  session.optimizer.pso.threads = 1;
  const FlipProblem problem = make_problem(session);
  const Pso pso = make_pso(session);
  Swarm swarm = pso.initialize(problem);
  pso.run(problem, swarm, iterations);
  const Evaluation best = problem.evaluate(swarm.global_best);
  set_decision_vector(session, swarm.global_best);
  RunResult result;
  result.cost = best.cost;
  result.energy = best.energy;
  result.terminal_error = best.terminal_error;
  result.final_state = best.final_state;
  result.history = swarm.history;
  result.iterations = swarm.iteration;
  result.evaluations = swarm.evaluations;
  result.seconds = 0.125;
  result.swarm = swarm;
  session.result = result;
  return session;
}

// Parses `doc` and expects a SessionError at `path` whose message contains `fragment`.
void expect_text_error(const std::string& text, const std::string& path,
                       const std::string& fragment) {
  try {
    parse_session(text, "test.json");
    ADD_FAILURE() << "no error; expected " << path << ": ..." << fragment;
  } catch (const SessionError& e) {
    EXPECT_EQ(e.path(), path) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("test.json: ", 0), 0u) << e.what();
  }
}

void expect_error(const Json& doc, const std::string& path, const std::string& fragment) {
  expect_text_error(doc.dump(), path, fragment);
}

TEST(SessionRoundTrip, DumpParseDumpIsIdentical) {
  for (const std::string name :
       {"paper.json", "paper-table-target.json", "paper-replay.json", "fourier.json"}) {
    const Session session = load_session(preset(name));
    const std::string first = dump_session(session);
    const std::string second = dump_session(parse_session(first, name));
    EXPECT_EQ(first, second) << name;
  }
  const Session optimized = optimized_session(5);
  const std::string first = dump_session(optimized);
  EXPECT_EQ(first, dump_session(parse_session(first, "optimized")));
}

TEST(SessionRoundTrip, DoublesKeepEveryBit) {
  Session session;
  session.controls.zero_ends = false;
  std::mt19937_64 random(12345);
  std::vector<double> written;
  for (auto& values : session.controls.coefficients) {
    for (double& v : values) {
      // Random bit patterns: every exponent, subnormals and signed zeros included.
      do {
        const std::uint64_t pattern = random();
        std::memcpy(&v, &pattern, sizeof v);
      } while (!std::isfinite(v));
      written.push_back(v);
    }
  }
  session.controls.coefficients[0][0] = -0.0;
  written[0] = -0.0;
  session.problem.penalty = 0.1 + 0.2;  // not the shortest decimal of anything simple
  session.optimizer.pso.inertia = std::nextafter(0.729, 1.0);
  const Session back = parse_session(dump_session(session), "bits");
  std::size_t i = 0;
  for (const auto& values : back.controls.coefficients) {
    for (double v : values) EXPECT_EQ(bits(v), bits(written[i++]));
  }
  EXPECT_EQ(bits(back.problem.penalty), bits(0.1 + 0.2));
  EXPECT_EQ(bits(back.optimizer.pso.inertia), bits(std::nextafter(0.729, 1.0)));
}

TEST(SessionRoundTrip, SixtyFourBitSeedSurvives) {
  for (const std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{9007199254740993ULL},
                                   std::uint64_t{18446744073709551615ULL}}) {
    Session session;
    session.optimizer.pso.seed = seed;
    EXPECT_EQ(parse_session(dump_session(session), "seed").optimizer.pso.seed, seed);
  }
}

TEST(SessionRoundTrip, SwarmIsPreservedAndContinuesExactly) {
  const Session session = optimized_session(7);
  const Session back = parse_session(dump_session(session), "swarm");
  ASSERT_TRUE(back.result && back.result->swarm);
  EXPECT_TRUE(*back.result->swarm == *session.result->swarm);
  EXPECT_EQ(back.result->history, session.result->history);
  EXPECT_EQ(bits(back.result->cost), bits(session.result->cost));
  EXPECT_EQ(back.result->terminal_error, session.result->terminal_error);
  EXPECT_EQ(back.result->seconds, 0.125);
  EXPECT_EQ(back.controls.coefficients, session.controls.coefficients);

  // Continuing the restored swarm equals continuing the original one.
  const FlipProblem problem = make_problem(back);
  const Pso pso = make_pso(back);
  Swarm original = *session.result->swarm;
  Swarm restored = *back.result->swarm;
  pso.run(problem, original, 5);
  pso.run(problem, restored, 5);
  EXPECT_TRUE(original == restored);
}

// The "ui" object is the viewers' own: kept verbatim, key order too. The polish settings are
// parameters: the keys given are kept, the others written with their defaults.
TEST(SessionRoundTrip, TheUiObjectIsKeptVerbatimAndPolishSettingsInFull) {
  Json doc = preset_json("paper.json");
  doc["ui"] = Json::parse(R"({"camera": {"yaw": 0.25, "zoom": 3}, "panels": ["plots", "swarm"]})");
  doc["optimizer"]["polish"] = Json::parse(R"({"algorithm": "slsqp", "max_evaluations": 200})");
  const Session session = parse_session(doc.dump(), "free");
  const Json back = Json::parse(dump_session(session));
  EXPECT_EQ(back["ui"], doc["ui"]);
  EXPECT_EQ(back["ui"].dump(), doc["ui"].dump());  // key order too
  EXPECT_EQ(back["optimizer"]["polish"]["algorithm"], "slsqp");
  EXPECT_EQ(back["optimizer"]["polish"]["max_evaluations"], 200);
  EXPECT_EQ(back["optimizer"]["polish"]["max_rounds"], PolishSettings{}.max_rounds);
  EXPECT_EQ(parse_session(back.dump(), "again").optimizer.polish, session.optimizer.polish);
}

TEST(SessionRoundTrip, AngleStringsReadAsNumbersAndAreWrittenAsNumbers) {
  const Session session = load_session(preset("paper.json"));
  EXPECT_EQ(session.problem.initial, paper_initial_state());
  EXPECT_EQ(session.problem.target, paper_target_state());
  const Json back = Json::parse(dump_session(session));
  EXPECT_TRUE(back["problem"]["x0"][0].is_number_float());
  EXPECT_TRUE(back["problem"]["xf"][4].is_number_float());
}

TEST(Angles, ParseExpressions) {
  EXPECT_EQ(parse_angle("7pi/12"), 7.0 * kPi / 12.0);
  EXPECT_EQ(parse_angle("-2pi"), -2.0 * kPi);
  EXPECT_EQ(parse_angle("pi"), kPi);
  EXPECT_EQ(parse_angle("5*pi/6"), 5.0 * kPi / 6.0);
  EXPECT_EQ(parse_angle("-pi/2"), -kPi / 2.0);
  EXPECT_EQ(parse_angle("0.5\xCF\x80"), 0.5 * kPi);
  EXPECT_EQ(parse_angle(" 1.25 "), 1.25);
  EXPECT_EQ(parse_angle("+pi/4"), kPi / 4.0);
  for (const char* bad : {"", "pi/", "7pi12", "*pi", "2*", "pi pi", "2pi/0", "nan", "inf", "--pi",
                          "pie", "1/2/3", "2 pi", "1e999"}) {
    EXPECT_FALSE(parse_angle(bad).has_value()) << bad;
  }
}

TEST(SessionErrors, InvalidJsonReportsLineAndColumn) {
  expect_text_error("{\n  \"format\": \"felis-session\",\n  \"version\": 1,\n  oops\n}", "",
                    "line 4, column 3");
  expect_text_error("{\"format\": \"felis-session\", \"version\": 1", "", "line 1, column 41");
  expect_text_error("[1, 2]", "", "expected a JSON object");
}

TEST(SessionErrors, DuplicateKeysAreNamed) {
  expect_text_error(R"({"format": "felis-session", "version": 1, "version": 1})", "/version",
                    "duplicate key \"version\"");
  expect_text_error(
      R"({"format": "felis-session", "version": 1, "problem": {"x0": [1, 0, 0, 0, 0, 0, 0, 0, 0],)"
      R"( "T": 2.5, "dopri5": {"rtol": 1e-9, "rtol": 1e-8}}})",
      "/problem/dopri5/rtol", "duplicate key");
  expect_text_error(
      R"({"format": "felis-session", "version": 1, "ui": {"views": [{"a": 1}, {"b": 2, "b": 3}]}})",
      "/ui/views/1/b", "duplicate key \"b\"");
  // The same key in different objects is fine.
  EXPECT_NO_THROW(parse_session(
      R"({"format": "felis-session", "version": 1, "ui": {"a": {"k": 1}, "b": {"k": 2}}})", "ok"));
}

TEST(SessionErrors, FormatAndVersion) {
  Json doc = preset_json("paper.json");
  doc.erase("format");
  expect_error(doc, "/format", "missing");
  doc = preset_json("paper.json");
  doc["format"] = "felis-sesion";
  expect_error(doc, "/format", "expected \"felis-session\"");
  doc = preset_json("paper.json");
  doc["version"] = 2;
  expect_error(doc, "/version", "newer than this felis understands");
  doc["version"] = 0;
  expect_error(doc, "/version", ">= 1");
  doc["version"] = "1";
  expect_error(doc, "/version", "expected an integer");
}

TEST(SessionErrors, UnknownKeysNameTheNearestKnownOne) {
  Json doc = preset_json("paper.json");
  doc["problem"]["penalti"] = 3;
  expect_error(doc, "/problem/penalti", "did you mean \"penalty\"");
  doc = preset_json("paper.json");
  doc["modle"] = Json::object();
  expect_error(doc, "/modle", "did you mean \"model\"");
  doc = preset_json("paper.json");
  doc["optimizer"]["pso"]["inertia_weight"] = 0.7;
  expect_error(doc, "/optimizer/pso/inertia_weight", "unknown key");
  doc = preset_json("paper.json");
  doc["zzzzzzzzzzzz"] = 1;
  expect_error(doc, "/zzzzzzzzzzzz", "known here: ");
}

TEST(SessionErrors, WrongTypes) {
  Json doc = preset_json("paper.json");
  doc["problem"]["T"] = "2.5";
  expect_error(doc, "/problem/T", "expected a number in (0, 1000]");
  doc = preset_json("paper.json");
  doc["optimizer"]["pso"]["particles"] = 20.5;
  expect_error(doc, "/optimizer/pso/particles", "expected an integer");
  doc = preset_json("paper.json");
  doc["controls"]["zero_ends"] = 1;
  expect_error(doc, "/controls/zero_ends", "true or false");
  doc = preset_json("paper.json");
  doc["optimizer"]["pso"]["seed"] = -1;
  expect_error(doc, "/optimizer/pso/seed", "2^64");
  doc = preset_json("paper.json");
  doc["problem"] = 3;
  expect_error(doc, "/problem", "expected an object");
  doc = preset_json("paper.json");
  doc["optimizer"]["method"] = "annealing";
  expect_error(doc, "/optimizer/method", "one of: \"pso\"");
  doc = preset_json("paper.json");
  doc["problem"]["integrator"] = "euler";
  expect_error(doc, "/problem/integrator", "\"rk4\", \"dopri5\"");
  doc = preset_json("paper.json");
  doc["description"] = 5;
  expect_error(doc, "/description", "expected a string");
  doc = preset_json("paper.json");
  doc["optimizer"]["pso"]["max_velocity"] = "fast";
  expect_error(doc, "/optimizer/pso/max_velocity", "or null (off)");
}

TEST(SessionErrors, WrongArrayLengths) {
  Json doc = preset_json("paper.json");
  doc["problem"]["x0"].erase(8);
  expect_error(doc, "/problem/x0", "expected an array of 9 numbers, got 8");
  doc = preset_json("paper.json");
  doc["problem"]["xf"] = 3;
  expect_error(doc, "/problem/xf", "expected an array of 9 numbers");
  doc = preset_json("paper.json");
  doc["controls"]["knots"][1].push_back(0);
  expect_error(doc, "/controls/knots/1", "expected 6 numbers (N + 1 knot values for N = 5), got 7");
  doc = preset_json("paper.json");
  doc["controls"]["knots"].erase(2);
  expect_error(doc, "/controls/knots", "expected an array of 3 arrays");
  doc = preset_json("fourier.json");
  doc["controls"]["coefficients"][0].erase(0);
  expect_error(doc, "/controls/coefficients/0", "2K + 1 coefficients for K = 2");
}

TEST(SessionErrors, NonFiniteNumbers) {
  std::string text = preset_json("paper.json").dump();
  const std::string key = "\"penalty\":194.85";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "\"penalty\":1e999");
  expect_text_error(text, "/problem/penalty", "expected a finite number");
  Json doc = preset_json("paper.json");
  std::string knots = doc.dump();
  const std::string first_knot = "[0,0,0,0,0,0]";
  knots.replace(knots.find(first_knot), first_knot.size(), "[0,-1e400,0,0,0,0]");
  expect_text_error(knots, "/controls/knots/0/1", "expected a finite number");
}

TEST(SessionErrors, OutOfRangeValues) {
  struct Case {
    const char* pointer;
    Json value;
    const char* path;
    const char* fragment;
  };
  const std::vector<Case> cases = {
      {"/problem/T", 0.0, "/problem/T", "(0, 1000]"},
      {"/problem/T", -2.5, "/problem/T", "(0, 1000]"},
      {"/problem/dt", 0.0, "/problem/dt", "(0, 10]"},
      {"/problem/T", 2.52, "/problem/dt", "T/dt is an integer"},
      {"/controls/intervals", 1, "/controls/intervals", "an integer in [2, 1000]"},
      {"/optimizer/pso/particles", 0, "/optimizer/pso/particles", "an integer in [1, 100000]"},
      {"/problem/penalty", -1.0, "/problem/penalty", "a number in [0, 1000000]"},
      {"/problem/penalty", 1e308, "/problem/penalty", "a number in [0, 1000000]"},
      {"/problem/x0/0", 4.0, "/problem/x0/0", "expected a number in (0, π)"},
      {"/problem/x0/0", "pi", "/problem/x0/0", "expected a number in (0, π)"},
      {"/problem/x0/5", 1.6, "/problem/x0/5", "(-π/2, π/2)"},
      {"/problem/x0/0", "7pi/", "/problem/x0/0", "or an angle such as"},
      {"/model/nu", 0.0, "/model/nu", "(0, 1000]"},
      {"/optimizer/iterations", -1, "/optimizer/iterations", "[0, 1000000]"},
      {"/optimizer/pso/init_low", 9.0, "/optimizer/pso/init_high", "> init_low"},
      {"/optimizer/pso/bound_low", -3.0, "/optimizer/pso/bound_high", "both numbers"},
      {"/problem/dopri5/rtol", 0.0, "/problem/dopri5/rtol", "(0, 1)"},
  };
  for (const Case& c : cases) {
    Json doc = preset_json("paper.json");
    doc[Json::json_pointer(c.pointer)] = c.value;
    SCOPED_TRACE(c.pointer);
    expect_error(doc, c.path, c.fragment);
  }
}

TEST(SessionErrors, ControlsMustFitTheBasis) {
  Json doc = preset_json("paper.json");
  doc["controls"]["knots"][0][5] = 0.5;
  expect_error(doc, "/controls/knots/0/5", "zero_ends fixes the first and last knot values");
  doc = preset_json("paper.json");
  doc["controls"]["coefficients"] = Json::array();
  expect_error(doc, "/controls/coefficients", "a spline basis stores \"knots\"");
  doc = preset_json("fourier.json");
  doc["controls"]["knots"] = Json::array();
  expect_error(doc, "/controls/knots", "a Fourier basis stores \"coefficients\"");
}

TEST(SessionErrors, ResultMustFitTheSession) {
  const Json good = Json::parse(dump_session(optimized_session(2)));
  Json doc = good;
  doc["controls"]["intervals"] = 6;
  doc["controls"]["knots"] = Json::parse("[[0,0,0,0,0,0,0],[0,0,0,0,0,0,0],[0,0,0,0,0,0,0]]");
  expect_error(doc, "/result/swarm/positions/0", "expected 15 values");
  doc = good;
  doc["optimizer"]["pso"]["particles"] = 10;
  expect_error(doc, "/result/swarm/positions", "expected 10 particles");
  doc = good;
  doc["optimizer"]["pso"]["seed"] = 2;
  expect_error(doc, "/result/swarm/seed", "optimizer.pso.seed");
  doc = good;
  doc["result"]["Jay"] = 1;
  expect_error(doc, "/result/Jay", "did you mean \"J\"");
  doc = good;
  doc["result"].erase("xT");
  expect_error(doc, "/result/xT", "missing");
  doc = good;
  doc["result"]["swarm"]["velocities"][3].erase(0);
  expect_error(doc, "/result/swarm/velocities/3", "expected an array of 12 numbers");
  doc = good;
  doc["result"]["swarm"]["history"].erase(0);
  expect_error(doc, "/result/swarm/history", "one per iteration");
}

// Sessions written before the limits of round two (same format version) still load: a dopri5 step
// limit or an iteration count above today's limit becomes the limit, and a stored swarm past
// 1,000,000 iterations loads as it is; an edit beyond the limits is refused.
TEST(SessionCompatibility, SessionsFromBeforeTheRunLimitsStillLoad) {
  Json doc = Json::parse(dump_session(optimized_session(2)));
  doc["optimizer"]["iterations"] = 5000000;
  doc["problem"]["dopri5"]["max_steps"] = 1000000000;
  const Session relaxed = parse_session(doc.dump(), "old.json");
  EXPECT_EQ(relaxed.optimizer.iterations, kMaxIterations);
  EXPECT_EQ(relaxed.problem.dopri5.max_steps, kMaxDopri5Steps);
  Session edited = relaxed;
  EXPECT_THROW(apply_setting(edited, "optimizer.iterations=1000001"), SessionError);
  EXPECT_THROW(apply_setting(edited, "problem.dopri5.max_steps=1000001"), SessionError);
  // Values that were never valid are still named.
  doc["optimizer"]["iterations"] = -5;
  expect_error(doc, "/optimizer/iterations", "expected an integer in [0, 1000000]");
  doc["optimizer"]["iterations"] = 500;

  Json swarm_doc = doc;
  const double best = swarm_doc["result"]["swarm"]["history"].back().get<double>();
  swarm_doc["result"]["swarm"]["iteration"] = kMaxIterations + 5;
  swarm_doc["result"]["swarm"]["history"] = std::vector<double>(kMaxIterations + 6, best);
  const Session long_run = parse_session(swarm_doc.dump(), "old.json");
  ASSERT_TRUE(long_run.result && long_run.result->swarm);
  EXPECT_EQ(long_run.result->swarm->iteration, kMaxIterations + 5);
}

TEST(SessionFiles, LoadReportsMissingFiles) {
  try {
    load_session("/nonexistent/felis/session.json");
    ADD_FAILURE();
  } catch (const SessionError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/felis/session.json: cannot read"),
              std::string::npos)
        << e.what();
  }
}

class AtomicSave : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "felis-save-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    folder_ = pattern;
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(folder_)) {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  std::filesystem::path folder_;
};

TEST_F(AtomicSave, WritesAndReplaces) {
  const std::filesystem::path path = folder_ / "s.json";
  Session session;
  save_session_atomic(session, path);
  EXPECT_EQ(read_text(path), dump_session(session));
  session.problem.penalty = 12.5;
  save_session_atomic(session, path);
  EXPECT_EQ(load_session(path).problem.penalty, 12.5);
  EXPECT_EQ(entries(), std::vector<std::string>{"s.json"});  // no temporary file left
}

TEST_F(AtomicSave, FailureLeavesEverythingAsItWas) {
  // The target is a non-empty directory: rename cannot replace it.
  const std::filesystem::path blocked = folder_ / "blocked.json";
  std::filesystem::create_directory(blocked);
  { std::ofstream(blocked / "keep") << "keep"; }
  EXPECT_THROW(save_session_atomic(Session{}, blocked), SessionError);
  EXPECT_TRUE(std::filesystem::is_directory(blocked));
  EXPECT_EQ(read_text(blocked / "keep"), "keep");
  // The folder does not exist.
  EXPECT_THROW(save_session_atomic(Session{}, folder_ / "missing" / "s.json"), SessionError);
  EXPECT_EQ(entries(), std::vector<std::string>{"blocked.json"});
}

TEST_F(AtomicSave, NeverWritesASessionTooLargeToLoad) {
  // A session that loads can dump larger than the 64 MiB a read allows (a control character is
  // written as \u0001, a dense ui array gains ", " per value): optimised in place, a 64 MiB
  // session with a ui block was written as 96 MiB that no command could load again.
  const std::filesystem::path path = folder_ / "s.json";
  save_session_atomic(Session{}, path);
  const std::string before = read_text(path);
  Session session;
  session.description.assign(12u << 20, '\x01');  // 12 MiB, 72 MiB once escaped
  try {
    save_session_atomic(session, path);
    EXPECT_NO_THROW(load_session(path)) << "a save wrote what no load reads";
  } catch (const SessionError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 64 MiB"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_text(path), before);
  EXPECT_EQ(entries(), std::vector<std::string>{"s.json"});
}

// Issue 12: a PNG carrying a session is that session, wherever a session file is read (the
// fixture's temporary folder is AtomicSave's).
using SessionPng = AtomicSave;

TEST_F(SessionPng, APngCarryingASessionLoadsAsThatSession) {
  const Session stored = optimized_session(3);  // with a swarm, so every part is compared
  const std::string json = dump_session(stored);
  // Told by the content: a PNG named .json is a PNG, a JSON named .png is JSON.
  const std::filesystem::path png = folder_ / "picture.json";
  const std::filesystem::path json_named_png = folder_ / "session.png";
  { std::ofstream(png, std::ios::binary) << test::png_with_session(json); }
  { std::ofstream(json_named_png, std::ios::binary) << json; }
  EXPECT_EQ(dump_session(load_session(png)), json);
  EXPECT_EQ(dump_session(load_session(json_named_png)), json);
  EXPECT_EQ(session_text(read_text(png), "picture.json"), json);
  EXPECT_EQ(session_text(json, "s.json"), json);  // a JSON file's text is itself
}

TEST_F(SessionPng, ItsSessionHasTheSameErrorsAsAJsonFile) {
  Json doc = preset_json("paper.json");
  doc["model"]["I1"] = "heavy";
  for (const std::string& text : {doc.dump(2), std::string("{\"format\": \"felis-session\",,}")}) {
    { std::ofstream(folder_ / "bad.png", std::ios::binary) << test::png_with_session(text); }
    { std::ofstream(folder_ / "bad.json", std::ios::binary) << text; }
    std::string from_json;
    std::string from_png;
    try {
      load_session(folder_ / "bad.json");
    } catch (const SessionError& e) {
      from_json = e.message();
      EXPECT_EQ(e.source(), (folder_ / "bad.json").string());
    }
    try {
      load_session(folder_ / "bad.png");
    } catch (const SessionError& e) {
      from_png = std::string(e.path()) + " " + e.message();
      from_json = std::string(e.path()) + " " + from_json;
      EXPECT_EQ(e.source(), (folder_ / "bad.png").string());
    }
    EXPECT_FALSE(from_png.empty());
    EXPECT_EQ(from_png, from_json);
  }
  // A PNG with no session says so, naming the file.
  { std::ofstream(folder_ / "plain.png", std::ios::binary) << test::tiny_png(); }
  try {
    load_session(folder_ / "plain.png");
    ADD_FAILURE() << "a PNG without a session loaded";
  } catch (const SessionError& e) {
    EXPECT_EQ(std::string(e.what()),
              (folder_ / "plain.png").string() +
                  ": this PNG carries no Felis session (felis render, the workbench's snapshots "
                  "and study plots write one, in an iTXt chunk \"felis-session\")");
  }
}

TEST_F(SessionPng, NoSessionIsSavedOverAPng) {
  // The workbench opens a PNG as a session like any file; its Save must not turn the picture
  // into JSON.
  const std::filesystem::path png = folder_ / "picture.png";
  const std::string picture = test::png_with_session(dump_session(Session{}));
  { std::ofstream(png, std::ios::binary) << picture; }
  try {
    save_session_atomic(Session{}, png);
    ADD_FAILURE() << "a session was written over a PNG";
  } catch (const SessionError& e) {
    EXPECT_EQ(std::string(e.what()), png.string() +
                                         ": cannot write: is a PNG picture, and a session is "
                                         "written as JSON: write it to another file (NAME.json)");
  }
  EXPECT_THROW(check_session_output(png), SessionError);
  EXPECT_EQ(read_text(png), picture);
  EXPECT_EQ(entries(), std::vector<std::string>{"picture.png"});
  // A .png that holds JSON (a session saved under that name) is a session file.
  EXPECT_NO_THROW(save_session_atomic(Session{}, folder_ / "session.png"));
  EXPECT_NO_THROW(save_session_atomic(Session{}, folder_ / "session.png"));
}

TEST(Presets, AllValidateAndDescribeThemselves) {
  for (const std::string name :
       {"paper.json", "paper-table-target.json", "paper-replay.json", "fourier.json"}) {
    const Session session = load_session(preset(name));
    EXPECT_FALSE(session.description.empty()) << name;
    EXPECT_FALSE(session.result.has_value()) << name;
    EXPECT_NO_THROW(make_problem(session)) << name;
  }
  const Session paper = load_session(preset("paper.json"));
  EXPECT_TRUE(is_table_one(paper));
  EXPECT_EQ(paper.problem.target, paper_target_state());
  EXPECT_EQ(paper.optimizer.iterations, 500);
  EXPECT_EQ(paper.optimizer.pso.particles, 20);
  EXPECT_EQ(make_problem(paper).dimension(), 12);
  const Session printed = load_session(preset("paper-table-target.json"));
  EXPECT_TRUE(is_table_one(printed));
  EXPECT_EQ(printed.problem.target, paper_printed_target_state());
  const Session fourier = load_session(preset("fourier.json"));
  EXPECT_FALSE(is_table_one(fourier));
  EXPECT_EQ(fourier.problem.duration, 5.0);
  EXPECT_EQ(make_problem(fourier).dimension(), 15);
  EXPECT_EQ(load_session(preset("paper-replay.json")).optimizer.iterations, 0);
}

TEST(Presets, PaperReplayReproducesModelFigures) {
  const Session session = load_session(preset("paper-replay.json"));
  EXPECT_EQ(session.controls.coefficients[0],
            (std::vector<double>{0, 1.8478, 2.0056, 6.3784, 2.2741, 0}));
  const FlipProblem problem = make_problem(session);
  const Evaluation e = problem.evaluate(decision_vector(session));
  ASSERT_TRUE(e.feasible());
  EXPECT_NEAR(e.energy, 34.672, 5e-4);
  EXPECT_NEAR(e.cost, 1847.30, 5e-3);
  const std::array<double, kStateDim> expected = {2.441, -7.497, -5.544, -0.033, 3.038,
                                                  0.069, 1.002,  -2.211, -1.159};
  for (int i = 0; i < kStateDim; ++i) EXPECT_NEAR(e.final_state[i], expected[i], 1e-3) << i;
}

TEST(DecisionVector, DropsFixedEndsAndRoundTrips) {
  Session session = load_session(preset("paper-replay.json"));
  const Eigen::VectorXd decision = decision_vector(session);
  ASSERT_EQ(decision.size(), 12);
  EXPECT_EQ(decision[0], 1.8478);
  EXPECT_EQ(decision[4], -2.0944);
  EXPECT_EQ(decision[11], 1.1113);
  Session copy = session;
  set_decision_vector(copy, decision * 2.0);
  EXPECT_EQ(copy.controls.coefficients[2],
            (std::vector<double>{0, -4.7062, -0.824, 4.7132, 2.2226, 0}));
  EXPECT_THROW(set_decision_vector(copy, Eigen::VectorXd::Zero(11)), SessionError);
  // The same vector drives the engine's basis: u(t_k) are the knot values.
  const auto basis = make_basis(session);
  const Input u = basis->evaluate(decision, 2.5 * 3 / 5);
  EXPECT_NEAR(u[0], 6.3784, 1e-12);
  EXPECT_NEAR(u[1], -1.0456, 1e-12);
  EXPECT_NEAR(u[2], 2.3566, 1e-12);
}

}  // namespace
}  // namespace felis
