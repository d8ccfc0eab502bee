// Small helpers for settings validation: a number as users read it in a message, and a check that
// throws std::invalid_argument with that message. Shared by the engine's and the polish's settings.
#pragma once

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

}  // namespace felis
