// The one table of a session's scalar parameters (STYLE.md #6): key, default, range, unit,
// tooltip and accessors. It drives the JSON session's validation, the CLI's `--set key=value` and
// the workbench's widgets, so the three never disagree.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "felis/session/session.hpp"

namespace felis {

enum class ParameterType {
  kReal,  // double; kAngle too, which also accepts "7pi/12"-style strings
  kAngle,
  kInteger,  // int
  kBoolean,
  kChoice,  // one of `choices`
  kSeed,    // 64-bit unsigned
};

// A parameter's value. std::monostate is "off" (JSON null) and only allowed when `nullable`.
using ParameterValue =
    std::variant<std::monostate, bool, std::int64_t, std::uint64_t, double, std::string>;

struct Parameter {
  std::string key;  // dotted path, e.g. "problem.penalty"; the JSON pointer is "/problem/penalty"
  ParameterType type = ParameterType::kReal;
  ParameterValue default_value;
  // Allowed range for numbers, each end open or closed. Integers use the same bounds.
  double low = 0.0;
  double high = 0.0;
  bool low_open = false;
  bool high_open = false;
  bool nullable = false;             // JSON null allowed: the feature is off
  std::vector<std::string> choices;  // kChoice only
  std::string unit;                  // "s", "rad", "" …
  std::string tooltip;               // one sentence for the UI and `--set` help
  // Changing it changes the cost function, its dimension or the random stream: a stored swarm
  // (and result) no longer belongs to the session.
  bool resets_run = false;
  ParameterValue (*get)(const Session&) = nullptr;
  // Stores an already validated value.
  void (*set)(Session&, const ParameterValue&) = nullptr;

  [[nodiscard]] std::string json_pointer() const;  // "/problem/penalty"
  // "a number in (0, π)", "an integer in [2, 1000]", "true or false", "one of: spline, fourier".
  [[nodiscard]] std::string expectation() const;
};

// All parameters, in the order the UI shows them.
std::span<const Parameter> parameters();
// nullptr when no parameter has this key.
const Parameter* find_parameter(std::string_view key);
// The known key nearest to a misspelt one (edit distance), or empty when none is close.
std::string nearest_key(std::string_view key, const std::vector<std::string>& known);

// nullopt when the value fits the parameter's type and range; otherwise what was expected, e.g.
// "expected a number in (0, π)".
std::optional<std::string> check_value(const Parameter& parameter, const ParameterValue& value);

// Parses command-line text ("0.5", "7pi/12", "true", "fourier", "off"/"null" when nullable) into
// a checked value; throws SessionError naming the key.
ParameterValue parse_parameter_text(const Parameter& parameter, std::string_view text);

// Applies "key=value" to a session (checked, then the session's cross-field checks). A parameter
// that resets_run also drops the session's result. Throws SessionError with path "--set key" and
// leaves the session unchanged then. Returns the parameter that was set.
const Parameter& apply_setting(Session& session, std::string_view assignment);

// Human text for a value: "0.729", "true", "spline", "off".
std::string format_value(const ParameterValue& value);

// Parses an angle: a JSON-style number or an expression "7pi/12", "-2pi", "pi", "5*pi/6",
// "0.5π". Returns nullopt when the text is not one of these.
std::optional<double> parse_angle(std::string_view text);

// The cross-field checks of a session over the table's ranges (T/dt an integer, coefficient
// counts, initial box, swarm fit, polish fit, …), each failure a SessionError at its JSON path.
// parse_session runs them; call again after editing a session in code.
void validate_session(const Session& session, const std::string& source_name = {});

}  // namespace felis
