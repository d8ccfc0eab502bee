// The stored run's polish part in the session format ("result.polish"), read by format_read.cpp
// and written by format_write.cpp. Private to the library.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "json_reader.hpp"

namespace felis::detail {

// The upper bound of a stored count that is read into an int (rounds, targets, units).
inline constexpr std::int64_t kMaxInt = std::numeric_limits<int>::max();

// A vector as a JSON array of numbers.
inline Json vector_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.begin(), v.end());
}

Json polish_record_json(const PolishRecord& record);
PolishRecord read_polish_record(const Json& node, const std::string& path, const Reader& reader);
Json mlsl_state_json(const MlslState& state);  // "result.mlsl" (format_mlsl.cpp)
MlslState read_mlsl_state(const Json& node, const std::string& path, const Reader& reader);

}  // namespace felis::detail
