// Older session versions keep loading: versions/ holds a stored file of every format version this
// build has known (v1-*.json, v2-*.json, …), written by that version and never edited since. Each
// must load through the migration steps and give the values it was saved with.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "felis/session/files.hpp"
#include "felis/session/format.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kVersionsDir = FELIS_VERSIONS_DIR;

// version → its stored files
std::map<int, std::vector<fs::path>> stored_files() {
  std::map<int, std::vector<fs::path>> files;
  for (const auto& entry : fs::directory_iterator(kVersionsDir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 3 || name[0] != 'v' || entry.path().extension() != ".json") continue;
    files[std::stoi(name.substr(1))].push_back(entry.path());
  }
  return files;
}

TEST(SessionVersions, EveryVersionHasAStoredFile) {
  const auto files = stored_files();
  for (int version = 1; version <= felis::kSessionFormatVersion; ++version) {
    EXPECT_TRUE(files.count(version) > 0)
        << "no stored session of version " << version << " in " << kVersionsDir
        << ": save one with the build that introduced it";
  }
  // A stored file from a newer version than this build would be rejected, not migrated.
  ASSERT_FALSE(files.empty());
  EXPECT_LE(files.rbegin()->first, felis::kSessionFormatVersion);
}

TEST(SessionVersions, EveryStoredFileLoadsAndRoundTrips) {
  for (const auto& [version, paths] : stored_files()) {
    for (const fs::path& path : paths) {
      SCOPED_TRACE(path.string());
      felis::Session session;
      ASSERT_NO_THROW(session = felis::load_session(path));
      const std::string text = felis::dump_session(session);
      EXPECT_EQ(felis::dump_session(felis::parse_session(text, "again")), text);
      EXPECT_NO_THROW(felis::make_problem(session));
    }
  }
}

// The values version 1 stored, read back exactly.
TEST(SessionVersions, Version1PaperPresetKeepsItsValues) {
  const felis::Session s = felis::load_session(kVersionsDir / "v1-paper.json");
  EXPECT_EQ(s.model.inertia_ratio, 0.3158);
  EXPECT_EQ(s.model.mass_ratio, 2.5263);
  EXPECT_EQ(s.problem.duration, 2.5);
  EXPECT_EQ(s.problem.dt, 0.05);
  EXPECT_EQ(s.problem.penalty, 194.85);
  EXPECT_DOUBLE_EQ(s.problem.initial[0], 7.0 * felis::kPi / 12.0);
  EXPECT_DOUBLE_EQ(s.problem.target[1], -2.0 * felis::kPi);
  EXPECT_EQ(s.controls.basis, felis::BasisKind::kSpline);
  EXPECT_EQ(s.controls.intervals, 5);
  EXPECT_TRUE(s.controls.zero_ends);
  EXPECT_EQ(s.optimizer.pso.particles, 20);
  EXPECT_EQ(s.optimizer.iterations, 500);
  EXPECT_EQ(s.optimizer.pso.seed, 1u);
  EXPECT_FALSE(s.result.has_value());
}

// A version-1 file with a stored swarm continues: the swarm fits the problem, a step runs, and the
// best cost never gets worse.
TEST(SessionVersions, Version1SwarmContinues) {
  const felis::Session s = felis::load_session(kVersionsDir / "v1-swarm.json");
  ASSERT_TRUE(s.result && s.result->swarm);
  const felis::FlipProblem problem = felis::make_problem(s);
  const felis::Pso pso = felis::make_pso(s);
  felis::Swarm swarm = *s.result->swarm;
  ASSERT_NO_THROW(pso.check_compatible(problem, swarm));
  const double before = swarm.global_best_cost;
  const int iteration = swarm.iteration;
  pso.step(problem, swarm);
  EXPECT_EQ(swarm.iteration, iteration + 1);
  EXPECT_LE(swarm.global_best_cost, before);
  EXPECT_TRUE(std::isfinite(swarm.global_best_cost));
  // The stored best is the evaluation of the stored controls: the motion bit for bit, the energy
  // (and J with it) to the error of the build that wrote the file, whose Gram matrices summed
  // squares with quadrature weights off by at most 2e-10 relative (exact since issue 14).
  // That difference is round-off, not a stale claim: the file's result loads as true.
  std::ifstream in(kVersionsDir / "v1-swarm.json");
  const nlohmann::json stored = nlohmann::json::parse(in)["result"];
  const felis::Evaluation best = problem.evaluate(felis::decision_vector(s));
  for (int i = 0; i < felis::kStateDim; ++i) {
    EXPECT_EQ(best.final_state[i], stored["xT"][static_cast<std::size_t>(i)].get<double>());
  }
  EXPECT_NEAR(best.energy, stored["energy"].get<double>(), 2e-10 * best.energy);
  EXPECT_NEAR(best.cost, stored["J"].get<double>(), 2e-10 * best.energy);
  EXPECT_FALSE(s.result->stale_on_load.has_value());
}

