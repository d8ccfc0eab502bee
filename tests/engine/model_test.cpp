// MODEL.md's three checks (zero angular momentum, kinetic energy from the metric, power balance)
// on random states and along simulated trajectories, and the domain check.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <unsupported/Eigen/AutoDiff>

#include "felis/geometry.hpp"
#include "felis/integrate.hpp"
#include "felis/model.hpp"

namespace felis {
namespace {

State random_state(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> bend(0.2, kPi - 0.2), angle(-kPi, kPi), pitch(-1.2, 1.2),
      rate(-3.0, 3.0);
  State x;
  x << bend(rng), angle(rng), angle(rng), angle(rng), angle(rng), pitch(rng), rate(rng), rate(rng),
      rate(rng);
  return x;
}

// Body angular velocity Ω of the frame from the Euler-angle rates (Rᵀ Ṙ = [Ω]×), by
// differentiating R(χ) along χ̇ = (f1, f2, f3) with forward-mode AD: independent of MODEL.md's Ω.
Eigen::Vector3d omega_from_euler_rates(const State& x, const State& dx) {
  using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
  const auto rot = [](int axis, const Ad& angle) {
    Eigen::Matrix<Ad, 3, 3> r = Eigen::Matrix<Ad, 3, 3>::Identity();
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    r(i, i) = cos(angle);
    r(i, j) = -sin(angle);
    r(j, i) = sin(angle);
    r(j, j) = cos(angle);
    return r;
  };
  Ad chi[3];
  for (int k = 0; k < 3; ++k)
    chi[k] = Ad(x[kEuler1 + k], Eigen::Matrix<double, 1, 1>(dx[kEuler1 + k]));
  const Eigen::Matrix<Ad, 3, 3> r = rot(1, chi[1]) * rot(2, chi[2]) * rot(0, chi[0]);
  Eigen::Matrix3d value, rate;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      value(i, j) = r(i, j).value();
      rate(i, j) = r(i, j).derivatives()[0];
    }
  const Eigen::Matrix3d skew = value.transpose() * rate;
  return {skew(2, 1), skew(0, 2), skew(1, 0)};
}

const ModelParams kPaper{};

TEST(ModelCheck, ZeroAngularMomentumOnRandomStates) {
  std::mt19937_64 rng(7);
  const BodyDimensions dims = dimensions_for(kPaper);
  for (int trial = 0; trial < 200; ++trial) {
    const State x = random_state(rng);
    const State dx = tksm_rhs(kPaper, x, Input::Zero());
    const Eigen::Vector3d omega = omega_from_euler_rates(x, dx);
    EXPECT_LT((omega - frame_angular_velocity(kPaper, x)).norm(), 1e-12);
    const RigidBodyQuantities q = rigid_body_quantities(kPaper, dims, x, omega);
    EXPECT_LT(q.angular_momentum.norm(), 1e-12) << "state " << x.transpose();
  }
}

TEST(ModelCheck, AngularMomentumIsNotZeroForAWrongFrameRate) {
  // The check is sensitive: flipping the sign of Ω's e3 part (a wrong twist sign) breaks it.
  std::mt19937_64 rng(8);
  const BodyDimensions dims = dimensions_for(kPaper);
  const State x = random_state(rng);
  Eigen::Vector3d omega = frame_angular_velocity(kPaper, x);
  omega[2] = -omega[2];
  EXPECT_GT(rigid_body_quantities(kPaper, dims, x, omega).angular_momentum.norm(), 1e-3);
}

TEST(ModelCheck, KineticEnergyEqualsMetricForm) {
  std::mt19937_64 rng(9);
  const BodyDimensions dims = dimensions_for(kPaper);
  for (int trial = 0; trial < 200; ++trial) {
    const State x = random_state(rng);
    const RigidBodyQuantities q =
        rigid_body_quantities(kPaper, dims, x, frame_angular_velocity(kPaper, x));
    const double metric = kinetic_energy_from_metric(kPaper, x);
    EXPECT_NEAR(q.kinetic_energy, metric, 1e-11 * std::max(1.0, metric));
  }
}

TEST(ModelCheck, PowerBalanceOnRandomStates) {
  // d/dt KE along ẋ = f(x, u) equals u1 ψ̇ + u2 θ̇1 + u3 θ̇2; derivative by forward-mode AD.
  using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, kStateDim, 1>>;
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> torque(-5, 5);
  for (int trial = 0; trial < 200; ++trial) {
    const State x = random_state(rng);
    const Input u(torque(rng), torque(rng), torque(rng));
    const State dx = tksm_rhs(kPaper, x, u);
    Ad bend(x[kBend], kStateDim, kBend);
    const Ad s = sin(bend / 2), c = cos(bend / 2);
    const double nu = kPaper.inertia_ratio, lambda = kPaper.mass_ratio, i1 = kPaper.inertia;
    const Ad a = c * c + nu * s * s, b = (1 + lambda) * s * s + nu * c * c;
    const Ad rate0(x[kBendRate], kStateDim, kBendRate),
        rate1(x[kMeanTwistRate], kStateDim, kMeanTwistRate),
        rate2(x[kDiffTwistRate], kStateDim, kDiffTwistRate);
    const Ad ke = 0.5 * (i1 * (1 + lambda * c * c) / 2 * rate0 * rate0 +
                         2 * nu * i1 * c * c / a * rate1 * rate1 +
                         2 * nu * i1 * (1 + lambda) * s * s / b * rate2 * rate2);
    const double ke_rate = ke.derivatives().dot(dx);
    const double power = u[0] * x[kBendRate] + u[1] * dx[kTwistFront] + u[2] * dx[kTwistRear];
    EXPECT_NEAR(ke_rate, power, 1e-10 * std::max(1.0, std::abs(power)));
  }
}

TEST(ModelCheck, IdentitiesAlongASimulatedTrajectory) {
  const BodyDimensions dims = dimensions_for(kPaper);
  State x0 = State::Zero();
  x0[kBend] = 7 * kPi / 12;
  const InputFunction u = [](double t) {
    return Input(3 * std::sin(2.1 * t), -2 * std::cos(1.3 * t) + 1, 1.5 * std::sin(3.7 * t + 0.4));
  };
  const Trajectory traj = integrate_rk4(kPaper, x0, 2.5, 0.001, u);
  ASSERT_TRUE(traj.completed());
  double work = 0.0;
  for (size_t k = 0; k < traj.states.size(); ++k) {
    const State& x = traj.states[k];
    const State dx = tksm_rhs(kPaper, x, traj.inputs[k]);
    const Eigen::Vector3d omega = omega_from_euler_rates(x, dx);
    EXPECT_LT(rigid_body_quantities(kPaper, dims, x, omega).angular_momentum.norm(), 1e-11);
    if (k > 0) {  // trapezoid rule on the power; the exact integral differs by O(h²)
      const State dxp = tksm_rhs(kPaper, traj.states[k - 1], traj.inputs[k - 1]);
      const auto power = [](const Input& uu, const State& xx, const State& d) {
        return uu[0] * xx[kBendRate] + uu[1] * d[kTwistFront] + uu[2] * d[kTwistRear];
      };
      work += 0.5 * (traj.time[k] - traj.time[k - 1]) *
              (power(traj.inputs[k], x, dx) + power(traj.inputs[k - 1], traj.states[k - 1], dxp));
    }
  }
  const double ke_change = kinetic_energy_from_metric(kPaper, traj.final_state()) -
                           kinetic_energy_from_metric(kPaper, x0);
  EXPECT_NEAR(ke_change, work, 1e-5 * std::max(1.0, std::abs(work)));
}

TEST(Domain, ReportsEachBound) {
  State x = State::Zero();
  x[kBend] = 1.0;
  EXPECT_FALSE(check_domain(x, 0.0).has_value());
  x[kBend] = 0.0;
  EXPECT_EQ(check_domain(x, 1.5)->bound, DomainBound::kBendAtZero);
  EXPECT_EQ(check_domain(x, 1.5)->time, 1.5);
  x[kBend] = kPi;
  EXPECT_EQ(check_domain(x, 0.0)->bound, DomainBound::kBendAtPi);
  x[kBend] = 1.0;
  x[kEuler3] = -kPi / 2;
  EXPECT_EQ(check_domain(x, 0.0)->bound, DomainBound::kGimbalLock);
  x[kEuler3] = 0.0;
  x[kDiffTwistRate] = std::nan("");
  const auto v = check_domain(x, 0.0);
  EXPECT_EQ(v->bound, DomainBound::kNonFinite);
  EXPECT_EQ(v->component, kDiffTwistRate);
  EXPECT_NE(v->message().find("phi2_dot"), std::string::npos);
}

TEST(Domain, ParametersAreValidatedByName) {
  ModelParams p;
  p.inertia_ratio = -1;
  try {
    validate(p);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nu"), std::string::npos);
  }
  p = ModelParams{};
  p.mass_ratio = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validate(p), std::invalid_argument);
}

}  // namespace
}  // namespace felis
