// The Twisted Kane–Scher model (TKSM) of two identical cylinders with zero angular momentum:
// parameters, state layout, the state equation (paper eq. 5 completed by MODEL.md) and its domain.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include "felis/tksm_rhs.hpp"

namespace felis {

using State = Eigen::Matrix<double, kStateDim, 1>;
using Input = Eigen::Matrix<double, kInputDim, 1>;

// Throws std::invalid_argument naming the offending parameter when a value is not finite and > 0.
void validate(const ModelParams& params);

inline State tksm_rhs(const ModelParams& p, const State& x, const Input& u) {
  State dx;
  tksm_rhs(p, x.data(), u.data(), dx.data());
  return dx;
}

// Which bound of the model's domain a state violates (MODEL.md "Domain").
enum class DomainBound { kNone, kBendAtZero, kBendAtPi, kGimbalLock, kNonFinite };

struct DomainViolation {
  DomainBound bound = DomainBound::kNone;
  double time = 0.0;   // [s] when it was first seen
  int component = -1;  // the state index that crossed or became non-finite
  double value = 0.0;  // its value then

  // e.g. "ψ (psi) reached 3.1416 ≥ π at t = 1.25 s".
  [[nodiscard]] std::string message() const;
};

// Returns the first violated bound of x (non-finite components first), or nullopt inside the
// domain.
std::optional<DomainViolation> check_domain(const State& x, double time);

}  // namespace felis
