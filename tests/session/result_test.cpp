// The rule of a session's result (session.hpp: refresh_result): what a session states in `result`
// is the evaluation of its own controls under its own settings — written so, read so — and the
// run's best is stated apart (result.run_best), while the stored run continues exactly.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "felis/pso.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"

namespace felis {
namespace {

std::uint64_t bits(double v) {
  std::uint64_t out = 0;
  std::memcpy(&out, &v, sizeof out);
  return out;
}

// The paper's preset after a short PSO run, stored as `felis optimize` stores it.
Session optimized(int iterations) {
  Session session = load_session(std::filesystem::path(FELIS_SESSIONS_DIR) / "paper.json");
  session.optimizer.pso.threads = 1;
  const FlipProblem problem = make_problem(session);
  MethodState state;
  state.method = Method::kPso;
  const Pso pso = make_pso(session);
  state.swarm = pso.initialize(problem);
  pso.run(problem, state.swarm, iterations);
  state.pso_target = state.swarm.iteration;
  store_method_state(session, problem, state, 0.25);
  return session;
}

Evaluation of_controls(const Session& s) {
  return make_problem(s).evaluate(decision_vector(s));
}

void expect_same(const ControlsEvaluation& stored, const Evaluation& e) {
  EXPECT_EQ(bits(stored.cost), bits(e.cost));
  EXPECT_EQ(bits(stored.energy), bits(e.energy));
  EXPECT_EQ(stored.final_state, e.final_state);
  EXPECT_EQ(stored.terminal_error, e.terminal_error);
  EXPECT_EQ(stored.feasible, e.feasible());
}

// After `optimize` the controls are the run's best: the result is theirs, and run_best says so.
TEST(ResultRule, AfterARunTheControlsAreTheRunsBest) {
  const Session s = optimized(10);
  ASSERT_TRUE(s.result && s.result->run_best);
  expect_same(*s.result, of_controls(s));
  EXPECT_TRUE(s.result->run_best->at_controls);
  EXPECT_EQ(s.result->run_best->coefficients, s.controls.coefficients);
  EXPECT_EQ(bits(s.result->run_best->cost), bits(s.result->cost));
}

// Knots and τ edited after the run, in memory, without telling anyone: the file written states
// the evaluation of the edited knots under the new τ, and the run's best apart (issue 22, item 4:
// the file said the swarm's J while its controls gave another).
TEST(ResultRule, TheWriterStatesTheControlsEvenWhenTheCallersCopyIsStale) {
  Session s = optimized(10);
  const RunResult before = *s.result;
  s.controls.coefficients[0][2] = 3.0;
  s.problem.penalty = 100.0;
  const Session back = parse_session(dump_session(s), "edited");
  const Json doc = Json::parse(dump_session(s));
  const Evaluation truth = of_controls(s);
  EXPECT_EQ(bits(doc["result"]["J"].get<double>()), bits(truth.cost));
  EXPECT_EQ(bits(doc["result"]["energy"].get<double>()), bits(truth.energy));
  EXPECT_EQ(bits(doc["result"]["xT"][0].get<double>()), bits(truth.final_state[0]));
  EXPECT_NE(doc["result"]["J"].get<double>(), before.cost);
  ASSERT_TRUE(back.result && back.result->run_best);
  expect_same(*back.result, truth);
  EXPECT_FALSE(back.result->stale_on_load.has_value());
  // The run's best: the swarm's global best, under τ = 100, with its own knots.
  const RunBest& best = *back.result->run_best;
  EXPECT_FALSE(best.at_controls);
  Session at_best = s;
  set_decision_vector(at_best, s.result->swarm->global_best);
  EXPECT_EQ(best.coefficients, at_best.controls.coefficients);
  expect_same(best, make_problem(s).evaluate(s.result->swarm->global_best));
  EXPECT_EQ(doc["result"]["run_best"]["knots"][1].get<std::vector<double>>(),
            at_best.controls.coefficients[1]);
  // The controls are what was written, and the run is kept whole: it continues as before.
  EXPECT_EQ(back.controls.coefficients, s.controls.coefficients);
  EXPECT_TRUE(*back.result->swarm == *s.result->swarm);
  EXPECT_EQ(back.result->history, before.history);
  EXPECT_TRUE(method_state(back) == method_state(s));
  // Round trip: what was read writes the same text.
  EXPECT_EQ(dump_session(back), dump_session(s));
}

// A file whose result is not true of its controls (hand-edited, or written by an older build in
// the way) loads, with the truth in result and what it said kept aside.
TEST(ResultRule, AStaleStoredResultIsRecomputedOnLoadAndKeptAsAClaim) {
  const Session s = optimized(5);
  Json doc = Json::parse(dump_session(s));
  doc["result"]["J"] = 1.0;
  doc["result"]["xT"][4] = 3.14159;
  const Session back = parse_session(doc.dump(), "hand-edited");
  ASSERT_TRUE(back.result);
  expect_same(*back.result, of_controls(back));
  ASSERT_TRUE(back.result->stale_on_load.has_value());
  const StaleResult& stale = *back.result->stale_on_load;
  EXPECT_TRUE(stale.controls);
  EXPECT_FALSE(stale.run_best);
  EXPECT_EQ(stale.stored.cost, 1.0);
  const std::string text = stale_result_text(stale, *back.result);
  EXPECT_NE(text.find("it said J = 1, "), std::string::npos) << text;
  EXPECT_NE(text.find("x(T) chi2 = 3.14159"), std::string::npos) << text;
  EXPECT_NE(text.find("they give J = " + std::to_string(back.result->cost).substr(0, 5)),
            std::string::npos)
      << text;
  // A run_best that lies about where it is, too.
  doc = Json::parse(dump_session(s));
  doc["result"]["run_best"]["at_controls"] = false;
  const Session lied = parse_session(doc.dump(), "at_controls");
  ASSERT_TRUE(lied.result->stale_on_load.has_value());
  EXPECT_FALSE(lied.result->stale_on_load->controls);
  EXPECT_TRUE(lied.result->stale_on_load->run_best);
  EXPECT_TRUE(lied.result->run_best->at_controls);
  // Round-off another build may leave is no stale claim.
  doc = Json::parse(dump_session(s));
  doc["result"]["J"] = s.result->cost * (1 + 1e-13);
  EXPECT_FALSE(parse_session(doc.dump(), "round-off").result->stale_on_load.has_value());
  // An untouched file is not stale.
  EXPECT_FALSE(parse_session(dump_session(s), "fresh").result->stale_on_load.has_value());
}

// A malformed run_best is bad input with its JSON path, like the rest of the result.
TEST(ResultRule, AMalformedRunBestIsNamed) {
  const Json good = Json::parse(dump_session(optimized(2)));
  const auto error_at = [](const Json& doc) {
    try {
      parse_session(doc.dump(), "bad.json");
    } catch (const SessionError& e) {
      return e.path() + ": " + e.message();
    }
    return std::string("no error");
  };
  Json doc = good;
  doc["result"]["run_best"]["knots"][2].erase(0);
  EXPECT_EQ(error_at(doc), "/result/run_best/knots/2: expected an array of 6 numbers, got 5");
  doc = good;
  doc["result"]["run_best"].erase("at_controls");
  EXPECT_EQ(error_at(doc), "/result/run_best/at_controls: missing");
  doc = good;
  doc["result"]["run_best"]["coefficients"] = doc["result"]["run_best"]["knots"];
  EXPECT_NE(error_at(doc).find("/result/run_best/coefficients: unknown key"), std::string::npos)
      << error_at(doc);
  doc = good;
  doc["result"]["run_best"]["J"] = "low";
  EXPECT_EQ(error_at(doc).rfind("/result/run_best/J: expected a number", 0), 0u) << error_at(doc);
}

}  // namespace
}  // namespace felis
