// Session I/O: the "felis-session" JSON format (validated reading, stable writing, migration hook,
// atomic saving) and the engine objects a session describes.
// [SECTION] errors and small helpers   [SECTION] angles   [SECTION] reading
// [SECTION] writing   [SECTION] files   [SECTION] validation   [SECTION] engine objects
#include "felis/session.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

#include "felis/io/files.hpp"
#include "felis/io/png_text.hpp"
#include "felis/parameters.hpp"
#include "felis/polish_session.hpp"

namespace felis {

// [SECTION] errors and small helpers
namespace {

// A JSON value as a short quote for an error message.
std::string quote(const Json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

// nlohmann reads "-0" as a signed integer 0: it is the seed 0 like "0", not a negative number.
bool is_non_negative_integer(const Json& value) {
  return value.is_number_unsigned() ||
         (value.is_number_integer() && value.get<std::int64_t>() == 0);
}

int free_values_per_input(const ControlsConfig& c) {
  if (c.basis == BasisKind::kFourier) return 2 * c.harmonics + 1;
  return c.zero_ends ? c.intervals - 1 : c.intervals + 1;
}

}  // namespace

std::string json_pointer_token(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

int ControlsConfig::values_per_input() const {
  return basis == BasisKind::kFourier ? 2 * harmonics + 1 : intervals + 1;
}

Session::Session() {
  for (auto& values : controls.coefficients) values.assign(controls.values_per_input(), 0.0);
}

const std::vector<std::string>& optimizer_methods() {
  // A constant list, built once on first use; the one place that names the methods.
  static const std::vector<std::string> methods = {"pso", "polish", "pso+polish"};
  return methods;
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

// [SECTION] reading
namespace {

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

  std::int64_t integer(const Json& value, const std::string& path, std::int64_t low) const {
    if (!value.is_number_integer() ||
        (value.is_number_unsigned() &&
         value.get<std::uint64_t>() >
             static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))) {
      fail(path, "expected an integer, got " + quote(value));
    }
    const auto v = value.get<std::int64_t>();
    if (v < low)
      fail(path, "expected an integer >= " + std::to_string(low) + ", got " + quote(value));
    return v;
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

// Keys the format defines besides the parameter table, by the object that holds them.
std::vector<std::string> extra_keys(const std::string& pointer) {
  if (pointer.empty()) return {"format", "version", "description", "result", "ui"};
  if (pointer == "/controls") return {"knots", "coefficients"};
  if (pointer == "/optimizer") return {"polish"};
  return {};
}

bool is_special_leaf(const std::string& pointer) {
  for (const char* leaf : {"/format", "/version", "/description", "/result", "/ui",
                           "/controls/knots", "/controls/coefficients", "/optimizer/polish"}) {
    if (pointer == leaf) return true;
  }
  return false;
}

bool is_parameter_leaf(const std::string& pointer) {
  for (const Parameter& p : parameters()) {
    if (p.json_pointer() == pointer) return true;
  }
  return false;
}

// The next path tokens below `pointer`, in table order.
std::vector<std::string> known_children(const std::string& pointer) {
  std::vector<std::string> out;
  auto add = [&](const std::string& token) {
    if (std::find(out.begin(), out.end(), token) == out.end()) out.push_back(token);
  };
  const std::string prefix = pointer + "/";
  for (const Parameter& p : parameters()) {
    const std::string full = p.json_pointer();
    if (full.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = full.substr(prefix.size());
    add(rest.substr(0, rest.find('/')));
  }
  for (const std::string& extra : extra_keys(pointer)) add(extra);
  return out;
}

bool all_digits(const std::vector<std::string>& tokens) {
  return !tokens.empty() && std::all_of(tokens.begin(), tokens.end(), [](const std::string& t) {
    return !t.empty() &&
           std::all_of(t.begin(), t.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
  });
}

// Objects have only known keys, fixed-size arrays the right length: the shape the table implies.
void check_shape(const Json& node, const std::string& pointer, const Reader& reader) {
  const std::vector<std::string> children = known_children(pointer);
  if (all_digits(children)) {
    if (!node.is_array()) {
      reader.fail(pointer, "expected an array of " + std::to_string(children.size()) +
                               " numbers, got " + quote(node));
    }
    if (node.size() != children.size()) {
      reader.fail(pointer, "expected an array of " + std::to_string(children.size()) +
                               " numbers, got " + std::to_string(node.size()));
    }
    return;
  }
  reader.object(node, pointer);
  reader.only_keys(node, pointer, children);
  for (const auto& item : node.items()) {
    const std::string child = pointer + "/" + json_pointer_token(item.key());
    if (is_special_leaf(child) || is_parameter_leaf(child)) continue;
    check_shape(item.value(), child, reader);
  }
}

ParameterValue read_parameter(const Parameter& p, const Json& value, const std::string& path,
                              const Reader& reader) {
  const std::string expected = "expected " + p.expectation() + ", got " + quote(value);
  if (value.is_null()) {
    if (p.nullable) return std::monostate{};
    reader.fail(path, expected);
  }
  switch (p.type) {
    case ParameterType::kReal:
    case ParameterType::kAngle: {
      if (p.type == ParameterType::kAngle && value.is_string()) {
        const auto angle = parse_angle(value.get<std::string>());
        if (!angle) reader.fail(path, expected);
        return *angle;
      }
      if (!value.is_number()) reader.fail(path, expected);
      const double v = value.get<double>();
      if (!std::isfinite(v)) reader.fail(path, "expected a finite number, got " + quote(value));
      return v;
    }
    case ParameterType::kInteger:
      if (!value.is_number_integer() ||
          (value.is_number_unsigned() &&
           value.get<std::uint64_t>() >
               static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))) {
        reader.fail(path, expected);
      }
      return value.get<std::int64_t>();
    case ParameterType::kSeed:
      if (!is_non_negative_integer(value)) reader.fail(path, expected);
      return value.get<std::uint64_t>();
    case ParameterType::kBoolean:
      if (!value.is_boolean()) reader.fail(path, expected);
      return value.get<bool>();
    case ParameterType::kChoice:
      if (!value.is_string()) reader.fail(path, expected);
      return value.get<std::string>();
  }
  reader.fail(path, expected);
}

void read_controls(const Json& controls, Session& session, const Reader& reader) {
  const bool spline = session.controls.basis == BasisKind::kSpline;
  const std::string key = spline ? "knots" : "coefficients";
  const std::string other = spline ? "coefficients" : "knots";
  if (controls.contains(other)) {
    reader.fail("/controls/" + other,
                spline ? "a spline basis stores \"knots\", not \"coefficients\""
                       : "a Fourier basis stores \"coefficients\", not \"knots\"");
  }
  const std::size_t n = static_cast<std::size_t>(session.controls.values_per_input());
  if (!controls.contains(key)) {
    for (auto& values : session.controls.coefficients) values.assign(n, 0.0);
    return;
  }
  const std::string path = "/controls/" + key;
  const Json& node = controls.at(key);
  if (!node.is_array() || node.size() != kInputDim) {
    reader.fail(path,
                "expected an array of 3 arrays (u1, u2, u3), got " +
                    (node.is_array() ? std::to_string(node.size()) + " arrays" : quote(node)));
  }
  for (int j = 0; j < kInputDim; ++j) {
    const std::string input_path = path + "/" + std::to_string(j);
    const Json& values = node[static_cast<std::size_t>(j)];
    if (values.is_array() && values.size() != n) {
      reader.fail(
          input_path,
          "expected " + std::to_string(n) + " numbers (" +
              (spline
                   ? "N + 1 knot values for N = " + std::to_string(session.controls.intervals)
                   : "2K + 1 coefficients for K = " + std::to_string(session.controls.harmonics)) +
              "), got " + std::to_string(values.size()));
    }
    session.controls.coefficients[j] = reader.numbers(values, input_path, n);
  }
}

Swarm read_swarm(const Json& node, const Reader& reader) {
  const std::string path = "/result/swarm";
  reader.object(node, path);
  const std::vector<std::string> keys = {
      "iteration",  "seed",        "positions",        "velocities", "costs",      "best_positions",
      "best_costs", "global_best", "global_best_cost", "history",    "evaluations"};
  reader.only_keys(node, path, keys);
  reader.require_keys(node, path, keys);
  Swarm swarm;
  swarm.iteration = static_cast<int>(std::min<std::int64_t>(
      reader.integer(node["iteration"], path + "/iteration", 0), std::numeric_limits<int>::max()));
  swarm.seed = reader.unsigned_integer(node["seed"], path + "/seed");
  swarm.positions = reader.matrix(node["positions"], path + "/positions", {}, {});
  const auto m = static_cast<std::size_t>(swarm.positions.cols());
  const auto d = static_cast<std::size_t>(swarm.positions.rows());
  if (d == 0) reader.fail(path + "/positions/0", "expected at least one value");
  swarm.velocities = reader.matrix(node["velocities"], path + "/velocities", m, d);
  swarm.best_positions = reader.matrix(node["best_positions"], path + "/best_positions", m, d);
  const std::vector<double> costs = reader.numbers(node["costs"], path + "/costs", m);
  const std::vector<double> best_costs =
      reader.numbers(node["best_costs"], path + "/best_costs", m);
  const std::vector<double> global_best =
      reader.numbers(node["global_best"], path + "/global_best", d);
  swarm.costs = Eigen::Map<const Eigen::VectorXd>(costs.data(), static_cast<Eigen::Index>(m));
  swarm.best_costs =
      Eigen::Map<const Eigen::VectorXd>(best_costs.data(), static_cast<Eigen::Index>(m));
  swarm.global_best =
      Eigen::Map<const Eigen::VectorXd>(global_best.data(), static_cast<Eigen::Index>(d));
  swarm.global_best_cost = reader.number(node["global_best_cost"], path + "/global_best_cost");
  swarm.history = reader.numbers(node["history"], path + "/history", {});
  swarm.evaluations = reader.integer(node["evaluations"], path + "/evaluations", 0);
  return swarm;
}

RunResult read_result(const Json& node, const Reader& reader) {
  const std::string path = "/result";
  reader.object(node, path);
  reader.only_keys(node, path,
                   {"J", "energy", "terminal_error", "xT", "feasible", "history", "iterations",
                    "evaluations", "seconds", "swarm", "polish"});
  reader.require_keys(node, path, {"J", "energy", "terminal_error", "xT"});
  RunResult result;
  result.cost = reader.number(node["J"], path + "/J");
  result.energy = reader.number(node["energy"], path + "/energy");
  result.terminal_error = reader.state(node["terminal_error"], path + "/terminal_error");
  result.final_state = reader.state(node["xT"], path + "/xT");
  if (node.contains("feasible")) {
    if (!node["feasible"].is_boolean()) {
      reader.fail(path + "/feasible", "expected true or false, got " + quote(node["feasible"]));
    }
    result.feasible = node["feasible"].get<bool>();
  }
  if (node.contains("history"))
    result.history = reader.numbers(node["history"], path + "/history", {});
  if (node.contains("iterations")) {
    result.iterations = static_cast<int>(
        std::min<std::int64_t>(reader.integer(node["iterations"], path + "/iterations", 0),
                               std::numeric_limits<int>::max()));
  }
  if (node.contains("evaluations")) {
    result.evaluations = reader.integer(node["evaluations"], path + "/evaluations", 0);
  }
  if (node.contains("seconds")) {
    result.seconds = reader.number(node["seconds"], path + "/seconds");
    if (result.seconds < 0.0) reader.fail(path + "/seconds", "expected a number >= 0");
  }
  if (node.contains("swarm") && !node["swarm"].is_null()) {
    result.swarm = read_swarm(node["swarm"], reader);
  }
  if (node.contains("polish")) result.polish = node["polish"];  // checked by validate_polish
  return result;
}

// Migration hook: migrate(document, v) turns a version-v document into version v + 1. Version 1
// is the first format, so there is nothing to migrate yet; a new version adds its step here.
Json migrate(Json document, int from_version) {
  for (int version = from_version; version < kSessionFormatVersion; ++version) {
    document["version"] = version + 1;
  }
  return document;
}

// Sessions written before the limits of 2026-12-16 (the same format version) may ask for more
// than a run now does: a dopri5 step limit above kMaxDopri5Steps, or more iterations a run than
// kMaxIterations. They load with the limit in its place — a run that needed more steps ends as a
// step underflow, one that asked for more iterations stops at the limit — while an edit (--set,
// the workbench) beyond it is refused. Values that were never valid (not an integer) stay for
// the checks to name.
void relax_earlier_limits(Json& document) {
  const auto clamp_at = [&](const char* pointer, std::int64_t limit) {
    const Json::json_pointer at(pointer);
    Json* found = nullptr;
    try {  // a document of another shape is for check_shape to name
      if (document.contains(at)) found = &document[at];
    } catch (const Json::exception&) {
      return;
    }
    if (found == nullptr) return;
    Json& value = *found;
    if (value.is_number_unsigned() ||
        (value.is_number_integer() && value.get<std::int64_t>() > 0)) {
      if (value.is_number_unsigned()
              ? value.get<std::uint64_t>() > static_cast<std::uint64_t>(limit)
              : value.get<std::int64_t>() > limit) {
        value = limit;
      }
    }
  };
  clamp_at("/problem/dopri5/max_steps", kMaxDopri5Steps);
  clamp_at("/optimizer/iterations", kMaxIterations);
}

Session read_current(const Json& doc, const Reader& reader) {
  check_shape(doc, "", reader);
  Session session;
  if (doc.contains("description")) {
    if (!doc["description"].is_string()) {
      reader.fail("/description", "expected a string, got " + quote(doc["description"]));
    }
    session.description = doc["description"].get<std::string>();
  }
  for (const Parameter& p : parameters()) {
    const std::string path = p.json_pointer();
    const Json::json_pointer pointer(path);
    if (!doc.contains(pointer)) continue;
    const ParameterValue value = read_parameter(p, doc.at(pointer), path, reader);
    if (auto problem = check_value(p, value))
      reader.fail(path, *problem + ", got " + quote(doc.at(pointer)));
    p.set(session, value);
  }
  read_controls(doc.contains("controls") ? doc["controls"] : Json::object(), session, reader);
  if (doc.contains("optimizer") && doc["optimizer"].contains("polish")) {
    const Json& polish = doc["optimizer"]["polish"];
    if (!polish.is_object() && !polish.is_null()) {
      reader.fail("/optimizer/polish", "expected an object, got " + quote(polish));
    }
    session.optimizer.polish = polish;
  }
  if (doc.contains("result") && !doc["result"].is_null()) {
    session.result = read_result(doc["result"], reader);
  }
  if (doc.contains("ui")) session.ui = doc["ui"];
  validate_session(session, reader.source());
  return session;
}

// 1-based line and column of a byte offset.
std::pair<std::size_t, std::size_t> line_and_column(std::string_view text, std::size_t offset) {
  std::size_t line = 1;
  std::size_t column = 1;
  for (std::size_t i = 0; i < std::min(offset, text.size()); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

// "invalid JSON at line 3, column 7: <nlohmann's reason>".
std::string describe_parse_error(std::string_view text, const Json::parse_error& e) {
  const auto [line, column] = line_and_column(text, e.byte > 0 ? e.byte - 1 : 0);
  std::string reason = e.what();
  const std::size_t at = reason.find("column ");
  const std::size_t colon = at == std::string::npos ? std::string::npos : reason.find(": ", at);
  if (colon != std::string::npos) {
    reason = reason.substr(colon + 2);
  } else if (const std::size_t bracket = reason.find("] "); bracket != std::string::npos) {
    reason = reason.substr(bracket + 2);
  }
  // nlohmann quotes the whole token it was reading ("last read: '<a 10 MB string>'").
  constexpr std::string_view kLastRead = "last read: '";
  if (const std::size_t from = reason.find(kLastRead); from != std::string::npos) {
    const std::size_t start = from + kLastRead.size();
    const std::size_t end = reason.rfind('\'');
    if (end != std::string::npos && end >= start) {
      reason = reason.substr(0, start) + shortened(reason.substr(start, end - start)) +
               reason.substr(end);
    }
  }
  return "invalid JSON at line " + std::to_string(line) + ", column " + std::to_string(column) +
         ": " + reason;
}

// Refuses nesting deeper than kMaxJsonDepth before nlohmann builds the document: nlohmann parses
// without recursion, but dumping, copying and comparing the document recurse once per level.
void check_depth(std::string_view text, const Reader& reader) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        const auto [line, column] = line_and_column(text, i);
        reader.fail("", "invalid JSON at line " + std::to_string(line) + ", column " +
                            std::to_string(column) + ": nested deeper than " +
                            std::to_string(kMaxJsonDepth) + " arrays and objects");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

// A parser callback that notes the first key repeated within one object (nlohmann would keep the
// last value silently) and its JSON pointer.
struct DuplicateKeyFinder {
  struct Frame {
    bool object = false;
    std::set<std::string> keys;
    std::string key;        // object: the key whose value is being read
    std::size_t index = 0;  // array: the element being read
  };
  std::vector<Frame> stack;
  bool found = false;
  std::string path;
  std::string key;

  bool operator()(int /*depth*/, nlohmann::json::parse_event_t event, Json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        stack.push_back(Frame{event == Event::object_start, {}, {}, 0});
        break;
      case Event::key: {
        Frame& frame = stack.back();
        const std::string& name = parsed.get_ref<const std::string&>();
        if (!frame.keys.insert(name).second && !found) {
          found = true;
          key = name;
          for (std::size_t i = 0; i + 1 < stack.size(); ++i) {
            path += "/" + (stack[i].object ? json_pointer_token(stack[i].key)
                                           : std::to_string(stack[i].index));
          }
          path += "/" + json_pointer_token(name);
        }
        frame.key = name;
        break;
      }
      case Event::object_end:
      case Event::array_end:
        stack.pop_back();
        element_done();
        break;
      case Event::value:
        element_done();
        break;
    }
    return true;
  }

  void element_done() {
    if (!stack.empty() && !stack.back().object) ++stack.back().index;
  }
};

// The JSON pointer of the first string equal to `wanted`, or empty.
std::string find_string(const Json& node, const std::string& wanted, const std::string& pointer) {
  if (node.is_string() && node.get_ref<const std::string&>() == wanted) return pointer;
  if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      std::string found = find_string(node[i], wanted, pointer + "/" + std::to_string(i));
      if (!found.empty()) return found;
    }
  } else if (node.is_object()) {
    for (auto it = node.cbegin(); it != node.cend(); ++it) {
      std::string found =
          find_string(it.value(), wanted, pointer + "/" + json_pointer_token(it.key()));
      if (!found.empty()) return found;
    }
  }
  return {};
}

// nlohmann rejects a number too large for a double ("1e999") without saying where. Put a marker
// string in its place and parse again: the marker's JSON pointer is where the bad number is.
[[noreturn]] void fail_overflow(std::string_view text, const Json::out_of_range& e,
                                const Reader& reader) {
  const std::string what = e.what();
  const std::size_t open = what.find('\'');
  const std::size_t close = open == std::string::npos ? open : what.find('\'', open + 1);
  if (close != std::string::npos && close > open + 1) {
    const std::string literal = what.substr(open + 1, close - open - 1);
    std::size_t at = text.find(literal);
    while (at != std::string_view::npos) {
      const bool starts =
          at == 0 || std::string_view(",:[ \t\r\n").find(text[at - 1]) != std::string_view::npos;
      if (starts) break;
      at = text.find(literal, at + 1);
    }
    if (at != std::string_view::npos) {
      constexpr std::string_view kMarker = "\"felis-non-finite-number\"";
      std::string marked(text);
      marked.replace(at, literal.size(), kMarker);
      try {
        const std::string path = find_string(Json::parse(marked), "felis-non-finite-number", "");
        if (!path.empty()) reader.fail(path, "expected a finite number, got " + shortened(literal));
      } catch (const Json::exception&) {
        // Another problem further on: report this one by its position below.
      }
      const auto [line, column] = line_and_column(text, at);
      reader.fail("", "invalid JSON at line " + std::to_string(line) + ", column " +
                          std::to_string(column) + ": " + shortened(literal) +
                          " is not a finite number");
    }
  }
  reader.fail("", "invalid JSON: " + what);
}

}  // namespace

Json parse_json(std::string_view text, const std::string& source_name) {
  const Reader reader(source_name);
  // nlohmann stops reading at a NUL byte, so "{...}\0anything" would load: refuse it here.
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
    const auto [line, column] = line_and_column(text, nul);
    reader.fail("", "invalid JSON at line " + std::to_string(line) + ", column " +
                        std::to_string(column) + ": a NUL byte (a binary or damaged file)");
  }
  check_depth(text, reader);
  Json doc;
  DuplicateKeyFinder duplicates;
  try {
    doc = Json::parse(text.begin(), text.end(), std::ref(duplicates));
  } catch (const Json::parse_error& e) {
    reader.fail("", describe_parse_error(text, e));
  } catch (const Json::out_of_range& e) {
    fail_overflow(text, e, reader);
  }
  if (duplicates.found) {
    reader.fail(duplicates.path, "duplicate key \"" + shortened(duplicates.key) +
                                     "\": a key may appear only once in an object");
  }
  return doc;
}

Session parse_session(std::string_view text, std::string source_name) {
  const Reader reader(std::move(source_name));
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    reader.fail("", "empty: a session is a JSON object {\"format\": \"felis-session\", ...}");
  }
  Json doc = parse_json(text, reader.source());
  if (!doc.is_object()) {
    reader.fail("",
                "expected a JSON object {\"format\": \"felis-session\", ...}, got " + quote(doc));
  }
  if (!doc.contains("format")) {
    reader.fail("/format", "missing: a session starts with \"format\": \"felis-session\"");
  }
  if (doc["format"] != kSessionFormatName) {
    reader.fail("/format", "expected \"felis-session\", got " + quote(doc["format"]));
  }
  if (!doc.contains("version")) reader.fail("/version", "missing");
  if (!doc["version"].is_number_integer()) {
    reader.fail("/version", "expected an integer, got " + quote(doc["version"]));
  }
  const auto version = doc["version"].get<std::int64_t>();
  if (version < 1) {
    reader.fail("/version", "expected a version >= 1, got " + std::to_string(version));
  }
  if (version > kSessionFormatVersion) {
    reader.fail("/version", "version " + std::to_string(version) +
                                " is newer than this felis understands (" +
                                std::to_string(kSessionFormatVersion) + "): update felis");
  }
  Json current = migrate(std::move(doc), static_cast<int>(version));
  relax_earlier_limits(current);
  return read_current(current, reader);
}

std::string session_text(std::string file_bytes, const std::string& source_name) {
  if (!io::is_png(file_bytes)) return file_bytes;
  std::optional<std::string> text =
      io::find_png_text(file_bytes, io::kSessionPngKeyword, io::kMaxSessionBytes, source_name);
  if (!text) {
    throw SessionError(source_name, "",
                       "this PNG carries no Felis session (felis render, the workbench's "
                       "snapshots and study plots write one, in an iTXt chunk \"" +
                           std::string(io::kSessionPngKeyword) + "\")");
  }
  return std::move(*text);
}

Session load_session(const std::filesystem::path& path) {
  const std::string source = path.string();
  return parse_session(
      session_text(io::read_file(path, io::kMaxSessionBytes, "a session").text, source), source);
}

// [SECTION] writing
namespace {

Json value_json(const ParameterValue& value) {
  struct Visitor {
    Json operator()(std::monostate) const { return nullptr; }
    Json operator()(bool v) const { return v; }
    Json operator()(std::int64_t v) const { return v; }
    Json operator()(std::uint64_t v) const { return v; }
    Json operator()(double v) const { return v; }
    Json operator()(const std::string& v) const { return v; }
  };
  return std::visit(Visitor{}, value);
}

Json vector_json(const Eigen::VectorXd& v) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

Json matrix_json(const Eigen::MatrixXd& m) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < m.cols(); ++i) out.push_back(vector_json(m.col(i)));
  return out;
}

Json swarm_json(const Swarm& s) {
  Json out = Json::object();
  out["iteration"] = s.iteration;
  out["seed"] = s.seed;
  out["global_best_cost"] = s.global_best_cost;
  out["global_best"] = vector_json(s.global_best);
  out["evaluations"] = s.evaluations;
  out["history"] = s.history;
  out["costs"] = vector_json(s.costs);
  out["best_costs"] = vector_json(s.best_costs);
  out["positions"] = matrix_json(s.positions);
  out["velocities"] = matrix_json(s.velocities);
  out["best_positions"] = matrix_json(s.best_positions);
  return out;
}

Json result_json(const RunResult& r) {
  Json out = Json::object();
  out["J"] = r.cost;
  out["energy"] = r.energy;
  out["terminal_error"] = vector_json(r.terminal_error);
  out["xT"] = vector_json(r.final_state);
  out["feasible"] = r.feasible;
  out["iterations"] = r.iterations;
  out["evaluations"] = r.evaluations;
  out["seconds"] = r.seconds;
  out["history"] = r.history;
  if (r.swarm) out["swarm"] = swarm_json(*r.swarm);
  if (!r.polish.is_null()) out["polish"] = r.polish;
  return out;
}

bool is_flat(const Json& value) {
  return std::all_of(value.begin(), value.end(), [](const Json& v) { return v.is_primitive(); });
}

// Like dump(2), but an array of numbers stays on one line so ζ1..ζ3 read like the paper.
void write_pretty(const Json& value, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  const std::string inner(static_cast<std::size_t>(indent + 2), ' ');
  if (value.is_object() && !value.empty()) {
    out += "{\n";
    std::size_t i = 0;
    for (const auto& item : value.items()) {
      out += inner + Json(item.key()).dump() + ": ";
      write_pretty(item.value(), indent + 2, out);
      out += ++i < value.size() ? ",\n" : "\n";
    }
    out += pad + "}";
  } else if (value.is_array() && !value.empty() && !is_flat(value)) {
    out += "[\n";
    for (std::size_t i = 0; i < value.size(); ++i) {
      out += inner;
      write_pretty(value[i], indent + 2, out);
      out += i + 1 < value.size() ? ",\n" : "\n";
    }
    out += pad + "]";
  } else if (value.is_array()) {
    out += "[";
    for (std::size_t i = 0; i < value.size(); ++i) out += (i ? ", " : "") + value[i].dump();
    out += "]";
  } else {
    out += value.dump();
  }
}

}  // namespace

