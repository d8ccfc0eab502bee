// Natural cubic spline and Fourier control bases with exact Gram matrices (closed-form energy).
#include "felis/controls.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace felis {

// [SECTION] Shared

Eigen::VectorXd ControlBasis::weights(double t) const {
  Eigen::VectorXd w(coefficients_per_input());
  weights(t, w.data());
  return w;
}

Input ControlBasis::evaluate(const Eigen::VectorXd& decision, double t) const {
  const int n = coefficients_per_input();
  if (decision.size() != dimension()) {
    throw std::invalid_argument("decision vector has " + std::to_string(decision.size()) +
                                " values, the controls need " + std::to_string(dimension()));
  }
  const Eigen::VectorXd w = weights(t);
  const Eigen::Map<const Eigen::MatrixXd> coefficients(decision.data(), n, kInputDim);
  return coefficients.transpose() * w;
}

double ControlBasis::energy(const Eigen::VectorXd& decision) const {
  const int n = coefficients_per_input();
  if (decision.size() != dimension()) {
    throw std::invalid_argument("decision vector has " + std::to_string(decision.size()) +
                                " values, the controls need " + std::to_string(dimension()));
  }
  const Eigen::Map<const Eigen::MatrixXd> coefficients(decision.data(), n, kInputDim);
  return (coefficients.transpose() * gram() * coefficients).trace();
}

namespace {

void check_duration(double duration) {
  if (!std::isfinite(duration) || duration <= 0.0) {
    throw std::invalid_argument("control duration T must be a finite number > 0, got " +
                                std::to_string(duration));
  }
}

// T·x for the tridiagonal (N+1)×(N+1) matrix T that sums, over the intervals, the 2×2 block
// [diagonal, off_diagonal; off_diagonal, diagonal] placed at the interval's two knots. O(N·cols).
Eigen::MatrixXd tridiagonal_times(int intervals, double diagonal, double off_diagonal,
                                  const Eigen::MatrixXd& x) {
  Eigen::MatrixXd out(x.rows(), x.cols());
  for (int r = 0; r <= intervals; ++r) {
    const double own = (r == 0 || r == intervals) ? diagonal : 2.0 * diagonal;
    out.row(r) = own * x.row(r);
    if (r > 0) out.row(r) += off_diagonal * x.row(r - 1);
    if (r < intervals) out.row(r) += off_diagonal * x.row(r + 1);
  }
  return out;
}

}  // namespace

// [SECTION] Natural cubic spline

CubicSplineBasis::CubicSplineBasis(double duration, int intervals, bool zero_ends)
    : duration_(duration), intervals_(intervals), zero_ends_(zero_ends) {
  check_duration(duration);
  if (intervals < 2 || intervals > kMaxSplineIntervals) {
    throw std::invalid_argument("spline needs N in [2, " + std::to_string(kMaxSplineIntervals) +
                                "] intervals, got " + std::to_string(intervals));
  }
  const int knots = intervals + 1;
  const double h = duration / intervals;
  // Second derivatives M of the cardinal natural spline of each knot: M_0 = M_N = 0 and
  // M_{i−1} + 4 M_i + M_{i+1} = 6 (y_{i−1} − 2 y_i + y_{i+1}) / h² inside (Thomas algorithm).
  second_derivatives_ = Eigen::MatrixXd::Zero(knots, knots);  // (cardinal k, knot i)
  const int inner = intervals - 1;
  Eigen::VectorXd c_prime(inner);
  Eigen::VectorXd d_prime(inner);
  for (int k = 0; k < knots; ++k) {
    for (int i = 0; i < inner; ++i) {
      const int node = i + 1;
      const double rhs = 6.0 / (h * h) *
                         ((node - 1 == k ? 1.0 : 0.0) - 2.0 * (node == k ? 1.0 : 0.0) +
                          (node + 1 == k ? 1.0 : 0.0));
      const double denom = i == 0 ? 4.0 : 4.0 - c_prime[i - 1];
      c_prime[i] = 1.0 / denom;
      d_prime[i] = (rhs - (i == 0 ? 0.0 : d_prime[i - 1])) / denom;
    }
    for (int i = inner - 1; i >= 0; --i) {
      const double next = i + 1 < inner ? second_derivatives_(k, i + 2) : 0.0;
      second_derivatives_(k, i + 1) = d_prime[i] - c_prime[i] * next;
    }
  }
  // Exact Gram matrix. On interval i, with b = (t − t_i)/h and a = 1 − b, the weight of knot k is
  //   w_k = δ_ki a + δ_k,i+1 b + M_ki h²/6 (a³ − a) + M_k,i+1 h²/6 (b³ − b),
  // so ∫ w_k w_l over the interval is h times a bilinear form in these four local coefficients
  // whose entries are rational: ∫a² = 1/3, ∫ab = 1/6, ∫a(a³−a) = −2/15, ∫a(b³−b) = −7/60,
  // ∫(a³−a)² = 8/105, ∫(a³−a)(b³−b) = 31/420 (Beta integrals over [0, 1]). Summed over the
  // intervals: G = h (H₀ + H₁ Sᵀ + S H₁ + S H₂ Sᵀ), S = second_derivatives_, H₀, H₁, H₂ the
  // tridiagonal sums of these 2×2 blocks (symmetric, so S H₁ = (H₁ Sᵀ)ᵀ).
  const double h2 = h * h;
  const Eigen::MatrixXd& s = second_derivatives_;
  const Eigen::MatrixXd st = s.transpose();
  const Eigen::MatrixXd cross = tridiagonal_times(intervals, -h2 / 45.0, -7.0 * h2 / 360.0, st);
  Eigen::MatrixXd full =
      tridiagonal_times(intervals, 1.0 / 3.0, 1.0 / 6.0, Eigen::MatrixXd::Identity(knots, knots));
  full += cross + cross.transpose();
  full.noalias() +=
      s * tridiagonal_times(intervals, 2.0 * h2 * h2 / 945.0, 31.0 * h2 * h2 / 15120.0, st);
  full *= h;
  const int first = zero_ends ? 1 : 0;
  const int n = coefficients_per_input();
  gram_ = full.block(first, first, n, n);
  // Symmetric in exact arithmetic; make it so in floating point too.
  gram_ = 0.5 * (gram_ + gram_.transpose()).eval();
}

