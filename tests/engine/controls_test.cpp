// Spline and Fourier bases: interpolation, natural end conditions, C² continuity, exact energy.
#include <gtest/gtest.h>

#include <random>

#include "felis/controls.hpp"

namespace felis {
namespace {

// Value of one input's spline from its free values, via the basis weights.
double spline_value(const CubicSplineBasis& basis, const Eigen::VectorXd& free, double t) {
  return basis.weights(t).dot(free);
}

// Simpson's rule with many panels: an independent estimate of ∫u·u dt.
double quadrature_energy(const ControlBasis& basis, const Eigen::VectorXd& decision, int panels) {
  const double h = basis.duration() / panels;
  double sum = 0.0;
  for (int k = 0; k <= panels; ++k) {
    const double w = (k == 0 || k == panels) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    sum += w * basis.evaluate(decision, k * h).squaredNorm();
  }
  return sum * h / 3.0;
}

class SplineTest : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(SplineTest, InterpolatesKnotsAndIsNaturalAndC2) {
  const auto [intervals, zero_ends] = GetParam();
  const double duration = 2.5;
  const CubicSplineBasis basis(duration, intervals, zero_ends);
  std::mt19937_64 rng(intervals * 2 + zero_ends);
  std::uniform_real_distribution<double> value(-5, 5);
  Eigen::VectorXd free(basis.coefficients_per_input());
  for (auto& v : free) v = value(rng);
  const Eigen::VectorXd knots = basis.stored_values(free);
  ASSERT_EQ(knots.size(), intervals + 1);
  if (zero_ends) {
    EXPECT_EQ(knots[0], 0.0);
    EXPECT_EQ(knots[intervals], 0.0);
  }
  EXPECT_EQ(basis.free_values(knots), free);
  for (int k = 0; k <= intervals; ++k) {
    EXPECT_NEAR(spline_value(basis, free, basis.knot_time(k)), knots[k], 1e-12);
  }
  // Finite differences: S'' at the ends → 0, S' and S'' continuous across interior knots.
  const double e = 1e-4;
  const auto second = [&](double t) {
    return (spline_value(basis, free, t + e) - 2 * spline_value(basis, free, t) +
            spline_value(basis, free, t - e)) /
           (e * e);
  };
  const double h = duration / intervals;
  // One-sided at the ends: S(0), S(e), S(2e) lie in the first cubic piece.
  const double start = (spline_value(basis, free, 0) - 2 * spline_value(basis, free, e) +
                        spline_value(basis, free, 2 * e)) /
                       (e * e);
  const double end =
      (spline_value(basis, free, duration) - 2 * spline_value(basis, free, duration - e) +
       spline_value(basis, free, duration - 2 * e)) /
      (e * e);
  const double scale = knots.cwiseAbs().maxCoeff() / (h * h);
  EXPECT_LT(std::abs(start), 1e-2 * scale);
  EXPECT_LT(std::abs(end), 1e-2 * scale);
  for (int k = 1; k < intervals; ++k) {
    const double t = basis.knot_time(k);
    const double left_slope = (spline_value(basis, free, t) - spline_value(basis, free, t - e)) / e;
    const double right_slope =
        (spline_value(basis, free, t + e) - spline_value(basis, free, t)) / e;
    EXPECT_NEAR(left_slope, right_slope, 1e-2 * scale * h);
    EXPECT_NEAR(second(t - 2 * e), second(t + 2 * e), 1e-2 * scale);
  }
}

TEST_P(SplineTest, ClosedFormEnergyEqualsFineQuadrature) {
  const auto [intervals, zero_ends] = GetParam();
  const CubicSplineBasis basis(2.5, intervals, zero_ends);
  std::mt19937_64 rng(99 + intervals);
  std::uniform_real_distribution<double> value(-5, 5);
  Eigen::VectorXd decision(basis.dimension());
  for (auto& v : decision) v = value(rng);
  // Simpson is exact per panel only for cubics; the squared spline has degree 6, so use many panels
  // that align with the knots.
  const double quad = quadrature_energy(basis, decision, 2000 * intervals);
  EXPECT_NEAR(basis.energy(decision), quad, 1e-9 * quad);
}

INSTANTIATE_TEST_SUITE_P(Intervals, SplineTest,
                         ::testing::Combine(::testing::Values(2, 3, 5, 12), ::testing::Bool()));

TEST(Spline, ZeroEndsGiveZeroTorqueAtBothEnds) {
  const CubicSplineBasis basis(2.5, 5, true);
  Eigen::VectorXd decision = Eigen::VectorXd::Constant(basis.dimension(), 3.0);
  EXPECT_EQ(basis.evaluate(decision, 0.0).norm(), 0.0);
  EXPECT_NEAR(basis.evaluate(decision, 2.5).norm(), 0.0, 1e-15);
}

TEST(Spline, RejectsTooFewIntervalsAndBadDuration) {
  EXPECT_THROW(CubicSplineBasis(2.5, 1, true), std::invalid_argument);
  EXPECT_THROW(CubicSplineBasis(0.0, 5, true), std::invalid_argument);
  EXPECT_THROW(CubicSplineBasis(std::nan(""), 5, true), std::invalid_argument);
}

TEST(Fourier, EnergyEqualsQuadratureAndValuesMatchFormula) {
  const FourierBasis basis(5.0, 3);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> value(-2, 2);
  Eigen::VectorXd decision(basis.dimension());
  for (auto& v : decision) v = value(rng);
  EXPECT_NEAR(basis.energy(decision), quadrature_energy(basis, decision, 20000),
              1e-9 * basis.energy(decision));
  const double t = 1.3;
  double expected = decision[7];  // input 2's a_0 (7 coefficients per input)
  for (int k = 1; k <= 3; ++k) {
    expected += decision[7 + 2 * k - 1] * std::cos(2 * kPi * k * t / 5.0) +
                decision[7 + 2 * k] * std::sin(2 * kPi * k * t / 5.0);
  }
  EXPECT_NEAR(basis.evaluate(decision, t)[1], expected, 1e-12);
  EXPECT_THROW(FourierBasis(5.0, -1), std::invalid_argument);
}

}  // namespace
}  // namespace felis
