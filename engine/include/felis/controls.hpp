// Control parametrisations (MODEL.md "Controls"): a decision vector of free coefficients maps
// linearly to the three joint torques u(t). Natural cubic splines (the paper's method) and a
// Fourier basis (the comparison of Sec. V.B) implement one interface.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "felis/model.hpp"

namespace felis {

enum class BasisKind { kSpline, kFourier };

// Largest sizes accepted, so that a typo cannot ask for gigabytes: the spline keeps an
// (N+1)×(N+1) table of second derivatives.
inline constexpr int kMaxSplineIntervals = 1000;
inline constexpr int kMaxFourierHarmonics = 500;

// Every basis here is linear: u_j(t) = Σ_k w_k(t) c_{j,k}, with the same n =
// coefficients_per_input() weights for each of the three inputs. The decision vector stacks the
// inputs' coefficients: [c_{1,0..n-1}, c_{2,0..n-1}, c_{3,0..n-1}].
class ControlBasis {
 public:
  virtual ~ControlBasis() = default;

  [[nodiscard]] virtual BasisKind kind() const = 0;
  [[nodiscard]] virtual double duration() const = 0;  // T [s]
  [[nodiscard]] virtual int coefficients_per_input() const = 0;
  [[nodiscard]] int dimension() const { return kInputDim * coefficients_per_input(); }

  // The values a session stores per input (a spline's N+1 knot values, fixed ends included) and
  // the map between them and one input's free coefficients. Throw on a wrong size.
  [[nodiscard]] virtual int values_per_input() const = 0;
  [[nodiscard]] virtual Eigen::VectorXd free_values(const Eigen::VectorXd& stored) const = 0;
  [[nodiscard]] virtual Eigen::VectorXd stored_values(const Eigen::VectorXd& free) const = 0;

  // The n weights at time t ∈ [0, T] (t is clamped to [0, T]).
  virtual void weights(double t, double* out) const = 0;
  [[nodiscard]] Eigen::VectorXd weights(double t) const;

  // Gram matrix G_kl = ∫_0^T w_k w_l dt, exact: the energy ∫u·u dt = Σ_j c_jᵀ G c_j.
  [[nodiscard]] virtual const Eigen::MatrixXd& gram() const = 0;

  // u(t) for a decision vector of size dimension().
  [[nodiscard]] Input evaluate(const Eigen::VectorXd& decision, double t) const;
  // ∫_0^T u·u dt in closed form.
  [[nodiscard]] double energy(const Eigen::VectorXd& decision) const;

  [[nodiscard]] virtual std::unique_ptr<ControlBasis> clone() const = 0;
};

// Natural cubic spline per input through N+1 uniform knots t_k = kT/N with S'' = 0 at both ends.
// With zero_ends (the paper's choice) the end knot values are fixed at 0 and the N−1 interior
// values are free; otherwise all N+1 knot values are free. Requires N ≥ 2 and T > 0 (throws
// otherwise).
class CubicSplineBasis final : public ControlBasis {
 public:
  CubicSplineBasis(double duration, int intervals, bool zero_ends);

  [[nodiscard]] BasisKind kind() const override { return BasisKind::kSpline; }
  [[nodiscard]] double duration() const override { return duration_; }
  [[nodiscard]] int coefficients_per_input() const override;
  using ControlBasis::weights;
  void weights(double t, double* out) const override;
  [[nodiscard]] const Eigen::MatrixXd& gram() const override { return gram_; }
  [[nodiscard]] std::unique_ptr<ControlBasis> clone() const override;

  [[nodiscard]] int intervals() const { return intervals_; }
  [[nodiscard]] bool zero_ends() const { return zero_ends_; }
  [[nodiscard]] double knot_time(int k) const { return duration_ * k / intervals_; }
  // N + 1: all knot values, fixed ends included.
  [[nodiscard]] int values_per_input() const override { return intervals_ + 1; }
  // The free coefficients from N+1 knot values (ends dropped if fixed).
  [[nodiscard]] Eigen::VectorXd free_values(const Eigen::VectorXd& knot_values) const override;
  // The inverse: all N+1 knot values from the free ones (zeros at the ends if fixed).
  [[nodiscard]] Eigen::VectorXd stored_values(const Eigen::VectorXd& free_values) const override;

 private:
  double duration_;
  int intervals_;
  bool zero_ends_;
  // Entry (k, i): the second derivative at knot i of the cardinal natural spline of knot k, so
  // that the weights at a time read two contiguous columns.
  Eigen::MatrixXd second_derivatives_;
  Eigen::MatrixXd gram_;
};

// u_j(t) = a_j0 + Σ_{k=1..K} (a_jk cos(2πkt/T) + b_jk sin(2πkt/T)), coefficients ordered
// [a_0, a_1, b_1, …, a_K, b_K]. Requires 0 ≤ K ≤ kMaxFourierHarmonics and T > 0.
class FourierBasis final : public ControlBasis {
 public:
  FourierBasis(double duration, int harmonics);

  [[nodiscard]] BasisKind kind() const override { return BasisKind::kFourier; }
  [[nodiscard]] double duration() const override { return duration_; }
  [[nodiscard]] int coefficients_per_input() const override { return 2 * harmonics_ + 1; }
  // Every coefficient is free: the stored values are the free ones.
  [[nodiscard]] int values_per_input() const override { return coefficients_per_input(); }
  [[nodiscard]] Eigen::VectorXd free_values(const Eigen::VectorXd& stored) const override;
  [[nodiscard]] Eigen::VectorXd stored_values(const Eigen::VectorXd& free) const override;
  using ControlBasis::weights;
  void weights(double t, double* out) const override;
  [[nodiscard]] const Eigen::MatrixXd& gram() const override { return gram_; }
  [[nodiscard]] std::unique_ptr<ControlBasis> clone() const override;

  [[nodiscard]] int harmonics() const { return harmonics_; }

 private:
  double duration_;
  int harmonics_;
  Eigen::MatrixXd gram_;
};

// Time rescaling (MODEL.md: free-fall attitude control has no potential and no drift, so a flip
// run α = T/T0 times slower is again a flip): u_T(t) = (T0/T)² u_T0(t·T0/T). Both bases' weights
// depend on t/T alone (the spline's knots move with T), so the map is exact on the coefficients:
// the decision vector for `to` is (T0/T)² times the one for `from`. The energy scales by
// (T0/T)³. Throws std::invalid_argument unless the two bases are of one kind and size (a spline's
// N and ends, a Fourier basis's K).
[[nodiscard]] Eigen::VectorXd rescale_in_time(const ControlBasis& from, const ControlBasis& to,
                                              const Eigen::VectorXd& decision);

}  // namespace felis
