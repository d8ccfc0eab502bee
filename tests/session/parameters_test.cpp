// The parameter table: consistent with the session defaults and the JSON format, and `--set`
// parses, checks and applies values through it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <set>

#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"

namespace felis {
namespace {

TEST(ParameterTable, KeysAreUniqueAndDefaultsAreTheSessionDefaults) {
  const Session defaults;
  std::set<std::string> keys;
  for (const Parameter& p : parameters()) {
    EXPECT_TRUE(keys.insert(p.key).second) << "duplicate key " << p.key;
    ASSERT_NE(p.get, nullptr) << p.key;
    ASSERT_NE(p.set, nullptr) << p.key;
    EXPECT_EQ(p.get(defaults), p.default_value) << p.key;
    EXPECT_FALSE(check_value(p, p.default_value).has_value()) << p.key;
    EXPECT_FALSE(p.tooltip.empty()) << p.key;
    EXPECT_EQ(find_parameter(p.key), &p);
  }
  EXPECT_EQ(find_parameter("problem.penalti"), nullptr);
}

TEST(ParameterTable, EveryKeyIsWhereTheJsonPutsIt) {
  Session session;
  session.optimizer.pso.bound_low = -20.0;
  session.optimizer.pso.bound_high = 20.0;
  session.optimizer.pso.max_velocity = 4.0;
  const Json doc = session_to_json(session);
  for (const Parameter& p : parameters()) {
    const Json::json_pointer pointer(p.json_pointer());
    ASSERT_TRUE(doc.contains(pointer)) << p.key;
    EXPECT_FALSE(doc.at(pointer).is_null()) << p.key;
  }
  EXPECT_EQ(find_parameter("problem.x0.3")->json_pointer(), "/problem/x0/3");
}

TEST(ParameterTable, SetAndGetAgree) {
  Session session;
  for (const Parameter& p : parameters()) {
    Session copy = session;
    p.set(copy, p.default_value);
    EXPECT_EQ(p.get(copy), p.default_value) << p.key;
  }
}

TEST(ParameterTable, ChecksRangesAndTypes) {
  const Parameter& bend = *find_parameter("problem.x0.0");
  EXPECT_EQ(bend.expectation(), "a number in (0, π) (or an angle such as \"7pi/12\")");
  EXPECT_TRUE(check_value(bend, 0.0).has_value());
  EXPECT_TRUE(check_value(bend, kPi).has_value());
  EXPECT_FALSE(check_value(bend, 1.0).has_value());
  EXPECT_TRUE(check_value(bend, std::int64_t{1}).has_value());  // wrong alternative
  const Parameter& particles = *find_parameter("optimizer.pso.particles");
  EXPECT_TRUE(check_value(particles, std::int64_t{0}).has_value());
  EXPECT_FALSE(check_value(particles, std::int64_t{1}).has_value());
  const Parameter& velocity = *find_parameter("optimizer.pso.max_velocity");
  EXPECT_FALSE(check_value(velocity, std::monostate{}).has_value());
  EXPECT_TRUE(check_value(velocity, 0.0).has_value());
  EXPECT_TRUE(check_value(*find_parameter("problem.penalty"), std::monostate{}).has_value());
  const Parameter& basis = *find_parameter("controls.basis");
  EXPECT_FALSE(check_value(basis, std::string("fourier")).has_value());
  EXPECT_TRUE(check_value(basis, std::string("wavelet")).has_value());
}

// Numbers are shown as a person types them and read back exactly (issue 12, defect 8: τ = 100
// showed as "1e+02", 150 as "1.5e+02").
TEST(FormatValue, PlainDigitsInTheUsualRangeAndEveryValueReadsBackExactly) {
  EXPECT_EQ(format_value(100.0), "100");
  EXPECT_EQ(format_value(150.0), "150");
  EXPECT_EQ(format_value(194.85), "194.85");
  EXPECT_EQ(format_value(1e6), "1000000");
  EXPECT_EQ(format_value(0.05), "0.05");
  EXPECT_EQ(format_value(0.0), "0");
  EXPECT_EQ(format_value(-2.5), "-2.5");
  EXPECT_EQ(format_value(1e-12), "1e-12");
  EXPECT_EQ(format_value(1e9), "1e+09");
  std::mt19937_64 random(5);
  for (int i = 0; i < 20000; ++i) {
    const double x = std::ldexp(std::uniform_real_distribution<double>(-1.0, 1.0)(random),
                                static_cast<int>(random() % 120) - 60);
    const std::string text = format_value(x);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), x) << text;
    EXPECT_LE(text.size(), 24u) << text;
  }
}