int CubicSplineBasis::coefficients_per_input() const {
  return zero_ends_ ? intervals_ - 1 : intervals_ + 1;
}

void CubicSplineBasis::weights(double t, double* out) const {
  const double h = duration_ / intervals_;
  const double tc = std::clamp(t, 0.0, duration_);
  const int i = std::min(static_cast<int>(tc / h), intervals_ - 1);
  const double b = (tc - i * h) / h;  // weight of the right knot
  const double a = 1.0 - b;
  const double ca = (a * a * a - a) * h * h / 6.0;
  const double cb = (b * b * b - b) * h * h / 6.0;
  const int first = zero_ends_ ? 1 : 0;
  const int n = coefficients_per_input();
  for (int j = 0; j < n; ++j) {
    const int k = first + j;
    double value = ca * second_derivatives_(k, i) + cb * second_derivatives_(k, i + 1);
    if (k == i) value += a;
    if (k == i + 1) value += b;
    out[j] = value;
  }
}

std::unique_ptr<ControlBasis> CubicSplineBasis::clone() const {
  return std::make_unique<CubicSplineBasis>(*this);
}

Eigen::VectorXd CubicSplineBasis::stored_values(const Eigen::VectorXd& free) const {
  if (free.size() != coefficients_per_input()) {
    throw std::invalid_argument("expected " + std::to_string(coefficients_per_input()) +
                                " free knot values, got " + std::to_string(free.size()));
  }
  if (!zero_ends_) return free;
  Eigen::VectorXd all = Eigen::VectorXd::Zero(intervals_ + 1);
  all.segment(1, intervals_ - 1) = free;
  return all;
}

Eigen::VectorXd CubicSplineBasis::free_values(const Eigen::VectorXd& knots) const {
  if (knots.size() != intervals_ + 1) {
    throw std::invalid_argument("expected " + std::to_string(intervals_ + 1) +
                                " knot values, got " + std::to_string(knots.size()));
  }
  if (!zero_ends_) return knots;
  return knots.segment(1, intervals_ - 1);
}

// [SECTION] Fourier

FourierBasis::FourierBasis(double duration, int harmonics)
    : duration_(duration), harmonics_(harmonics) {
  check_duration(duration);
  if (harmonics < 0 || harmonics > kMaxFourierHarmonics) {
    throw std::invalid_argument("Fourier basis needs K in [0, " +
                                std::to_string(kMaxFourierHarmonics) + "] harmonics, got " +
                                std::to_string(harmonics));
  }
  // The functions 1, cos(2πkt/T), sin(2πkt/T) are orthogonal on [0, T].
  const int n = coefficients_per_input();
  gram_ = Eigen::MatrixXd::Zero(n, n);
  gram_(0, 0) = duration;
  for (int j = 1; j < n; ++j) gram_(j, j) = duration / 2.0;
}

void FourierBasis::weights(double t, double* out) const {
  const double tc = std::clamp(t, 0.0, duration_);
  out[0] = 1.0;
  for (int k = 1; k <= harmonics_; ++k) {
    const double angle = 2.0 * kPi * k * tc / duration_;
    out[2 * k - 1] = std::cos(angle);
    out[2 * k] = std::sin(angle);
  }
}

Eigen::VectorXd FourierBasis::free_values(const Eigen::VectorXd& stored) const {
  if (stored.size() != coefficients_per_input()) {
    throw std::invalid_argument("expected " + std::to_string(coefficients_per_input()) +
                                " Fourier coefficients, got " + std::to_string(stored.size()));
  }
  return stored;
}

Eigen::VectorXd FourierBasis::stored_values(const Eigen::VectorXd& free) const {
  return free_values(free);  // the same values, checked the same way
}

std::unique_ptr<ControlBasis> FourierBasis::clone() const {
  return std::make_unique<FourierBasis>(*this);
}

// [SECTION] Time rescaling

namespace {

bool same_shape(const ControlBasis& a, const ControlBasis& b) {
  if (a.kind() != b.kind() || a.coefficients_per_input() != b.coefficients_per_input()) {
    return false;
  }
  if (a.kind() == BasisKind::kSpline) {
    const auto& sa = static_cast<const CubicSplineBasis&>(a);
    const auto& sb = static_cast<const CubicSplineBasis&>(b);
    return sa.intervals() == sb.intervals() && sa.zero_ends() == sb.zero_ends();
  }
  return static_cast<const FourierBasis&>(a).harmonics() ==
         static_cast<const FourierBasis&>(b).harmonics();
}

}  // namespace

Eigen::VectorXd rescale_in_time(const ControlBasis& from, const ControlBasis& to,
                                const Eigen::VectorXd& decision) {
  if (!same_shape(from, to)) {
    throw std::invalid_argument(
        "time rescaling maps controls between bases of one kind and size only");
  }
  if (decision.size() != from.dimension()) {
    throw std::invalid_argument("decision vector has " + std::to_string(decision.size()) +
                                " values, the controls need " + std::to_string(from.dimension()));
  }
  const double ratio = from.duration() / to.duration();
  return (ratio * ratio) * decision;
}

}  // namespace felis
