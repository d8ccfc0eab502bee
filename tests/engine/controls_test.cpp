// Spline and Fourier bases: interpolation, natural end conditions, C² continuity, exact energy
// (Gram matrices against integrals computed here independently, in long double).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "felis/controls.hpp"
#include "felis/problem.hpp"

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

// [SECTION] Exact references, independent of the code under test

// One cubic piece c0 + c1 s + c2 s² + c3 s³ in the local time s = t − t_i ∈ [0, h].
using Piece = std::array<long double, 4>;
using MatrixL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
using VectorL = Eigen::Matrix<long double, Eigen::Dynamic, 1>;

// The natural cubic splines through the values in each column of y (N + 1 knots h apart), each as
// its N pieces: the 4N monomial coefficients solved from interpolation at both ends of every piece,
// C¹ and C² at the interior knots and S'' = 0 at both ends (no second-derivative recurrence,
// unlike the basis).
std::vector<std::vector<Piece>> natural_spline_pieces(const MatrixL& y, long double h) {
  const int n = static_cast<int>(y.rows()) - 1;
  MatrixL a = MatrixL::Zero(4 * n, 4 * n);
  MatrixL rhs = MatrixL::Zero(4 * n, y.cols());
  int row = 0;
  for (int i = 0; i < n; ++i) {
    const int c = 4 * i;
    a(row, c) = 1;  // p_i(0) = y_i
    rhs.row(row++) = y.row(i);
    for (int m = 0; m < 4; ++m) a(row, c + m) = std::pow(h, static_cast<long double>(m));
    rhs.row(row++) = y.row(i + 1);  // p_i(h) = y_{i+1}
    if (i + 1 < n) {                // p_i'(h) = p_{i+1}'(0), p_i''(h) = p_{i+1}''(0)
      a(row, c + 1) = 1;
      a(row, c + 2) = 2 * h;
      a(row, c + 3) = 3 * h * h;
      a(row++, c + 5) = -1;
      a(row, c + 2) = 2;
      a(row, c + 3) = 6 * h;
      a(row++, c + 6) = -2;
    }
  }
  a(row++, 2) = 2;              // p_0''(0) = 0
  a(row, 4 * (n - 1) + 2) = 2;  // p_{N−1}''(h) = 0
  a(row++, 4 * (n - 1) + 3) = 6 * h;
  const MatrixL c = a.partialPivLu().solve(rhs);
  std::vector<std::vector<Piece>> splines(y.cols(), std::vector<Piece>(n));
  for (int j = 0; j < y.cols(); ++j) {
    for (int i = 0; i < n; ++i) {
      for (int m = 0; m < 4; ++m) splines[j][i][m] = c(4 * i + m, j);
    }
  }
  return splines;
}

// ∫_0^h p q ds, term by term.
long double integral_of_product(const Piece& p, const Piece& q, long double h) {
  std::array<long double, 8> power{};  // h^(j+1)
  power[0] = h;
  for (int j = 1; j < 8; ++j) power[j] = power[j - 1] * h;
  long double sum = 0;
  for (int m = 0; m < 4; ++m) {
    for (int k = 0; k < 4; ++k) {
      sum += p[m] * q[k] * power[m + k] / (m + k + 1);
    }
  }
  return sum;
}

long double piece_value(const Piece& p, long double s) {
  return ((p[3] * s + p[2]) * s + p[1]) * s + p[0];
}

// ∫_0^T S² dt of the natural spline through these knot values.
long double exact_spline_energy(const std::vector<long double>& knots, long double duration) {
  const long double h = duration / (static_cast<long double>(knots.size()) - 1);
  long double sum = 0;
  const MatrixL y = Eigen::Map<const VectorL>(knots.data(), static_cast<long>(knots.size()));
  const std::vector<std::vector<Piece>> spline = natural_spline_pieces(y, h);
  for (const Piece& p : spline[0]) sum += integral_of_product(p, p, h);
  return sum;
}

// Every entry of `gram` against the reference, relative to its Cauchy–Schwarz scale
// sqrt(G_kk G_ll), the size an entry of a Gram matrix is measured against.
void expect_gram_near(const Eigen::MatrixXd& gram, const MatrixL& reference, double tolerance) {
  ASSERT_EQ(gram.rows(), reference.rows());
  ASSERT_EQ(gram.cols(), reference.cols());
  for (int k = 0; k < gram.rows(); ++k) {
    for (int l = 0; l < gram.cols(); ++l) {
      const long double scale = std::sqrt(reference(k, k) * reference(l, l));
      EXPECT_LE(std::abs(gram(k, l) - reference(k, l)), tolerance * scale)
          << "G(" << k << ", " << l << ") = " << gram(k, l) << ", exact "
          << static_cast<double>(reference(k, l));
    }
  }
}

