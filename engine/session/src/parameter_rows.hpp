// The parameter table's rows and the small value helpers they share. Private to the library:
// parameters.cpp builds the model's, problem's and controls' rows, parameter_rows.cpp the
// optimiser's.
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include "felis/session/parameters.hpp"

namespace felis::parameter_rows {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline double as_real(const ParameterValue& v) {
  return std::get<double>(v);
}
inline int as_int(const ParameterValue& v) {
  return static_cast<int>(std::get<std::int64_t>(v));
}
inline bool as_bool(const ParameterValue& v) {
  return std::get<bool>(v);
}
inline std::optional<double> as_optional_real(const ParameterValue& v) {
  if (std::holds_alternative<std::monostate>(v)) return std::nullopt;
  return std::get<double>(v);
}
inline ParameterValue from_optional(const std::optional<double>& v) {
  if (!v) return std::monostate{};
  return *v;
}
inline ParameterValue integer(int v) {
  return static_cast<std::int64_t>(v);
}

// The optimiser's rows (paper Sec. IV, Table I, and the polish), appended to rows.
void add_optimizer_rows(std::vector<Parameter>& rows);
// mlsl's rows, optimizer.mlsl.* (parameter_rows_mlsl.cpp), appended to rows.
void add_mlsl_rows(std::vector<Parameter>& rows);

}  // namespace felis::parameter_rows
