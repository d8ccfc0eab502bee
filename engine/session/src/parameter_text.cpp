// The checks and text conversions built on the parameter table: lookups, expectations, value
// checks, `--set key=value`, and the angle expressions x0 and xf accept.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "felis/pi_fraction.hpp"
#include "felis/session/parameters.hpp"

namespace felis {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Text for a range bound: multiples of π with small denominators are written as such.
std::string bound_text(double value) {
  if (value == kInf) return "∞";
  if (value == -kInf) return "-∞";
  if (const auto fraction = pi_fraction(value, 1e-12, 48)) return pi_fraction_text(*fraction);
  char buffer[32];
  if (value == std::round(value) && std::abs(value) < 1e15) {
    std::snprintf(buffer, sizeof buffer, "%.0f", value);
  } else {
    std::snprintf(buffer, sizeof buffer, "%g", value);
  }
  return buffer;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace

const Parameter* find_parameter(std::string_view key) {
  for (const Parameter& p : parameters()) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

std::string nearest_key(std::string_view key, const std::vector<std::string>& known) {
  const std::string wanted = lower(key);
  const std::size_t tolerance = std::max<std::size_t>(2, wanted.size() / 3);
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const std::string& candidate : known) {
    // The distance is at least the difference in length: a 10 MB key is compared with nothing
    // (its edit distance would take seconds).
    const std::size_t gap = wanted.size() > candidate.size() ? wanted.size() - candidate.size()
                                                             : candidate.size() - wanted.size();
    if (gap > tolerance) continue;
    const std::size_t d = edit_distance(wanted, lower(candidate));
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  return best_distance <= tolerance ? best : std::string{};
}

std::string Parameter::json_pointer() const {
  std::string pointer = "/" + key;
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  return pointer;
}

std::string Parameter::expectation() const {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) of a chain of + here.
  std::string range = low_open ? "(" : "[";
  range += bound_text(low);
  range += ", ";
  range += bound_text(high);
  range += high_open ? ")" : "]";
  std::string text;
  switch (type) {
    case ParameterType::kReal:
    case ParameterType::kAngle:
      if (low == -kInf && high == kInf) {
        text = "a finite number";
      } else {
        text = "a number in " + range;
      }
      if (type == ParameterType::kAngle) text += " (or an angle such as \"7pi/12\")";
      break;
    case ParameterType::kInteger:
      text = "an integer in " + range;
      break;
    case ParameterType::kBoolean:
      text = "true or false";
      break;
    case ParameterType::kChoice: {
      text = "one of:";
      for (std::size_t i = 0; i < choices.size(); ++i) {
        text += (i == 0 ? " \"" : ", \"") + choices[i] + "\"";
      }
      break;
    }
    case ParameterType::kSeed:
      text = "an integer in [0, 2^64 - 1]";
      break;
  }
  if (nullable) text += ", or null (off)";
  return text;
}

std::optional<std::string> check_value(const Parameter& p, const ParameterValue& value) {
  const std::string expected = "expected " + p.expectation();
  if (std::holds_alternative<std::monostate>(value)) {
    if (p.nullable) return std::nullopt;
    return expected;
  }
  auto in_range = [&](double v) {
    if (!std::isfinite(v)) return false;
    if (p.low_open ? !(v > p.low) : !(v >= p.low)) return false;
    if (p.high_open ? !(v < p.high) : !(v <= p.high)) return false;
    return true;
  };
  switch (p.type) {
    case ParameterType::kReal:
    case ParameterType::kAngle:
      if (!std::holds_alternative<double>(value) || !in_range(std::get<double>(value))) {
        return expected;
      }
      return std::nullopt;
    case ParameterType::kInteger:
      if (!std::holds_alternative<std::int64_t>(value) ||
          !in_range(static_cast<double>(std::get<std::int64_t>(value)))) {
        return expected;
      }
      return std::nullopt;
    case ParameterType::kBoolean:
      if (!std::holds_alternative<bool>(value)) return expected;
      return std::nullopt;
    case ParameterType::kChoice:
      if (!std::holds_alternative<std::string>(value) ||
          std::find(p.choices.begin(), p.choices.end(), std::get<std::string>(value)) ==
              p.choices.end()) {
        return expected;
      }
      return std::nullopt;
    case ParameterType::kSeed:
      if (!std::holds_alternative<std::uint64_t>(value)) return expected;
      return std::nullopt;
  }
  return expected;
}

ParameterValue parse_parameter_text(const Parameter& p, std::string_view text) {
  const std::string where = "--set " + p.key;
  auto fail = [&]() -> ParameterValue {
    throw SessionError("", where,
                       "expected " + p.expectation() + ", got \"" + shortened(text) + "\"");
  };
  ParameterValue value;
  if (p.nullable && (text == "null" || text == "off" || text == "none")) {
    value = std::monostate{};
  } else {
    switch (p.type) {
      case ParameterType::kReal:
      case ParameterType::kAngle: {
        std::optional<double> number;
        if (p.type == ParameterType::kAngle) {
          number = parse_angle(text);
        } else {
          double v = 0.0;
          const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
          if (ec == std::errc() && end == text.data() + text.size()) number = v;
        }
        if (!number) return fail();
        value = *number;
        break;
      }
      case ParameterType::kInteger: {
        std::int64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size()) return fail();
        value = v;
        break;
      }
      case ParameterType::kSeed: {
        std::uint64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size()) return fail();
        value = v;
        break;
      }
      case ParameterType::kBoolean:
        if (text == "true" || text == "1" || text == "on" || text == "yes") {
          value = true;
        } else if (text == "false" || text == "0" || text == "off" || text == "no") {
          value = false;
        } else {
          return fail();
        }
        break;
      case ParameterType::kChoice:
        value = std::string(text);
        break;
    }
  }
  if (check_value(p, value)) return fail();
  return value;
}

