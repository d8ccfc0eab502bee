// The one reader of typed values from JSON inside engine/session: every failure a SessionError at
// a JSON path, every unknown key answered with the nearest known one. Private to the library.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"

namespace felis::detail {

// A JSON value as a short quote for an error message.
std::string quote(const Json& value);
// nlohmann reads "-0" as a signed integer 0: it is the seed 0 like "0", not a negative number.
bool is_non_negative_integer(const Json& value);
// 1-based line and column of a byte offset.
std::pair<std::size_t, std::size_t> line_and_column(std::string_view text, std::size_t offset);

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw SessionError(source_, path, message);
  }
  const std::string& source() const { return source_; }

  double number(const Json& value, const std::string& path) const {
    if (!value.is_number()) fail(path, "expected a number, got " + quote(value));
    const double v = value.get<double>();
    if (!std::isfinite(v)) fail(path, "expected a finite number, got " + quote(value));
    return v;
  }

  // An integer in [low, high] (high defaults to the largest int64).
  std::int64_t integer(const Json& value, const std::string& path, std::int64_t low,
                       std::int64_t high = std::numeric_limits<std::int64_t>::max()) const {
    if (!value.is_number_integer() ||
        (value.is_number_unsigned() &&
         value.get<std::uint64_t>() >
             static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))) {
      fail(path, "expected an integer, got " + quote(value));
    }
    const auto v = value.get<std::int64_t>();
    if (v < low || v > high) {
      fail(path, (high == std::numeric_limits<std::int64_t>::max()
                      ? "expected an integer >= " + std::to_string(low)
                      : "expected an integer in [" + std::to_string(low) + ", " +
                            std::to_string(high) + "]") +
                     ", got " + quote(value));
    }
    return v;
  }

  bool boolean(const Json& value, const std::string& path) const {
    if (!value.is_boolean()) fail(path, "expected true or false, got " + quote(value));
    return value.get<bool>();
  }

  std::string text(const Json& value, const std::string& path) const {
    if (!value.is_string()) fail(path, "expected a string, got " + quote(value));
    return value.get<std::string>();
  }

  std::uint64_t unsigned_integer(const Json& value, const std::string& path) const {
    if (!is_non_negative_integer(value)) {
      fail(path, "expected an integer in [0, 2^64 - 1], got " + quote(value));
    }
    return value.get<std::uint64_t>();
  }

  const Json& object(const Json& value, const std::string& path) const {
    if (!value.is_object()) fail(path, "expected an object, got " + quote(value));
    return value;
  }

  std::vector<double> numbers(const Json& value, const std::string& path,
                              std::optional<std::size_t> size) const {
    if (!value.is_array()) fail(path, "expected an array of numbers, got " + quote(value));
    if (size && value.size() != *size) {
      fail(path, "expected an array of " + std::to_string(*size) + " numbers, got " +
                     std::to_string(value.size()));
    }
    std::vector<double> out;
    out.reserve(value.size());
    for (std::size_t i = 0; i < value.size(); ++i) {
      out.push_back(number(value[i], path + "/" + std::to_string(i)));
    }
    return out;
  }

  State state(const Json& value, const std::string& path) const {
    const std::vector<double> v = numbers(value, path, kStateDim);
    return Eigen::Map<const State>(v.data());
  }

  // Columns are the array's elements: a JSON array of `columns` arrays of `rows` numbers.
  Eigen::MatrixXd matrix(const Json& value, const std::string& path,
                         std::optional<std::size_t> columns,
                         std::optional<std::size_t> rows) const {
    if (!value.is_array() || value.empty()) {
      fail(path, "expected a non-empty array of arrays of numbers, got " + quote(value));
    }
    if (columns && value.size() != *columns) {
      fail(path,
           "expected " + std::to_string(*columns) + " arrays, got " + std::to_string(value.size()));
    }
    const std::size_t n_rows = rows ? *rows : (value[0].is_array() ? value[0].size() : 0);
    Eigen::MatrixXd out(static_cast<Eigen::Index>(n_rows), static_cast<Eigen::Index>(value.size()));
    for (std::size_t i = 0; i < value.size(); ++i) {
      const std::vector<double> column = numbers(value[i], path + "/" + std::to_string(i), n_rows);
      out.col(static_cast<Eigen::Index>(i)) = Eigen::Map<const Eigen::VectorXd>(
          column.data(), static_cast<Eigen::Index>(column.size()));
    }
    return out;
  }

  // Rejects keys of an object that are not among `known`, suggesting the nearest known one.
  void only_keys(const Json& value, const std::string& path,
                 const std::vector<std::string>& known) const {
    for (const auto& item : value.items()) {
      if (std::find(known.begin(), known.end(), item.key()) != known.end()) continue;
      const std::string suggestion = nearest_key(item.key(), known);
      fail(path + "/" + json_pointer_token(item.key()),
           "unknown key \"" + shortened(item.key()) + "\"" +
               (suggestion.empty() ? std::string(" (known here: ") + list(known) + ")"
                                   : " (did you mean \"" + suggestion + "\"?)"));
    }
  }

  void require_keys(const Json& value, const std::string& path,
                    const std::vector<std::string>& required) const {
    for (const std::string& key : required) {
      if (!value.contains(key)) fail(path + "/" + key, "missing");
    }
  }

 private:
  static std::string list(const std::vector<std::string>& keys) {
    std::string text;
    for (std::size_t i = 0; i < keys.size(); ++i) text += (i ? ", " : "") + keys[i];
    return text;
  }

  std::string source_;
};

}  // namespace felis::detail