Json session_to_json(const Session& session) {
  Json doc = Json::object();
  doc["format"] = kSessionFormatName;
  doc["version"] = kSessionFormatVersion;
  doc["description"] = session.description;
  for (const Parameter& p : parameters()) {
    doc[Json::json_pointer(p.json_pointer())] = value_json(p.get(session));
  }
  Json coefficients = Json::array();
  for (const auto& values : session.controls.coefficients) coefficients.push_back(values);
  doc["controls"][session.controls.basis == BasisKind::kSpline ? "knots" : "coefficients"] =
      coefficients;
  if (!session.optimizer.polish.is_null()) doc["optimizer"]["polish"] = session.optimizer.polish;
  if (session.result) doc["result"] = result_json(*session.result);
  if (!session.ui.is_null()) doc["ui"] = session.ui;
  return doc;
}

std::string dump_session(const Session& session) {
  std::string out;
  write_pretty(session_to_json(session), 0, out);
  out += "\n";
  return out;
}

// [SECTION] files
void write_file_atomic(const std::filesystem::path& path, std::string_view content,
                       const io::Inputs& inputs) {
  io::write_file(path, content, inputs);
}

void check_session_output(const std::filesystem::path& path) {
  if (io::is_png_file(path)) {
    throw SessionError(path.string(), "",
                       "cannot write: is a PNG picture, and a session is written as JSON: write "
                       "it to another file (NAME.json)");
  }
}

