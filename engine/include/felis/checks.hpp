// Small helpers for settings validation: a number as users read it in a message, and a check that
// throws std::invalid_argument with that message. Shared by the engine's and the polish's settings.
#pragma once

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace felis {

// "%g": 0.729, 1e+10, nan, inf.
inline std::string format_number(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

inline void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

// "NAME must be a finite number >= 0, got VALUE" unless value is finite and at least zero.
inline void require_finite_nonnegative(double value, const std::string& name) {
  require(std::isfinite(value) && value >= 0.0,
          name + " must be a finite number >= 0, got " + format_number(value));
}

}  // namespace felis
