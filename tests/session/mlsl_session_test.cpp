// The mlsl method in a session: optimizer.mlsl settings (defaults, bad values at their JSON path),
// result.mlsl written with every field at its path and read back bit for bit, and a run saved
// after K units that continues exactly as the uninterrupted run.
#include <gtest/gtest.h>

#include <filesystem>

#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/session.hpp"

namespace felis {
namespace {

Session mlsl_session() {
  Session session = load_session(std::filesystem::path(FELIS_SESSIONS_DIR) / "paper.json");
  session.optimizer.method = "mlsl";
  session.optimizer.pso.seed = 4;
  session.optimizer.pso.threads = 1;
  session.optimizer.mlsl.max_evaluations = 300;
  return session;
}

std::string error_path(const Json& doc) {
  try {
    (void)parse_session(doc.dump(), "test");
  } catch (const SessionError& e) {
    return e.path();
  }
  return "";
}

// `felis optimize` in miniature: the session's state, `units` more units, stored.
Session run_units(Session session, int units) {
  const MethodSettings settings = method_settings(session);
  const FlipProblem problem = make_problem(session);
  MethodState state = method_state(session);
  begin_run(problem, settings, state, units, std::nullopt);
  const MethodDriver driver(settings);
  while (driver.advance(problem, state)) {
  }
  store_method_state(session, problem, state, 0.0);
  return session;
}

TEST(MlslSession, OldSessionsLoadWithTheDefaults) {
  const Session paper = load_session(std::filesystem::path(FELIS_SESSIONS_DIR) / "paper.json");
  EXPECT_EQ(paper.optimizer.mlsl, MlslSettings{});
  EXPECT_EQ(method_settings(paper).mlsl, MlslSettings{});
  EXPECT_FALSE(paper.result.has_value());
}

TEST(MlslSession, TheStateIsWrittenAtItsPathsAndReadBackExactly) {
  const Session once = run_units(mlsl_session(), 1);
  ASSERT_TRUE(once.result && once.result->mlsl);
  const MlslState& m = *once.result->mlsl;
  const Json doc = session_to_json(once);
  const Json& j = doc["result"]["mlsl"];
  EXPECT_EQ(j.size(), 10u);
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), 4u);
  EXPECT_EQ(j["units"].get<int>(), 1);
  EXPECT_EQ(j["unit_target"].get<int>(), 1);
  EXPECT_EQ(j["point"].size(), 12u);
  EXPECT_EQ(j["J"].get<double>(), m.cost);
  // The result is its best point (J through evaluate() there, fitness() here: round-off apart).
  EXPECT_NEAR(j["J"].get<double>(), doc["result"]["J"].get<double>(), 1e-9);
  EXPECT_TRUE(j["feasible"].get<bool>());
  EXPECT_EQ(j["evaluations"].get<std::int64_t>(), doc["result"]["evaluations"].get<std::int64_t>());
  EXPECT_GT(j["gradient_evaluations"].get<std::int64_t>(), 0);
  EXPECT_FALSE(j["status"].get<std::string>().empty());
  EXPECT_EQ(j["history"].size(), 2u);
  EXPECT_EQ(doc["optimizer"]["mlsl"]["max_evaluations"].get<int>(), 300);
  const Session read = parse_session(dump_session(once), "round trip");
  ASSERT_TRUE(read.result && read.result->mlsl);
  EXPECT_TRUE(*read.result->mlsl == m);
  EXPECT_EQ(read.optimizer.mlsl, once.optimizer.mlsl);
  EXPECT_TRUE(method_state(read).mlsl == m);
  EXPECT_EQ(method_state(read).method, Method::kMlsl);
}

TEST(MlslSession, ASavedRunContinuesExactly) {
  const Session whole = run_units(mlsl_session(), 3);
  for (int k : {1, 2}) {
    const Session saved = parse_session(dump_session(run_units(mlsl_session(), k)), "saved");
    const Session continued = run_units(saved, 3 - k);
    EXPECT_TRUE(*continued.result->mlsl == *whole.result->mlsl) << "saved after " << k;
    EXPECT_EQ(continued.result->cost, whole.result->cost);
    EXPECT_EQ(continued.controls.coefficients, whole.controls.coefficients);
  }
}

TEST(MlslSession, BadValuesNameTheirPath) {
  Json doc = session_to_json(run_units(mlsl_session(), 1));
  EXPECT_EQ(error_path(doc), "");
  Json bad = doc;
  bad["optimizer"]["mlsl"]["max_evaluations"] = 0;
  EXPECT_EQ(error_path(bad), "/optimizer/mlsl/max_evaluations");
  bad = doc;
  bad["optimizer"]["mlsl"]["local_xtol_rel"] = -1;
  EXPECT_EQ(error_path(bad), "/optimizer/mlsl/local_xtol_rel");
  bad = doc;
  bad["optimizer"]["mlsl"]["unit"] = 3;  // misspelt
  EXPECT_EQ(error_path(bad), "/optimizer/mlsl/unit");
  bad = doc;
  bad["result"]["mlsl"]["history"].push_back(1.0);
  EXPECT_EQ(error_path(bad), "/result/mlsl/history");
  bad = doc;
  bad["result"]["mlsl"]["unit_target"] = 0;
  EXPECT_EQ(error_path(bad), "/result/mlsl/unit_target");
  bad = doc;
  bad["result"]["mlsl"]["point"].erase(0);
  EXPECT_EQ(error_path(bad), "/result/mlsl/point");
  bad = doc;
  bad["result"]["mlsl"].erase("seed");
  EXPECT_EQ(error_path(bad), "/result/mlsl/seed");
  bad = doc;
  bad["result"]["mlsl"]["gradient_evaluations"] = 1e6;
  EXPECT_EQ(error_path(bad), "/result/mlsl/gradient_evaluations");
}

}  // namespace
}  // namespace felis
