// The felis command line, run as a user would: exit codes (0 ok, 2 bad input), messages that name
// what and where, nothing written on error, resuming equals an uninterrupted run, JSON summaries.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "felis/io/files.hpp"
#include "felis/io/png_text.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string preset(const std::string& name) {
  return (fs::path(FELIS_SESSIONS_DIR) / name).string();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "felis-cli-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `felis ARGS` (ARGS are shell words, paths inside quoted by the caller when needed).
  Outcome felis(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt";
    const fs::path err = dir_ / "stderr.txt";
    const std::string command = std::string("'") + FELIS_BINARY + "' " + args + " >'" +
                                out.string() + "' 2>'" + err.string() + "' </dev/null";
    const int status = std::system(command.c_str());
    Outcome run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = read_text(out);
    run.err = read_text(err);
    fs::remove(out);
    fs::remove(err);
    return run;
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // A copy of a preset with one JSON change, written into the test folder.
  std::string variant(const std::string& name, const std::function<void(json&)>& change) const {
    json doc = json::parse(read_text(preset("paper.json")));
    change(doc);
    write_text(dir_ / name, doc.dump(2));
    return path(name);
  }

  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;
};

TEST_F(Cli, HelpAndVersion) {
  Outcome run = felis("--version");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_EQ(run.out.rfind("felis ", 0), 0u) << run.out;
  run = felis("--help");
  EXPECT_EQ(run.exit_code, 0);
  for (const char* command : {"optimize", "simulate", "validate"}) {
    EXPECT_NE(run.out.find(command), std::string::npos) << command;
  }
  run = felis("optimize --help");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("--restart"), std::string::npos);
  EXPECT_NE(run.out.find("--set"), std::string::npos);
}

TEST_F(Cli, BadCommandLinesExitTwo) {
  for (const char* args :
       {"", "frobnicate", "optimize", "optimize --bogus x.json", "optimize --iterations -3 x.json",
        "simulate --integrator euler x.json", "optimize --threads many x.json"}) {
    const Outcome run = felis(args);
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.err;
    EXPECT_FALSE(run.err.empty()) << args;
  }
}

TEST_F(Cli, PresetsValidate) {
  for (const char* name :
       {"paper.json", "paper-table-target.json", "paper-replay.json", "fourier.json"}) {
    const Outcome run = felis("validate '" + preset(name) + "'");
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.out.rfind("ok: ", 0), 0u) << run.out;
  }
}