void save_session_atomic(const Session& session, const std::filesystem::path& path,
                         const io::Inputs& inputs) {
  check_session_output(path);
  const std::string text = dump_session(session);
  // The dump can outgrow what it was read from (control characters escaped as \u0001, ", "
  // between a ui array's values) or the cap altogether (a stored swarm of 3000 particles in 2997
  // dimensions is 517 MiB): a session no read accepts would be lost work, so none is written.
  if (text.size() > io::kMaxSessionBytes) {
    throw SessionError(path.string(), "",
                       "cannot write: the session would be " + std::to_string(text.size() >> 20) +
                           " MiB, more than " + std::to_string(io::kMaxSessionBytes >> 20) +
                           " MiB, the most a session may hold; nothing written");
  }
  io::write_file(path, text, inputs);
}

// [SECTION] validation
void validate_session(const Session& session, const std::string& source_name) {
  const Reader reader(source_name);
  for (const Parameter& p : parameters()) {
    const ParameterValue value = p.get(session);
    if (auto problem = check_value(p, value)) {
      reader.fail(p.json_pointer(), *problem + ", got " + format_value(value));
    }
  }
  try {
    rk4_step_count(session.problem.duration, session.problem.dt);
  } catch (const std::invalid_argument& e) {
    reader.fail("/problem/dt", e.what());
  }
  try {
    validate(session.problem);
  } catch (const std::invalid_argument& e) {
    reader.fail("/problem", e.what());
  }

  const ControlsConfig& c = session.controls;
  const std::string key =
      c.basis == BasisKind::kSpline ? "/controls/knots" : "/controls/coefficients";
  for (int j = 0; j < kInputDim; ++j) {
    const auto& values = c.coefficients[j];
    const std::string path = key + "/" + std::to_string(j);
    if (static_cast<int>(values.size()) != c.values_per_input()) {
      reader.fail(path, "expected " + std::to_string(c.values_per_input()) + " numbers, got " +
                            std::to_string(values.size()));
    }
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (!std::isfinite(values[k])) {
        reader.fail(path + "/" + std::to_string(k), "expected a finite number");
      }
    }
    if (c.basis == BasisKind::kSpline && c.zero_ends) {
      for (std::size_t k : {std::size_t{0}, values.size() - 1}) {
        if (values[k] != 0.0) {
          reader.fail(path + "/" + std::to_string(k),
                      "expected 0: controls.zero_ends fixes the first and last knot values, got " +
                          number_text(values[k]));
        }
      }
    }
  }

  const PsoSettings& pso = session.optimizer.pso;
  if (!(pso.init_low < pso.init_high)) {
    reader.fail("/optimizer/pso/init_high", "expected a number > init_low (" +
                                                number_text(pso.init_low) + "), got " +
                                                number_text(pso.init_high));
  }
  if (pso.bound_low.has_value() != pso.bound_high.has_value()) {
    reader.fail(pso.bound_low ? "/optimizer/pso/bound_high" : "/optimizer/pso/bound_low",
                "bound_low and bound_high are both numbers (bounds on) or both null (off)");
  }
  if (pso.bound_low && !(*pso.bound_low < *pso.bound_high)) {
    reader.fail("/optimizer/pso/bound_high", "expected a number > bound_low (" +
                                                 number_text(*pso.bound_low) + "), got " +
                                                 number_text(*pso.bound_high));
  }
  try {
    validate(pso);
  } catch (const std::invalid_argument& e) {
    reader.fail("/optimizer/pso", e.what());
  }
  // The swarm's size limit, whatever the method: `--method pso` may run any session.
  try {
    check_swarm_size(kInputDim * free_values_per_input(c), pso.particles);
  } catch (const std::invalid_argument& e) {
    reader.fail("/optimizer/pso/particles", e.what());
  }
  // The polish follows the exact gradients of the RK4 steps (make_sensitivity_workspace).
  if (session.optimizer.method != "pso" && session.problem.integrator != Integrator::kRk4) {
    reader.fail("/optimizer/method", "\"" + session.optimizer.method +
                                         "\" polishes with the gradients of the RK4 steps, but "
                                         "problem.integrator is " +
                                         to_string(session.problem.integrator) +
                                         ": use rk4 or the method \"pso\"");
  }

  if (session.result && session.result->swarm) {
    const Swarm& s = *session.result->swarm;
    const std::string path = "/result/swarm";
    // A swarm past kMaxIterations (written before that limit) loads, within the size a read
    // accepts; optimize and the workbench refuse to take it further.
    const int dimension = kInputDim * free_values_per_input(c);
    if (s.dimension() != dimension) {
      reader.fail(path + "/positions/0",
                  "expected " + std::to_string(dimension) +
                      " values (the free coefficients of the controls), got " +
                      std::to_string(s.dimension()));
    }
    if (s.particles() != pso.particles) {
      reader.fail(path + "/positions", "expected " + std::to_string(pso.particles) +
                                           " particles (optimizer.pso.particles), got " +
                                           std::to_string(s.particles()));
    }
    if (s.seed != pso.seed) {
      reader.fail(path + "/seed", "expected the seed of optimizer.pso.seed (" +
                                      std::to_string(pso.seed) + "), got " +
                                      std::to_string(s.seed));
    }
    if (s.history.size() != static_cast<std::size_t>(s.iteration) + 1) {
      reader.fail(path + "/history", "expected " +
                                         std::to_string(static_cast<long long>(s.iteration) + 1) +
                                         " values (one per iteration and the initial one), got " +
                                         std::to_string(s.history.size()));
    }
  }
  validate_polish(session, source_name);
  // What only the engine knows (e.g. the input table's size limit), so that a session that loads
  // is one every command can use.
  try {
    make_problem(session);
  } catch (const SessionError& e) {
    reader.fail(e.path(), e.message());
  }
}

