// The trajectory's CSV text (trajectory_csv.hpp).
#include "felis/trajectory_csv.hpp"

#include <cstdio>

#include "felis/tksm_rhs.hpp"

namespace felis {

namespace {

void append_number(std::string& out, double value, bool comma) {
  char text[32];
  const int n = std::snprintf(text, sizeof text, comma ? ",%.17g" : "%.17g", value);
  out.append(text, static_cast<std::size_t>(n));
}

}  // namespace

std::string trajectory_csv(const Trajectory& trajectory) {
  std::string csv = "t";
  for (const char* name : kStateNames) {
    csv += ',';
    csv += name;
  }
  for (const char* name : kInputNames) {
    csv += ',';
    csv += name;
  }
  csv += '\n';
  // A row is at most 13 numbers of 24 characters ("%.17g"), 12 commas and a newline: reserving that
  // keeps a million-sample CSV (at most 325 MB) from doubling its buffer on the way.
  constexpr std::size_t kMaxRowBytes = (1 + kStateDim + kInputDim) * 25;
  csv.reserve(csv.size() + trajectory.time.size() * kMaxRowBytes);
  for (std::size_t k = 0; k < trajectory.time.size(); ++k) {
    append_number(csv, trajectory.time[k], false);
    for (int i = 0; i < kStateDim; ++i) append_number(csv, trajectory.states[k][i], true);
    for (int i = 0; i < kInputDim; ++i) append_number(csv, trajectory.inputs[k][i], true);
    csv += '\n';
  }
  return csv;
}

}  // namespace felis