// Every bad-input class: exit 2, one message naming the file and the JSON path, and nothing
// written: the output file absent, the input untouched byte for byte.
TEST_F(Cli, BadSessionsExitTwoAndWriteNothing) {
  struct Case {
    std::string name;
    std::function<void(json&)> change;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {"unknown-key", [](json& d) { d["problem"]["penalti"] = 1; },
       "/problem/penalti: unknown key \"penalti\" (did you mean \"penalty\"?)"},
      {"wrong-type", [](json& d) { d["problem"]["dt"] = "fast"; },
       "/problem/dt: expected a number"},
      {"length", [](json& d) { d["problem"]["xf"].erase(0); },
       "/problem/xf: expected an array of 9 numbers, got 8"},
      {"T", [](json& d) { d["problem"]["T"] = 0; }, "/problem/T: expected a number in (0, 1000]"},
      {"dt", [](json& d) { d["problem"]["dt"] = -0.05; },
       "/problem/dt: expected a number in (0, 10]"},
      {"ratio", [](json& d) { d["problem"]["dt"] = 0.07; },
       "/problem/dt: T = 2.5 s is not a whole"},
      {"N", [](json& d) { d["controls"]["intervals"] = 1; },
       "/controls/intervals: expected an integer in [2, 1000]"},
      {"particles", [](json& d) { d["optimizer"]["pso"]["particles"] = 0; },
       "/optimizer/pso/particles"},
      {"tau", [](json& d) { d["problem"]["penalty"] = -1; },
       "/problem/penalty: expected a number in [0, 1000000]"},
      {"x0", [](json& d) { d["problem"]["x0"][3] = "pi/"; },
       "/problem/x0/3: expected a number in [-32π, 32π] (or an angle"},
      {"bend", [](json& d) { d["problem"]["x0"][0] = 3.5; },
       "/problem/x0/0: expected a number in (0, π)"},
      {"version", [](json& d) { d["version"] = 7; }, "/version: version 7 is newer"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string input = variant(c.name + ".json", c.change);
    const std::string before = read_text(input);
    const std::string output = path(c.name + "-out.json");
    for (const std::string command : {"optimize", "simulate", "validate"}) {
      std::string args = command + " '" + input + "'";
      if (command == "optimize") args += " -o '" + output + "'";
      if (command == "simulate") args += " --csv '" + path("t.csv") + "'";
      const Outcome run = felis(args);
      EXPECT_EQ(run.exit_code, 2) << command << ": " << run.err;
      EXPECT_NE(run.err.find(input + ": "), std::string::npos) << run.err;
      EXPECT_NE(run.err.find(c.fragment), std::string::npos) << run.err;
      EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
      EXPECT_TRUE(run.out.empty()) << run.out;
    }
    EXPECT_FALSE(fs::exists(output));
    EXPECT_FALSE(fs::exists(path("t.csv")));
    EXPECT_EQ(read_text(input), before);
  }
  // Invalid JSON and a missing file.
  write_text(dir_ / "broken.json", "{\n  \"format\": \"felis-session\",\n  \"version\": 1,,\n}\n");
  Outcome run = felis("optimize '" + path("broken.json") + "' -o '" + path("o.json") + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("invalid JSON at line 3, column 16"), std::string::npos) << run.err;
  run = felis("simulate '" + path("absent.json") + "'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("absent.json: cannot read"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(path("o.json")));
}

TEST_F(Cli, BadSettingsExitTwoAndWriteNothing) {
  const std::string output = path("out.json");
  for (const char* seed : {"-1", "18446744073709551616", "abc"}) {
    const Outcome run =
        felis("optimize '" + preset("paper.json") + "' -o '" + output + "' --seed " + seed);
    EXPECT_EQ(run.exit_code, 2) << seed;
    EXPECT_NE(run.err.find("--seed: expected an integer in [0, 2^64 - 1]"), std::string::npos)
        << run.err;
    EXPECT_FALSE(fs::exists(output));
  }
  for (const std::string& setting :
       {std::string("problem.penalti=3"), std::string("problem.penalty=-3"),
        std::string("controls.intervals=x"), std::string("novalue")}) {
    const Outcome run =
        felis("optimize '" + preset("paper.json") + "' -o '" + output + "' --set " + setting);
    EXPECT_EQ(run.exit_code, 2) << setting;
    EXPECT_NE(run.err.find("--set "), std::string::npos) << run.err;
    EXPECT_FALSE(fs::exists(output));
  }
  const Outcome run =
      felis("optimize '" + preset("paper.json") + "' -o '" + output + "' --set problem.penalti=3");
  EXPECT_NE(run.err.find("did you mean \"problem.penalty\""), std::string::npos) << run.err;
}

// The polish's settings are rows of the parameter table: listed by `felis parameters`, set by
// --set (a run then uses them), and refused with the usual exit-2 message when out of range.
TEST_F(Cli, PolishSettingsAreParameters) {
  const Outcome listed = felis("parameters");
  ASSERT_EQ(listed.exit_code, 0);
  for (const char* key :
       {"algorithm", "max_evaluations", "max_rounds", "ftol_rel", "xtol_rel", "converged_rel",
        "memory", "constraint_tol", "candidates", "distinct_distance"}) {
    EXPECT_NE(listed.out.find(std::string("optimizer.polish.") + key + " = "), std::string::npos)
        << key;
  }
  const std::string output = path("polished.json");
  const Outcome run = felis("optimize '" + preset("paper.json") + "' -o '" + output +
                            "' --method pso+polish --iterations 20 --set "
                            "optimizer.polish.max_rounds=1 --set optimizer.polish.candidates=1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json saved = nlohmann::json::parse(read_text(output));
  EXPECT_EQ(saved["optimizer"]["polish"]["max_rounds"], 1);
  const nlohmann::json& runs = saved["result"]["polish"]["runs"];
  ASSERT_EQ(runs.size(), 1u);  // one candidate
  EXPECT_EQ(runs[0]["rounds"], 1);
  for (const std::string& setting : {std::string("optimizer.polish.max_rounds=0"),
                                     std::string("optimizer.polish.algorithm=newton"),
                                     std::string("optimizer.polish.constraint_tol=0"),
                                     std::string("optimizer.polish.max_round=3")}) {
    const std::string refused = path("refused.json");
    const Outcome bad =
        felis("optimize '" + preset("paper.json") + "' -o '" + refused + "' --set " + setting);
    EXPECT_EQ(bad.exit_code, 2) << setting;
    EXPECT_NE(bad.err.find("--set optimizer.polish."), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(refused));
  }
  const Outcome range = felis("optimize '" + preset("paper.json") + "' -o '" + path("r.json") +
                              "' --set optimizer.polish.max_rounds=0");
  EXPECT_NE(range.err.find("--set optimizer.polish.max_rounds: expected an integer in [1, 100000]"),
            std::string::npos)
      << range.err;
  const Outcome typo = felis("optimize '" + preset("paper.json") + "' -o '" + path("t.json") +
                             "' --set optimizer.polish.max_round=3");
  EXPECT_NE(typo.err.find("did you mean \"optimizer.polish.max_rounds\""), std::string::npos)
      << typo.err;
}

TEST_F(Cli, ResumingEqualsAnUninterruptedRun) {
  const std::string whole = path("whole.json");
  const std::string halves = path("halves.json");
  Outcome one =
      felis("optimize '" + preset("paper.json") + "' -o '" + whole + "' --json --iterations 500");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  Outcome first = felis("optimize '" + preset("paper.json") + "' -o '" + halves +
                        "' --iterations 250 --threads 1");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  Outcome second = felis("optimize '" + halves + "' --json --iterations 250 --threads 2");
  ASSERT_EQ(second.exit_code, 0) << second.err;

  json a = json::parse(one.out);
  json b = json::parse(second.out);
  EXPECT_EQ(a["iterations"], 500);
  EXPECT_EQ(a["evaluations"], 20 * 501);
  a.erase("seconds");
  b.erase("seconds");
  a.erase("output");
  b.erase("output");
  EXPECT_EQ(a, b);

  // The saved sessions agree too, swarm and controls included (wall times aside).
  json sa = json::parse(read_text(whole));
  json sb = json::parse(read_text(halves));
  sa["result"].erase("seconds");
  sb["result"].erase("seconds");
  EXPECT_EQ(sa, sb);
  EXPECT_EQ(sa["result"]["swarm"]["iteration"], 500);
  EXPECT_EQ(sa["result"]["history"].size(), 501u);
}

TEST_F(Cli, ZeroIterationsOnAStoredSwarmChangesNothingButTheClock) {
  const std::string session = path("s.json");
  ASSERT_EQ(felis("optimize '" + preset("paper.json") + "' -o '" + session + "' --iterations 7")
                .exit_code,
            0);
  json before = json::parse(read_text(session));
  ASSERT_EQ(felis("optimize '" + session + "' --iterations 0").exit_code, 0);
  json after = json::parse(read_text(session));
  before["result"].erase("seconds");
  after["result"].erase("seconds");
  EXPECT_EQ(before, after);
}

TEST_F(Cli, SimulateAppliesSettingsWithoutWriting) {
  const std::string before = read_text(preset("paper-replay.json"));
  const Outcome run = felis("simulate '" + preset("paper-replay.json") +
                            "' --json --set problem.penalty=0 --set 'problem.xf.4=pi/2'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json summary = json::parse(run.out);
  EXPECT_EQ(summary["J"], summary["energy"]);  // τ = 0: J is the energy alone
  EXPECT_NEAR(summary["xf"][4].get<double>(), 1.5707963267948966, 1e-15);
  EXPECT_EQ(read_text(preset("paper-replay.json")), before);
}

// Ctrl-C stops a run after the current iteration and saves a session that continues exactly.
TEST_F(Cli, InterruptSavesAResumableSession) {
  const std::string session = path("s.json");
  const std::string err = path("err.txt");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(fd, STDERR_FILENO);
    ::dup2(null, STDOUT_FILENO);
    ::execl(FELIS_BINARY, FELIS_BINARY, "optimize", preset("paper.json").c_str(), "-o",
            session.c_str(), "--iterations", "1000000", "--threads", "1", nullptr);
    ::_exit(127);
  }
  // Signal once the run has started (its handler is installed before that line is written).
  for (int i = 0; i < 6000 && read_text(err).find("Ctrl-C stops") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_NE(read_text(err).find("Ctrl-C stops"), std::string::npos) << read_text(err);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(::kill(child, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << read_text(err);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_NE(read_text(err).find("interrupted after"), std::string::npos) << read_text(err);

  const json saved = json::parse(read_text(session));
  const int done = saved["result"]["swarm"]["iteration"].get<int>();
  EXPECT_GT(done, 0);
  EXPECT_LT(done, 1000000);
  // Continuing to `done + 3` equals running `done + 3` iterations in one go.
  ASSERT_EQ(felis("optimize '" + session + "' --iterations 3").exit_code, 0);
  ASSERT_EQ(felis("optimize '" + preset("paper.json") + "' -o '" + path("whole.json") +
                  "' --iterations " + std::to_string(done + 3))
                .exit_code,
            0);
  json a = json::parse(read_text(session));
  json b = json::parse(read_text(path("whole.json")));
  a["result"].erase("seconds");
  b["result"].erase("seconds");
  EXPECT_EQ(a, b);
}

TEST_F(Cli, JsonSummaryHasTheKeys) {
  const Outcome run = felis("optimize '" + preset("paper.json") + "' -o '" + path("s.json") +
                            "' --json --iterations 20 --seed 7");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json summary = json::parse(run.out);
  for (const char* key :
       {"J", "energy", "terminal_error", "xT", "iterations", "evaluations", "seconds"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(summary["terminal_error"].size(), 9u);
  EXPECT_EQ(summary["xT"].size(), 9u);
  EXPECT_EQ(summary["iterations"], 20);
  EXPECT_EQ(summary["seed"], 7);
  // J = energy + τ‖error‖², as stored in the session.
  double squared = 0.0;
  for (const auto& e : summary["terminal_error"]) squared += e.get<double>() * e.get<double>();
  EXPECT_NEAR(summary["J"].get<double>(), summary["energy"].get<double>() + 194.85 * squared,
              1e-9 * summary["J"].get<double>());
  const json session = json::parse(read_text(path("s.json")));
  EXPECT_EQ(session["result"]["J"], summary["J"]);
  EXPECT_EQ(session["optimizer"]["pso"]["seed"], 7);
  // Progress went to stderr as plain lines (not a terminal), every 10 %.
  EXPECT_NE(run.err.find("iteration 2/20 (10%)"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("iteration 20/20 (100%)"), std::string::npos) << run.err;
}

TEST_F(Cli, HumanSummaryComparesWithThePaper) {
  const Outcome run =
      felis("optimize '" + preset("paper.json") + "' -o '" + path("s.json") + "' --iterations 10");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("(paper: 64.81)"), std::string::npos) << run.out;
  const Outcome fourier = felis("optimize '" + preset("fourier.json") + "' -o '" + path("f.json") +
                                "' --iterations 10");
  ASSERT_EQ(fourier.exit_code, 0) << fourier.err;
  EXPECT_EQ(fourier.out.find("paper:"), std::string::npos) << fourier.out;
}

TEST_F(Cli, SeedOnAStoredSwarmNeedsRestart) {
  const std::string session = path("s.json");
  ASSERT_EQ(felis("optimize '" + preset("paper.json") + "' -o '" + session + "' --iterations 5")
                .exit_code,
            0);
  const std::string before = read_text(session);
  Outcome run = felis("optimize '" + session + "' --seed 3 --iterations 5");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--restart"), std::string::npos) << run.err;
  run = felis("optimize '" + session + "' --set optimizer.pso.particles=10 --iterations 5");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--set optimizer.pso.particles"), std::string::npos) << run.err;
  EXPECT_EQ(read_text(session), before);
  // A setting that keeps the cost function may change mid-run.
  run = felis("optimize '" + session + "' -o '" + path("c.json") +
              "' --set optimizer.pso.inertia=0.6 --iterations 5 --json");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(json::parse(run.out)["iterations"], 10);

  run = felis("optimize '" + session + "' --seed 3 --restart --iterations 5 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json summary = json::parse(run.out);
  EXPECT_EQ(summary["iterations"], 5);
  EXPECT_EQ(summary["seed"], 3);
  EXPECT_EQ(json::parse(read_text(session))["result"]["swarm"]["seed"], 3);
}

TEST_F(Cli, OptimizeWritesInPlaceAtomically) {
  const std::string session = path("s.json");
  fs::copy_file(preset("paper.json"), session);
  const Outcome run = felis("optimize '" + session + "' --iterations 3");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(felis("validate '" + session + "'").exit_code, 0);
  EXPECT_EQ(entries(), std::vector<std::string>{"s.json"});  // no temporary file left behind
  // An output in a missing folder fails before the run, writing nothing.
  const Outcome missing = felis("optimize '" + session + "' -o '" + path("no/such/out.json") + "'");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("does not exist"), std::string::npos) << missing.err;
}

TEST_F(Cli, SimulateReplaysThePaper) {
  const std::string csv = path("replay.csv");
  Outcome run = felis("simulate '" + preset("paper-replay.json") + "' --json --csv '" + csv + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json summary = json::parse(run.out);
  // ∫u·u dt exactly (tests/engine/controls_test.cpp derives it:
  // PaperReplayEnergyIsTheExactIntegral).
  constexpr double kExactReplayEnergy = 34.671845939265836;
  EXPECT_NEAR(summary["energy"].get<double>(), kExactReplayEnergy, 1e-13 * kExactReplayEnergy);
  EXPECT_NEAR(summary["J"].get<double>(), 1847.30, 5e-3);
  EXPECT_NEAR(summary["xT"][4].get<double>(), 3.038, 1e-3);
  EXPECT_TRUE(summary["violation"].is_null());
  const std::string text = read_text(csv);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "t,psi,theta1,theta2,chi1,chi2,chi3,psi_dot,phi1_dot,phi2_dot,u1,u2,u3");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 52);  // header + 51 samples (50 steps)
  // The last row is x(T).
  const std::string last = text.substr(text.rfind('\n', text.size() - 2) + 1);
  EXPECT_EQ(last.rfind("2.5,", 0), 0u) << last;

  run = felis("simulate '" + preset("paper-replay.json") + "'");
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("J = 1847.29"), std::string::npos) << run.out;
  run = felis("simulate '" + preset("paper-replay.json") + "' --integrator dopri5 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json reference = json::parse(run.out);
  EXPECT_EQ(reference["integrator"], "dopri5");
  EXPECT_NEAR(reference["xT"][4].get<double>(), summary["xT"][4].get<double>(), 1e-3);
}

TEST_F(Cli, SimulateReportsADomainViolation) {
  const std::string input = variant("wild.json", [](json& d) {
    d["controls"]["knots"] =
        json::parse("[[0, 80, 80, 80, 80, 0], [0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0]]");
  });
  const Outcome run = felis("simulate '" + input + "' --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json summary = json::parse(run.out);
  EXPECT_FALSE(summary["feasible"].get<bool>());
  ASSERT_TRUE(summary["violation"].is_object());
  EXPECT_EQ(summary["violation"]["component"], "psi");
  EXPECT_GT(summary["J"].get<double>(), 1e9);
}

// Issue 22, item 4: a session whose stored result is not that of its controls (written by felis
// f99cd41 after a knot and τ were edited in the workbench). validate reports the controls' J,
// where the run's best is, and what the file claimed — exit 0, it is a stale claim, not bad input
// — and agrees with simulate; optimize continues its swarm.
TEST_F(Cli, AStaleResultIsReportedAsStaleAndTheTruthIsWhatSimulateSays) {
  const std::string stale = std::string(FELIS_VERSIONS_DIR) + "/v1-stale-result.json";
  const Outcome simulated = felis("simulate '" + stale + "' --json");
  ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
  const json summary = json::parse(simulated.out);
  EXPECT_NEAR(summary["J"].get<double>(), 1282.04, 0.01);
  EXPECT_FALSE(summary["landed"].get<bool>());
  EXPECT_FALSE(summary["run_best"]["at_controls"].get<bool>());
  EXPECT_NEAR(summary["run_best"]["J"].get<double>(), 146.99, 0.01);

  const Outcome validated = felis("validate '" + stale + "'");
  ASSERT_EQ(validated.exit_code, 0) << validated.err;
  EXPECT_NE(validated.out.find("result J = 1282.0437 (of the controls)"), std::string::npos)
      << validated.out;
  EXPECT_NE(validated.out.find("the run's best J = 146.987 is at other controls (edited after "
                               "the run)"),
            std::string::npos)
      << validated.out;
  EXPECT_NE(validated.out.find("\nstale: the stored result was not that of its controls: it said "
                               "J = 146.987, energy 138.522, x(T) psi_dot = 0.102913; they give "
                               "J = 1282.04, energy 145.313, psi_dot = -2.12703 (recomputed)"),
            std::string::npos)
      << validated.out;

  // Written again (optimize, no iterations: the swarm is kept, the controls move to its best),
  // the file is true and no longer stale.
  const Outcome kept = felis("optimize '" + stale + "' --iterations 0 -o '" + path("o.json") + "'");
  ASSERT_EQ(kept.exit_code, 0) << kept.err;
  const Outcome again = felis("validate '" + path("o.json") + "'");
  EXPECT_EQ(again.out.find("stale"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("result J = 146.9872 (of the controls) after 500 iterations"),
            std::string::npos)
      << again.out;
  const json resumed = json::parse(read_text(path("o.json")));
  EXPECT_TRUE(resumed["result"]["run_best"]["at_controls"].get<bool>());
}

// Issue 22, item 6: "landed" is the engine's one definition: every |x(T) − x_f| below 0.15,
// unwrapped as the cost takes it. The issue's knots (Table I's PSO optimum of seed 1, then u2's
// knot 3 dragged to 6) end at χ2 = −3.024, which is not π (the old verdict wrapped it by 2π and
// said LANDED at J = 1.5e5).
TEST_F(Cli, SimulateSaysWhetherItLandedAsTheCostSeesIt) {
  const std::string dragged = variant("dragged.json", [](json& d) {
    d["controls"]["knots"] = json::parse(
        "[[0, -0.35471301412124107, -1.9243623194171078, 12.615074137375471, 6.063943272217602, "
        "0], [0, -1.2998752367691637, 3.6164815503988645, 6, 5.215307405019429, 0], [0, "
        "-1.253376689449799, -0.6581330687545422, -0.9876242985031287, 2.6279429514771353, 0]]");
  });
  Outcome run = felis("simulate '" + dragged + "' --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  json summary = json::parse(run.out);
  EXPECT_NEAR(summary["J"].get<double>(), 148657.79, 0.01);
  EXPECT_NEAR(summary["xT"][4].get<double>(), -3.024, 1e-3);
  EXPECT_FALSE(summary["landed"].get<bool>());
  EXPECT_EQ(summary["landing_tolerance"].get<double>(), 0.15);
  run = felis("simulate '" + dragged + "'");
  EXPECT_NE(run.out.find("NOT LANDED: theta1 off by 20.95 (>= 0.15)"), std::string::npos)
      << run.out;
  // The Table I optimum lands: its largest error is 0.068 on ψ.
  const std::string optimum = path("optimum.json");
  ASSERT_EQ(
      felis("optimize '" + preset("paper.json") + "' --method pso+polish -o '" + optimum + "'")
          .exit_code,
      0);
  run = felis("simulate '" + optimum + "' --json");
  summary = json::parse(run.out);
  EXPECT_TRUE(summary["landed"].get<bool>());
  EXPECT_EQ(summary["largest_error"]["component"], "psi");
  EXPECT_NEAR(summary["largest_error"]["value"].get<double>(), -0.068, 0.001);
  run = felis("simulate '" + optimum + "'");
  EXPECT_NE(run.out.find("LANDED: all errors < 0.15 (largest: psi -0.068"), std::string::npos)
      << run.out;
}

#if FELIS_HAS_UI
// Issue 12: every PNG Felis writes carries its session; the picture reopens as exactly that
// session in every command.
class CliPng : public Cli {
 protected:
  // The session text a PNG carries (or "(none)").
  std::string carried(const std::string& name) const {
    const std::string png = read_text(dir_ / name);
    return felis::io::find_png_text(png, felis::io::kSessionPngKeyword, felis::io::kMaxSessionBytes,
                                    name)
        .value_or("(none)");
  }
  // A path in the folder, quoted for the shell (appended: `"'" + …` makes GCC 12 warn falsely).
  std::string q(const std::string& name) const {
    std::string quoted = "'";
    quoted += path(name);
    quoted += "'";
    return quoted;
  }
};

TEST_F(CliPng, ARenderedPngReopensAsItsSessionInEveryCommand) {
  // A session with a run (a swarm to continue), as felis saves it.
  ASSERT_EQ(felis("optimize '" + preset("paper.json") + "' --iterations 3 --threads 1 -o " +
                  q("run.json"))
                .exit_code,
            0);
  const std::string saved = read_text(dir_ / "run.json");
  const Outcome render = felis("render " + q("run.json") + " -o " + q("run.png") +
                               " --size 320x200 --backend headless");
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_EQ(carried("run.png"), saved);  // byte for byte

  // validate and simulate: the same answers as for the JSON (CSV bytes equal).
  const auto named = [](std::string text, const std::string& from, const std::string& to) {
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
      text.replace(at, from.size(), to);
    }
    return text;
  };
  const Outcome valid_png = felis("validate " + q("run.png"));
  const Outcome valid_json = felis("validate " + q("run.json"));
  EXPECT_EQ(valid_png.exit_code, 0) << valid_png.err;
  EXPECT_EQ(named(valid_png.out, "run.png", "run.json"), valid_json.out);
  const Outcome sim_png = felis("simulate " + q("run.png") + " --csv " + q("png.csv"));
  const Outcome sim_json = felis("simulate " + q("run.json") + " --csv " + q("json.csv"));
  ASSERT_EQ(sim_png.exit_code, 0) << sim_png.err;
  EXPECT_EQ(read_text(dir_ / "png.csv"), read_text(dir_ / "json.csv"));
  EXPECT_EQ(named(named(sim_png.out, "run.png", "run.json"), "png.csv", "json.csv"), sim_json.out);

  // optimize continues the PNG's swarm as it continues the JSON's (the clock aside), writes JSON
  // where it is told, and leaves the picture as it was.
  const std::string picture = read_text(dir_ / "run.png");
  ASSERT_EQ(
      felis("optimize " + q("run.png") + " --iterations 2 -o " + q("from-png.json")).exit_code, 0);
  ASSERT_EQ(
      felis("optimize " + q("run.json") + " --iterations 2 -o " + q("from-json.json")).exit_code,
      0);
  json from_png = json::parse(read_text(dir_ / "from-png.json"));
  json from_json = json::parse(read_text(dir_ / "from-json.json"));
  from_png["result"].erase("seconds");
  from_json["result"].erase("seconds");
  EXPECT_EQ(from_png, from_json);
  EXPECT_EQ(read_text(dir_ / "run.png"), picture);

  // A PNG rendered from the PNG carries the same session, and so does each frame of an animation.
  ASSERT_EQ(felis("render " + q("run.png") + " -o " + q("again.png") +
                  " --size 320x200 --backend headless")
                .exit_code,
            0);
  EXPECT_EQ(carried("again.png"), saved);
  ASSERT_EQ(felis("render " + q("run.png") + " --animate --fps 2 --view robot --size 160x120 " +
                  "--backend headless -o " + q("frames"))
                .exit_code,
            0);
  EXPECT_EQ(carried("frames/frame_00000.png"), saved);
  EXPECT_EQ(carried("frames/frame_00005.png"), saved);
}

TEST_F(CliPng, TheWorkbenchOpensAPngAsItsSessionAndItsSnapshotsCarryTheirs) {
  ASSERT_EQ(felis("optimize '" + preset("paper.json") + "' --iterations 2 --threads 1 -o " +
                  q("run.json"))
                .exit_code,
            0);
  ASSERT_EQ(felis("render " + q("run.json") + " -o " + q("run.png") +
                  " --size 320x200 --backend headless")
                .exit_code,
            0);
  write_text(dir_ / "save.json", R"([{"save": "saved.json"}])");
  const Outcome from_png = felis("gui " + q("run.png") + " --headless --script " + q("save.json") +
                                 " --out " + q("png-out") + " --size 800x600");
  ASSERT_EQ(from_png.exit_code, 0) << from_png.err;
  // Opened unsaved: the picture is never its Save's target.
  EXPECT_NE(from_png.err.find("run.png is a picture: its session opens unsaved"), std::string::npos)
      << from_png.err;
  const Outcome from_json = felis("gui " + q("run.json") + " --headless --script " +
                                  q("save.json") + " --out " + q("json-out") + " --size 800x600");
  ASSERT_EQ(from_json.exit_code, 0) << from_json.err;
  EXPECT_EQ(read_text(dir_ / "png-out" / "saved.json"),
            read_text(dir_ / "json-out" / "saved.json"));
  EXPECT_FALSE(read_text(dir_ / "json-out" / "saved.json").empty());

  // A script's snapshot carries the session at that moment, with its run: what Save writes then.
  write_text(dir_ / "shot.json", R"([{"snapshot": "shot.png"}, {"save": "shot.json"}])");
  const Outcome shot = felis("gui " + q("run.json") + " --headless --script " + q("shot.json") +
                             " --out " + q("shot-out") + " --size 800x600");
  ASSERT_EQ(shot.exit_code, 0) << shot.err;
  EXPECT_EQ(carried("shot-out/shot.png"), read_text(dir_ / "shot-out" / "shot.json"));
  EXPECT_NE(read_text(dir_ / "shot-out" / "shot.json").find("\"swarm\""), std::string::npos);
}

TEST_F(CliPng, AStudyPlotCarriesTheStudysBaseSession) {
  const std::string study =
      "study seeds '" + preset("paper.json") + "' --seeds 1..2 --iterations 1";
  ASSERT_EQ(felis(study + " --out " + q("out")).exit_code, 0);
  ASSERT_EQ(felis(study + " --emit-jobs " + q("jobs")).exit_code, 0);
  EXPECT_EQ(carried("out/seeds.png"), read_text(dir_ / "jobs.d" / "base.json"));
}
#endif

}  // namespace