// [SECTION] engine objects
std::shared_ptr<const ControlBasis> make_basis(const Session& session) {
  const ControlsConfig& c = session.controls;
  try {
    if (c.basis == BasisKind::kSpline) {
      return std::make_shared<CubicSplineBasis>(session.problem.duration, c.intervals, c.zero_ends);
    }
    return std::make_shared<FourierBasis>(session.problem.duration, c.harmonics);
  } catch (const std::invalid_argument& e) {
    throw SessionError("", "/controls", e.what());
  }
}

FlipProblem make_problem(const Session& session) {
  auto basis = make_basis(session);
  try {
    return FlipProblem(session.model, session.problem, std::move(basis));
  } catch (const std::invalid_argument& e) {
    throw SessionError("", "/problem", e.what());
  }
}

Pso make_pso(const Session& session) {
  try {
    return Pso(session.optimizer.pso);
  } catch (const std::invalid_argument& e) {
    throw SessionError("", "/optimizer/pso", e.what());
  }
}

Eigen::VectorXd decision_vector(const Session& session) {
  const ControlsConfig& c = session.controls;
  const int n = free_values_per_input(c);
  const int skip = c.basis == BasisKind::kSpline && c.zero_ends ? 1 : 0;
  Eigen::VectorXd decision(kInputDim * n);
  for (int j = 0; j < kInputDim; ++j) {
    const auto& values = c.coefficients[j];
    if (static_cast<int>(values.size()) != c.values_per_input()) {
      throw SessionError("", "/controls",
                         "input " + std::to_string(j + 1) + " has " +
                             std::to_string(values.size()) + " values, expected " +
                             std::to_string(c.values_per_input()));
    }
    for (int k = 0; k < n; ++k) decision[j * n + k] = values[static_cast<std::size_t>(k + skip)];
  }
  return decision;
}