TEST(ApplySetting, ParsesTextOfEveryType) {
  Session session;
  apply_setting(session, "problem.penalty=100");
  EXPECT_EQ(session.problem.penalty, 100.0);
  apply_setting(session, "problem.x0.0=pi/2");
  EXPECT_EQ(session.problem.initial[kBend], kPi / 2);
  apply_setting(session, "optimizer.pso.particles=30");
  EXPECT_EQ(session.optimizer.pso.particles, 30);
  apply_setting(session, "optimizer.pso.seed=18446744073709551615");
  EXPECT_EQ(session.optimizer.pso.seed, 18446744073709551615ULL);
  apply_setting(session, "optimizer.pso.max_velocity=2.5");
  EXPECT_EQ(session.optimizer.pso.max_velocity, 2.5);
  apply_setting(session, "optimizer.pso.max_velocity=off");
  EXPECT_FALSE(session.optimizer.pso.max_velocity.has_value());
  apply_setting(session, "controls.zero_ends=false");
  EXPECT_FALSE(session.controls.zero_ends);
  apply_setting(session, "problem.integrator=dopri5");
  EXPECT_EQ(session.problem.integrator, Integrator::kDopri5);
}

void expect_set_error(const std::string& assignment, const std::string& path,
                      const std::string& fragment) {
  Session session;
  const std::string before = dump_session(session);
  try {
    apply_setting(session, assignment);
    ADD_FAILURE() << assignment;
  } catch (const SessionError& e) {
    EXPECT_EQ(e.path(), path) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
  EXPECT_EQ(dump_session(session), before) << "a failed --set changed the session";
}

TEST(ApplySetting, RejectsBadInputWithTheKey) {
  expect_set_error("problem.penalti=3", "--set problem.penalti",
                   "did you mean \"problem.penalty\"");
  expect_set_error("problem.penalty=-1", "--set problem.penalty", "[0, 1000000]");
  expect_set_error("problem.penalty=abc", "--set problem.penalty", "got \"abc\"");
  expect_set_error("problem.penalty=1.5x", "--set problem.penalty", "got \"1.5x\"");
  expect_set_error("problem.x0.0=4", "--set problem.x0.0", "(0, π)");
  expect_set_error("optimizer.pso.particles=2.5", "--set optimizer.pso.particles", "an integer");
  expect_set_error("optimizer.pso.seed=-1", "--set optimizer.pso.seed", "2^64");
  expect_set_error("controls.basis=wavelet", "--set controls.basis", "\"spline\", \"fourier\"");
  expect_set_error("problem.penalty", "--set problem.penalty", "expected key=value");
  expect_set_error("problem.T=2.52", "--set problem.T", "T/dt is an integer");
  expect_set_error("optimizer.pso.init_low=8", "--set optimizer.pso.init_low", "> init_low");
}

TEST(ApplySetting, ResizingASplineResamplesIt) {
  Session session;
  session.controls.coefficients[0] = {0, 1.8478, 2.0056, 6.3784, 2.2741, 0};
  const auto old_basis = make_basis(session);
  const Eigen::VectorXd old_decision = decision_vector(session);
  apply_setting(session, "controls.intervals=10");
  ASSERT_EQ(session.controls.coefficients[0].size(), 11u);
  for (int k = 0; k <= 10; ++k) {
    EXPECT_NEAR(session.controls.coefficients[0][static_cast<std::size_t>(k)],
                old_basis->evaluate(old_decision, 0.25 * k)[0], 1e-12)
        << k;
  }
  EXPECT_EQ(session.controls.coefficients[0].front(), 0.0);
  EXPECT_EQ(session.controls.coefficients[0].back(), 0.0);
  EXPECT_EQ(make_problem(session).dimension(), 27);

  apply_setting(session, "controls.basis=fourier");
  EXPECT_EQ(session.controls.coefficients[1], std::vector<double>(5, 0.0));
  session.controls.coefficients[1] = {1, 2, 3, 4, 5};
  apply_setting(session, "controls.harmonics=1");
  EXPECT_EQ(session.controls.coefficients[1], (std::vector<double>{1, 2, 3}));
  apply_setting(session, "controls.harmonics=3");
  EXPECT_EQ(session.controls.coefficients[1], (std::vector<double>{1, 2, 3, 0, 0, 0, 0}));
}

TEST(ApplySetting, ChangingTheCostDropsTheResult) {
  Session session;
  session.result = RunResult{};
  apply_setting(session, "optimizer.pso.inertia=0.5");
  EXPECT_TRUE(session.result.has_value());
  apply_setting(session, "problem.penalty=10");
  EXPECT_FALSE(session.result.has_value());
}

TEST(NearestKey, SuggestsOnlyCloseKeys) {
  const std::vector<std::string> known = {"penalty", "integrator", "dt"};
  EXPECT_EQ(nearest_key("penalti", known), "penalty");
  EXPECT_EQ(nearest_key("Integrater", known), "integrator");
  EXPECT_EQ(nearest_key("quaternion", known), "");
}

}  // namespace
}  // namespace felis
