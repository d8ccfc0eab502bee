// The methods in a session: optimizer.polish settings (defaults, values, every bad input with its
// JSON path), result.polish round trips bit for bit, and a saved pso+polish run continues exactly.
#include <gtest/gtest.h>

#include <filesystem>

#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/session.hpp"

namespace felis {
namespace {

Session paper_session() {
  Session session = load_session(std::filesystem::path(FELIS_SESSIONS_DIR) / "paper.json");
  session.optimizer.pso.threads = 2;
  return session;
}

// The JSON path of the SessionError that parsing `doc` raises, or "" when it parses.
std::string error_path(const Json& doc) {
  try {
    (void)parse_session(doc.dump(), "test");
  } catch (const SessionError& e) {
    return e.path();
  }
  return "";
}

TEST(PolishSession, SettingsDefaultAndRead) {
  Session session = paper_session();
  session.optimizer.method = "pso+polish";
  MethodSettings s = method_settings(session);
  EXPECT_EQ(s.method, Method::kPsoPolish);
  EXPECT_EQ(s.polish, PolishSettings{});
  EXPECT_EQ(s.pso, session.optimizer.pso);
  // A partial "optimizer.polish" object: the keys given, the rest their defaults.
  Json doc = session_to_json(session);
  doc["optimizer"]["polish"] = Json::parse(
      R"({"algorithm": "slsqp", "max_rounds": 3, "candidates": 4, "constraint_tol": 1e-9})");
  session = parse_session(doc.dump(), "test");
  s = method_settings(session);
  EXPECT_EQ(s.polish.algorithm, PolishAlgorithm::kConstrained);
  EXPECT_EQ(s.polish.max_rounds, 3);
  EXPECT_EQ(s.polish.memory, PolishSettings{}.memory);
  EXPECT_EQ(s.candidates, 4);
  EXPECT_EQ(s.polish.constraint_tol, 1e-9);
  // Written in full, read back the same.
  const Json written = session_to_json(session);
  EXPECT_EQ(written["optimizer"]["polish"].size(), 13U);  // with the three handover_* keys
  EXPECT_EQ(method_settings(parse_session(written.dump(), "round trip")), s);
  // The stagnation hand-over's settings read and round-trip like the others.
  doc["optimizer"]["polish"] =
      Json::parse(R"({"handover_window": 0, "handover_rel": 0.25, "handover_min": 7})");
  s = method_settings(parse_session(doc.dump(), "test"));
  EXPECT_EQ(s.handover_window, 0);
  EXPECT_EQ(s.handover_rel, 0.25);
  EXPECT_EQ(s.handover_min, 7);
  EXPECT_EQ(s.candidates, MethodSettings{}.candidates);
  EXPECT_EQ(method_settings(parse_session(session_to_json(parse_session(doc.dump(), "test")).dump(),
                                          "round trip")),
            s);
}

TEST(PolishSession, BadSettingsNameTheirPath) {
  Json doc = session_to_json(paper_session());
  doc["optimizer"]["method"] = "pso+polish";
  EXPECT_EQ(error_path(doc), "");
  doc["optimizer"]["polish"] = Json::parse(R"({"max_rounds": 0})");
  EXPECT_EQ(error_path(doc), "/optimizer/polish/max_rounds");
  doc["optimizer"]["polish"] = Json::parse(R"({"algorithm": "newton"})");
  EXPECT_EQ(error_path(doc), "/optimizer/polish/algorithm");
  doc["optimizer"]["polish"] = Json::parse(R"({"ftol_rel": "small"})");
  EXPECT_EQ(error_path(doc), "/optimizer/polish/ftol_rel");
  doc["optimizer"]["polish"] = Json::parse(R"({"constraint_tol": 0})");
  EXPECT_EQ(error_path(doc), "/optimizer/polish/constraint_tol");
  doc["optimizer"]["polish"] = Json::parse(R"({"max_round": 3})");
  EXPECT_EQ(error_path(doc), "/optimizer/polish/max_round");
  doc["optimizer"]["polish"] = nullptr;
  doc["optimizer"]["method"] = "newton";
  EXPECT_EQ(error_path(doc), "/optimizer/method");
}

TEST(PolishSession, StateRoundTripsBitForBit) {
  Session session = paper_session();
  session.optimizer.method = "pso+polish";
  const MethodSettings settings = method_settings(session);
  const FlipProblem problem = make_problem(session);
  MethodState state;
  run_method(problem, settings, state, 30, std::nullopt);
  store_method_state(session, problem, state, 0.25);
  const Session back = parse_session(dump_session(session), "round trip");
  EXPECT_TRUE(method_state(back) == state);
  EXPECT_EQ(back.result->cost, best_of(state).cost);
  EXPECT_EQ(decision_vector(back), best_of(state).decision);  // the controls are the best point
  EXPECT_EQ(back.result->evaluations,
            state.swarm.evaluations + state.polishes[0].evaluations +
                (state.polishes.size() > 1 ? state.polishes[1].evaluations : 0));
}

TEST(PolishSession, ASavedRunContinuesExactly) {
  const Session base = [] {
    Session s = paper_session();
    s.optimizer.method = "pso+polish";
    return s;
  }();
  const MethodSettings settings = method_settings(base);
  const FlipProblem problem = make_problem(base);
  MethodState whole;
  run_method(problem, settings, whole, 25, std::nullopt);

  for (int stop_after : {5, 26, 27}) {  // in the PSO phase, after the choice of starts, polishing
    Session session = base;
    MethodState part;
    begin_run(problem, settings, part, 25, std::nullopt);
    for (int k = 0; k < stop_after && advance(problem, settings, part); ++k) {
    }
    store_method_state(session, problem, part, 0.0);
    const Session loaded = parse_session(dump_session(session), "saved");
    MethodState resumed = method_state(loaded);
    while (advance(problem, settings, resumed)) {
    }
    EXPECT_TRUE(resumed == whole) << "stopped after " << stop_after << " units";
  }
}

TEST(PolishSession, MalformedPolishStateIsRejectedWithItsPath) {
  Session session = paper_session();
  session.optimizer.method = "polish";
  const FlipProblem problem = make_problem(session);
  MethodState state;
  Eigen::VectorXd start = Eigen::VectorXd::Constant(problem.dimension(), 0.5);
  run_method(problem, method_settings(session), state, 0, start);
  store_method_state(session, problem, state, 0.0);
  Json doc = session_to_json(session);
  EXPECT_EQ(error_path(doc), "");
  Json bad = doc;
  bad["result"]["polish"]["runs"][0]["point"] = Json::array({1.0, 2.0});
  EXPECT_EQ(error_path(bad), "/result/polish/runs/0/point");
  bad = doc;
  bad["result"]["polish"]["runs"][0]["history"] = Json::array();
  EXPECT_EQ(error_path(bad), "/result/polish/runs/0/history");
  bad = doc;
  bad["result"]["polish"]["method"] = "pso+polish";  // needs a swarm, which a polish has not
  EXPECT_EQ(error_path(bad), "/result/polish/method");
  bad = doc;
  bad["result"]["polish"].erase("round_target");
  EXPECT_EQ(error_path(bad), "/result/polish/round_target");
}

}  // namespace
}  // namespace felis