void set_decision_vector(Session& session, const Eigen::VectorXd& decision) {
  ControlsConfig& c = session.controls;
  const int n = free_values_per_input(c);
  if (decision.size() != kInputDim * n) {
    throw SessionError("", "/controls",
                       "decision vector has " + std::to_string(decision.size()) +
                           " values, the controls need " + std::to_string(kInputDim * n));
  }
  const int skip = c.basis == BasisKind::kSpline && c.zero_ends ? 1 : 0;
  for (int j = 0; j < kInputDim; ++j) {
    auto& values = c.coefficients[j];
    values.assign(static_cast<std::size_t>(c.values_per_input()), 0.0);
    for (int k = 0; k < n; ++k) values[static_cast<std::size_t>(k + skip)] = decision[j * n + k];
  }
}

void reshape_controls(Session& session, BasisKind basis, int intervals, bool zero_ends,
                      int harmonics) {
  ControlsConfig& c = session.controls;
  ControlsConfig next = c;
  next.basis = basis;
  next.intervals = intervals;
  next.zero_ends = zero_ends;
  next.harmonics = harmonics;
  const auto n = static_cast<std::size_t>(next.values_per_input());
  const bool sizes_ok = std::all_of(
      c.coefficients.begin(), c.coefficients.end(),
      [&](const auto& v) { return static_cast<int>(v.size()) == c.values_per_input(); });
  for (int j = 0; j < kInputDim; ++j) {
    std::vector<double> values(n, 0.0);
    const auto& old = c.coefficients[j];
    if (sizes_ok && basis == c.basis && basis == BasisKind::kSpline && intervals == c.intervals) {
      values = old;  // same knots: keep them exactly
      if (zero_ends) {
        values.front() = 0.0;
        values.back() = 0.0;
      }
    } else if (sizes_ok && basis == c.basis && basis == BasisKind::kFourier) {
      std::copy_n(old.begin(), std::min(n, old.size()), values.begin());
    } else if (sizes_ok && basis == c.basis && basis == BasisKind::kSpline &&
               std::isfinite(session.problem.duration) && session.problem.duration > 0.0) {
      // The old spline through all its knots, sampled at the new knot times.
      const CubicSplineBasis old_spline(session.problem.duration, c.intervals, false);
      const Eigen::Map<const Eigen::VectorXd> knots(old.data(),
                                                    static_cast<Eigen::Index>(old.size()));
      for (std::size_t k = 0; k < n; ++k) {
        const double t = session.problem.duration * static_cast<double>(k) / intervals;
        values[k] = old_spline.weights(t).dot(knots);
      }
      if (zero_ends) {
        values.front() = 0.0;
        values.back() = 0.0;
      }
    }
    next.coefficients[j] = std::move(values);
  }
  c = std::move(next);
}

bool is_table_one(const Session& s) {
  const ProblemSettings defaults;
  const ControlsConfig controls;
  return s.model == ModelParams{} && s.problem.duration == defaults.duration &&
         s.problem.dt == defaults.dt && s.problem.penalty == defaults.penalty &&
         s.problem.initial == paper_initial_state() &&
         (s.problem.target == paper_target_state() ||
          s.problem.target == paper_printed_target_state()) &&
         s.controls.basis == BasisKind::kSpline && s.controls.intervals == controls.intervals &&
         s.controls.zero_ends;
}

}  // namespace felis