// A version-1 file written by felis f99cd41 in issue 22's way (workbench: Optimise, u1's knot at
// t = 1 set to 3, τ set to 100, Save as; v1-stale-result.json, never edited since): its result
// claimed the swarm's best (J = 146.987) while its controls give J = 1282.04. It loads: the result
// is that of its controls, the claim is kept as stale, the run's best is where the swarm says,
// and the swarm continues.
TEST(SessionVersions, Version1StaleResultLoadsWithTheTruthAndTheClaimApart) {
  const fs::path path = kVersionsDir / "v1-stale-result.json";
  const felis::Session s = felis::load_session(path);
  std::ifstream in(path);
  const nlohmann::json stored = nlohmann::json::parse(in)["result"];
  ASSERT_TRUE(s.result && s.result->swarm);
  const felis::FlipProblem problem = felis::make_problem(s);
  const felis::Evaluation controls = problem.evaluate(felis::decision_vector(s));
  EXPECT_EQ(s.result->cost, controls.cost);
  EXPECT_EQ(s.result->energy, controls.energy);
  EXPECT_EQ(s.result->final_state, controls.final_state);
  EXPECT_NEAR(controls.cost, 1282.04, 0.01);
  ASSERT_TRUE(s.result->stale_on_load.has_value());
  EXPECT_TRUE(s.result->stale_on_load->controls);
  EXPECT_EQ(s.result->stale_on_load->stored.cost, stored["J"].get<double>());
  EXPECT_NEAR(s.result->stale_on_load->stored.cost, 146.99, 0.01);
  EXPECT_FALSE(s.result->stale_on_load->stored_run_best.has_value());  // not in this version
  ASSERT_TRUE(s.result->run_best.has_value());
  EXPECT_FALSE(s.result->run_best->at_controls);
  // What the file claimed is what the swarm's best gives under its τ = 100.
  const felis::Evaluation best = problem.evaluate(s.result->swarm->global_best);
  EXPECT_EQ(s.result->run_best->cost, best.cost);
  EXPECT_EQ(best.cost, stored["J"].get<double>());
  EXPECT_EQ(s.result->history, stored["history"].get<std::vector<double>>());
  const felis::Pso pso = felis::make_pso(s);
  felis::Swarm swarm = *s.result->swarm;
  ASSERT_NO_THROW(pso.check_compatible(problem, swarm));
  pso.step(problem, swarm);
  EXPECT_EQ(swarm.iteration, 501);
}