// [SECTION] Natural cubic spline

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

class SplineGramTest : public ::testing::TestWithParam<std::tuple<int, bool, double>> {};

TEST_P(SplineGramTest, EqualsTheExactIntegralOfTheCardinalSplines) {
  const auto [intervals, zero_ends, duration] = GetParam();
  const CubicSplineBasis basis(duration, intervals, zero_ends);
  const long double h = static_cast<long double>(duration) / intervals;
  // The cardinal spline of each knot (1 there, 0 at the others), the basis functions of all N + 1
  // knot values; with zero ends the free ones are the interior knots.
  const std::vector<std::vector<Piece>> cardinal =
      natural_spline_pieces(MatrixL::Identity(intervals + 1, intervals + 1), h);
  const int first = zero_ends ? 1 : 0;
  const int n = basis.coefficients_per_input();
  MatrixL reference = MatrixL::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    for (int l = 0; l < n; ++l) {
      for (int i = 0; i < intervals; ++i) {
        reference(k, l) += integral_of_product(cardinal[first + k][i], cardinal[first + l][i], h);
      }
    }
  }
  expect_gram_near(basis.gram(), reference, 1e-13);
  // The weights the integrator uses are these same functions, so the Gram matrix is theirs.
  for (int sample = 0; sample <= 7 * intervals; ++sample) {
    const double t = duration * sample / (7.0 * intervals);
    const int i = std::min(static_cast<int>(sample / 7), intervals - 1);
    const Eigen::VectorXd w = basis.weights(t);
    for (int k = 0; k < n; ++k) {
      const long double s = static_cast<long double>(t) - i * h;
      EXPECT_NEAR(w[k], static_cast<double>(piece_value(cardinal[first + k][i], s)), 1e-13)
          << "knot " << first + k << " at t = " << t;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(IntervalsEndsDurations, SplineGramTest,
                         ::testing::Combine(::testing::Values(2, 3, 5, 12, 40), ::testing::Bool(),
                                            ::testing::Values(2.5, 0.3, 9.0)));

// The figure: ∫u·u dt of the paper's printed ζ (MODEL.md, inconsistency 2), exactly.
TEST(Spline, PaperReplayEnergyIsTheExactIntegral) {
  const std::vector<std::vector<long double>> zeta = {{0, 1.8478L, 2.0056L, 6.3784L, 2.2741L, 0},
                                                      {0, -2.0944L, 0.2825L, -1.0456L, 1.1589L, 0},
                                                      {0, -2.3531L, -0.4120L, 2.3566L, 1.1113L, 0}};
  long double exact = 0;
  for (const auto& knots : zeta) exact += exact_spline_energy(knots, 2.5L);
  // The same integral in rational arithmetic (the knots as exact decimals), rounded to a double.
  constexpr double kExactReplayEnergy = 34.671845939265836;
  EXPECT_NEAR(static_cast<double>(exact), kExactReplayEnergy, 1e-15 * kExactReplayEnergy);

  const auto basis = std::make_shared<CubicSplineBasis>(2.5, 5, true);
  const double tolerance = 1e-13 * static_cast<double>(exact);
  EXPECT_NEAR(basis->energy(paper_printed_optimum()), static_cast<double>(exact), tolerance);
  const FlipProblem problem(ModelParams{}, ProblemSettings{}, basis);
  EXPECT_NEAR(problem.evaluate(paper_printed_optimum()).energy, static_cast<double>(exact),
              tolerance);
}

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

// [SECTION] Fourier

class FourierGramTest : public ::testing::TestWithParam<std::tuple<int, double>> {};

// The trapezoidal rule with M points over the period is exact for trigonometric polynomials of
// degree < M; a product of two basis functions has degree ≤ 2K.
TEST_P(FourierGramTest, EqualsTheExactIntegral) {
  const auto [harmonics, duration] = GetParam();
  const FourierBasis basis(duration, harmonics);
  const int n = basis.coefficients_per_input();
  const int points = 4 * harmonics + 3;
  const long double pi = 3.141592653589793238462643383279502884L;
  MatrixL reference = MatrixL::Zero(n, n);
  VectorL f(n);
  for (int m = 0; m < points; ++m) {
    const long double phase = 2 * pi * m / points;  // 2πt/T at t = mT/M
    f[0] = 1;
    for (int k = 1; k <= harmonics; ++k) {
      f[2 * k - 1] = std::cos(k * phase);
      f[2 * k] = std::sin(k * phase);
    }
    reference += (static_cast<long double>(duration) / points) * f * f.transpose();
  }
  expect_gram_near(basis.gram(), reference, 1e-13);
}

INSTANTIATE_TEST_SUITE_P(HarmonicsDurations, FourierGramTest,
                         ::testing::Combine(::testing::Values(0, 1, 3, 8, 25),
                                            ::testing::Values(2.5, 0.4, 7.3)));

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

namespace felis {
namespace {

// [SECTION] Time rescaling (continuation along T)

// rescale_in_time maps controls for T0 onto T: u_T(t) = (T0/T)² u_T0(t·T0/T) at every t, the
// energy times (T0/T)³, and with the RK4 step scaled by T/T0 as well the simulated flip is the
// same flip run slower, to round-off: the angles at T equal those at T0, the rates are T0/T of
// them. This is the exactness the duration study's continuation rests on.
class TimeRescalingTest : public ::testing::TestWithParam<BasisKind> {};

std::shared_ptr<const ControlBasis> rescaling_basis(BasisKind kind, double duration) {
  if (kind == BasisKind::kSpline) return std::make_shared<CubicSplineBasis>(duration, 5, true);
  return std::make_shared<FourierBasis>(duration, 2);
}

TEST_P(TimeRescalingTest, MapsAFlipOntoAnotherDurationExactly) {
  const double t0 = 2.5;
  for (const double t1 : {1.5, 4.0, 6.0}) {
    SCOPED_TRACE("T = " + std::to_string(t1));
    const auto from = rescaling_basis(GetParam(), t0);
    const auto to = rescaling_basis(GetParam(), t1);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> value(-2.0, 2.0);
    Eigen::VectorXd c0(from->dimension());
    for (Eigen::Index i = 0; i < c0.size(); ++i) c0[i] = value(rng);
    const Eigen::VectorXd c1 = rescale_in_time(*from, *to, c0);
    const double ratio = t0 / t1;
    for (int k = 0; k <= 40; ++k) {
      const double t = t1 * k / 40.0;
      const Input expected = ratio * ratio * from->evaluate(c0, t * ratio);
      const Input got = to->evaluate(c1, t);
      EXPECT_LE((got - expected).norm(), 1e-13 * (1.0 + expected.norm())) << "t = " << t;
    }
    EXPECT_NEAR(to->energy(c1), ratio * ratio * ratio * from->energy(c0), 1e-13 * from->energy(c0));

    ProblemSettings s0;
    s0.duration = t0;
    s0.dt = 0.05;
    ProblemSettings s1 = s0;
    s1.duration = t1;
    s1.dt = 0.05 / ratio;  // the same 50 steps, each T/T0 times longer
    const Evaluation e0 = FlipProblem(ModelParams{}, s0, from).evaluate(c0);
    const Evaluation e1 = FlipProblem(ModelParams{}, s1, to).evaluate(c1);
    ASSERT_TRUE(e0.feasible());
    ASSERT_TRUE(e1.feasible());
    for (int i = 0; i < kStateDim; ++i) {
      const double expected = i >= kBendRate ? ratio * e0.final_state[i] : e0.final_state[i];
      EXPECT_NEAR(e1.final_state[i], expected, 1e-12 * (1.0 + std::abs(expected))) << "x" << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Bases, TimeRescalingTest,
                         ::testing::Values(BasisKind::kSpline, BasisKind::kFourier));

TEST(TimeRescaling, RefusesBasesOfAnotherKindOrSize) {
  const CubicSplineBasis spline(2.5, 5, true);
  const Eigen::VectorXd c = Eigen::VectorXd::Ones(spline.dimension());
  EXPECT_THROW((void)rescale_in_time(spline, CubicSplineBasis(3.0, 6, true), c),
               std::invalid_argument);
  EXPECT_THROW((void)rescale_in_time(spline, CubicSplineBasis(3.0, 5, false), c),
               std::invalid_argument);
  EXPECT_THROW((void)rescale_in_time(spline, FourierBasis(3.0, 2), c), std::invalid_argument);
  EXPECT_THROW(
      (void)rescale_in_time(FourierBasis(2.5, 2), FourierBasis(3.0, 3), Eigen::VectorXd::Ones(15)),
      std::invalid_argument);
  EXPECT_THROW(
      (void)rescale_in_time(spline, CubicSplineBasis(3.0, 5, true), Eigen::VectorXd::Ones(3)),
      std::invalid_argument);
}

}  // namespace
}  // namespace felis
