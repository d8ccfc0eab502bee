// Parameter validation and the domain check of the TKSM (MODEL.md "Domain").
#include "felis/model.hpp"

#include <sleef.h>

#include <cstdio>
#include <stdexcept>

namespace felis {

void deterministic_sincos(double x, double* sin_out, double* cos_out) {
  const Sleef_double_2 r = Sleef_cinz_sincosd1_u35purec(x);
  *sin_out = r.x;
  *cos_out = r.y;
}

void validate(const ModelParams& params) {
  const auto check = [](double value, const char* name) {
    if (!std::isfinite(value) || value <= 0.0) {
      char buffer[160];
      std::snprintf(buffer, sizeof buffer, "%s must be a finite number > 0, got %g", name, value);
      throw std::invalid_argument(buffer);
    }
  };
  check(params.inertia, "I1 (inertia)");
  check(params.inertia_ratio, "nu (inertia_ratio)");
  check(params.mass_ratio, "lambda (mass_ratio)");
}

std::string DomainViolation::message() const {
  char buffer[200];
  const char* name = component >= 0 && component < kStateDim ? kStateNames[component] : "state";
  switch (bound) {
    case DomainBound::kNone:
      return "inside the domain";
    case DomainBound::kBendAtZero:
      std::snprintf(buffer, sizeof buffer, "psi reached %.6g <= 0 (bodies folded) at t = %.6g s",
                    value, time);
      break;
    case DomainBound::kBendAtPi:
      std::snprintf(buffer, sizeof buffer, "psi reached %.6g >= pi (robot straight) at t = %.6g s",
                    value, time);
      break;
    case DomainBound::kGimbalLock:
      std::snprintf(buffer, sizeof buffer,
                    "|chi3| reached %.6g >= pi/2 (Euler-angle gimbal lock) at t = %.6g s", value,
                    time);
      break;
    case DomainBound::kNonFinite:
      std::snprintf(buffer, sizeof buffer, "%s became non-finite (%g) at t = %.6g s", name, value,
                    time);
      break;
  }
  return buffer;
}

std::optional<DomainViolation> check_domain(const State& x, double time) {
  for (int i = 0; i < kStateDim; ++i) {
    if (!std::isfinite(x[i])) return DomainViolation{DomainBound::kNonFinite, time, i, x[i]};
  }
  if (x[kBend] <= 0.0) return DomainViolation{DomainBound::kBendAtZero, time, kBend, x[kBend]};
  if (x[kBend] >= kPi) return DomainViolation{DomainBound::kBendAtPi, time, kBend, x[kBend]};
  if (std::abs(x[kEuler3]) >= kPi / 2) {
    return DomainViolation{DomainBound::kGimbalLock, time, kEuler3, x[kEuler3]};
  }
  return std::nullopt;
}

}  // namespace felis