// A version-1 file saved before the polish settings joined the parameter table (felis 56b6ae2:
// "optimizer.polish" a partial object, "result.polish" three lbfgs runs): it loads with exactly
// those settings and that run, and the run is complete as it was saved.
TEST(SessionVersions, Version1PolishSettingsAndRunKeepTheirValues) {
  const fs::path path = kVersionsDir / "v1-polish.json";
  const felis::Session s = felis::load_session(path);
  EXPECT_EQ(s.optimizer.method, "pso+polish");
  EXPECT_EQ(s.optimizer.polish.algorithm, felis::PolishAlgorithm::kLbfgs);
  EXPECT_EQ(s.optimizer.polish.max_rounds, 2);
  EXPECT_EQ(s.optimizer.polish.max_evaluations, 150);
  EXPECT_EQ(s.optimizer.polish.memory, felis::PolishSettings{}.memory);  // not in the file
  EXPECT_EQ(s.optimizer.candidates, 3);
  EXPECT_EQ(s.optimizer.distinct_distance, 0.25);

  // The stored run, compared with the file's own numbers.
  std::ifstream in(path);
  const nlohmann::json doc = nlohmann::json::parse(in);
  const nlohmann::json& stored = doc["result"]["polish"];
  const felis::MethodState state = felis::method_state(s);
  EXPECT_EQ(state.method, felis::Method::kPsoPolish);
  EXPECT_EQ(state.pso_target, stored["pso_target"].get<int>());
  EXPECT_EQ(state.polish_round_target, stored["round_target"].get<int>());
  EXPECT_EQ(state.polished_at, stored["polished_at"].get<int>());
  ASSERT_EQ(state.polishes.size(), stored["runs"].size());
  for (std::size_t k = 0; k < state.polishes.size(); ++k) {
    const felis::PolishState& p = state.polishes[k];
    const nlohmann::json& run = stored["runs"][k];
    EXPECT_EQ(p.cost, run["J"].get<double>());
    EXPECT_EQ(p.rounds, run["rounds"].get<int>());
    EXPECT_EQ(p.history, run["history"].get<std::vector<double>>());
    EXPECT_EQ(std::vector<double>(p.point.begin(), p.point.end()),
              run["point"].get<std::vector<double>>());
  }
  EXPECT_FALSE(felis::has_work_left(state));
  // Written again, the run is the same run.
  const felis::Session again = felis::parse_session(felis::dump_session(s), "again");
  EXPECT_TRUE(felis::method_state(again) == state);
}

// A version-1 session with an mlsl run (result.mlsl as the method's first format wrote it): every
// field of the stored state as the file holds it, the run complete, and written again the same.
TEST(SessionVersions, Version1MlslRunKeepsItsValues) {
  const fs::path path = kVersionsDir / "v1-mlsl.json";
  const felis::Session s = felis::load_session(path);
  std::ifstream in(path);
  const nlohmann::json doc = nlohmann::json::parse(in);
  EXPECT_EQ(s.optimizer.method, "mlsl");
  EXPECT_EQ(s.optimizer.mlsl.max_evaluations,
            doc["optimizer"]["mlsl"]["max_evaluations"].get<int>());
  EXPECT_EQ(s.optimizer.mlsl.max_evaluations, 300);
  EXPECT_EQ(s.optimizer.mlsl.units, doc["optimizer"]["mlsl"]["units"].get<int>());
  const nlohmann::json& stored = doc["result"]["mlsl"];
  const felis::MethodState state = felis::method_state(s);
  EXPECT_EQ(state.method, felis::Method::kMlsl);
  const felis::MlslState& m = state.mlsl;
  EXPECT_EQ(m.seed, stored["seed"].get<std::uint64_t>());
  EXPECT_EQ(m.seed, 3u);
  EXPECT_EQ(m.units, stored["units"].get<int>());
  EXPECT_EQ(m.unit_target, stored["unit_target"].get<int>());
  EXPECT_EQ(std::vector<double>(m.point.begin(), m.point.end()),
            stored["point"].get<std::vector<double>>());
  EXPECT_EQ(m.cost, stored["J"].get<double>());
  EXPECT_LE(m.cost, 34.478);
  EXPECT_EQ(m.feasible, stored["feasible"].get<bool>());
  EXPECT_EQ(m.evaluations, stored["evaluations"].get<std::int64_t>());
  EXPECT_EQ(m.gradient_evaluations, stored["gradient_evaluations"].get<std::int64_t>());
  EXPECT_EQ(m.status, stored["status"].get<std::string>());
  EXPECT_EQ(m.history, stored["history"].get<std::vector<double>>());
  EXPECT_FALSE(felis::has_work_left(state));
  const felis::Session again = felis::parse_session(felis::dump_session(s), "again");
  EXPECT_TRUE(felis::method_state(again) == state);
}

}  // namespace