const Parameter& apply_setting(Session& session, std::string_view assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string_view::npos || equals == 0) {
    throw SessionError("", "--set " + std::string(assignment),
                       "expected key=value, e.g. problem.penalty=100");
  }
  const std::string_view key = assignment.substr(0, equals);
  const std::string_view text = assignment.substr(equals + 1);
  const Parameter* p = find_parameter(key);
  if (!p) {
    std::vector<std::string> keys;
    for (const Parameter& q : parameters()) keys.push_back(q.key);
    const std::string suggestion = nearest_key(key, keys);
    throw SessionError("", "--set " + std::string(key),
                       "unknown parameter" +
                           (suggestion.empty() ? std::string(" (felis optimize --help lists them)")
                                               : " (did you mean \"" + suggestion + "\"?)"));
  }
  const ParameterValue value = parse_parameter_text(*p, text);
  Session edited = session;
  // A stored swarm belongs to the old cost function; the caller decides whether that may go.
  if (p->resets_run) edited.result.reset();
  p->set(edited, value);
  try {
    validate_session(edited);
  } catch (const SessionError& e) {
    throw SessionError("", "--set " + p->key,
                       "the session is invalid with this value: " +
                           (e.path().empty() ? "" : e.path() + ": ") + e.message());
  }
  session = std::move(edited);
  return *p;
}

std::string format_value(const ParameterValue& value) {
  struct Visitor {
    std::string operator()(std::monostate) const { return "off"; }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(std::uint64_t v) const { return std::to_string(v); }
    std::string operator()(double v) const {
      // The shortest text that reads back exactly: plain digits from 1e-4 to 1e7 (100 is "100",
      // 150 "150" and 1000000 "1000000": the shortest %g wrote "1e+02", "1.5e+02", "1e+06"),
      // scientific outside (1e-12, 1e+09).
      char buffer[400];
      const double magnitude = std::abs(v);
      const bool plain = magnitude == 0.0 || (magnitude >= 1e-4 && magnitude <= 1e7);
      const auto [end, error] =
          std::to_chars(buffer, buffer + sizeof buffer, v,
                        plain ? std::chars_format::fixed : std::chars_format::scientific);
      if (error != std::errc()) return std::to_string(v);
      return std::string(buffer, end);
    }
    std::string operator()(const std::string& v) const { return v; }
  };
  return std::visit(Visitor{}, value);
}

// [SECTION] angles
std::optional<double> parse_angle(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) {
    text.remove_prefix(1);
  }
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
    text.remove_suffix(1);
  }
  double sign = 1.0;
  if (!text.empty() && (text.front() == '-' || text.front() == '+')) {
    sign = text.front() == '-' ? -1.0 : 1.0;
    text.remove_prefix(1);
  }
  auto starts_number = [](std::string_view t) {
    return !t.empty() && (std::isdigit(static_cast<unsigned char>(t.front())) || t.front() == '.');
  };
  auto read_number = [&](std::string_view& t) -> std::optional<double> {
    if (!starts_number(t)) return std::nullopt;
    double value = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (ec != std::errc()) return std::nullopt;
    t.remove_prefix(static_cast<std::size_t>(end - t.data()));
    return value;
  };
  auto read_pi = [](std::string_view& t) {
    for (std::string_view name : {std::string_view("pi"), std::string_view("\xCF\x80")}) {
      if (t.substr(0, name.size()) == name) {
        t.remove_prefix(name.size());
        return true;
      }
    }
    return false;
  };

  double value = 1.0;
  bool has_number = false;
  if (auto coefficient = read_number(text)) {
    value = *coefficient;
    has_number = true;
  }
  bool has_pi = false;
  if (has_number && !text.empty() && text.front() == '*') {
    text.remove_prefix(1);
    if (!read_pi(text)) return std::nullopt;
    has_pi = true;
  } else {
    has_pi = read_pi(text);
  }
  if (!has_number && !has_pi) return std::nullopt;
  if (has_pi) value *= kPi;
  if (!text.empty() && text.front() == '/') {
    text.remove_prefix(1);
    const auto denominator = read_number(text);
    if (!denominator || *denominator == 0.0) return std::nullopt;
    value /= *denominator;
  }
  if (!text.empty() || !std::isfinite(value)) return std::nullopt;
  return sign * value;
}

}  // namespace felis
