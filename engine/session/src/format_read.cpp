// Reading the "felis-session" format: the document's shape from the parameter table, every
// parameter checked at its JSON path, the controls and the stored run, and the migrations of
// older documents. [SECTION] shape   [SECTION] values   [SECTION] migrations   [SECTION] session
#include <algorithm>
#include <limits>

#include "format_parts.hpp"
#include "json_reader.hpp"

namespace felis {

namespace {

using detail::is_non_negative_integer;
using detail::quote;
using detail::read_polish_record;
using detail::Reader;

// [SECTION] shape

// Keys the format defines besides the parameter table, by the object that holds them.
std::vector<std::string> extra_keys(const std::string& pointer) {
  if (pointer.empty()) return {"format", "version", "description", "result", "ui"};
  if (pointer == "/controls") return {"knots", "coefficients"};
  return {};
}

bool is_special_leaf(const std::string& pointer) {
  for (const char* leaf : {"/format", "/version", "/description", "/result", "/ui",
                           "/controls/knots", "/controls/coefficients"}) {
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

// J, energy, terminal_error, xT and feasible of an object at path (result, result.run_best): what
// the file claims, checked for shape here and for truth by refresh_result.
void read_evaluation(const Json& node, const std::string& path, const Reader& reader,
                     ControlsEvaluation& out) {
  reader.require_keys(node, path, {"J", "energy", "terminal_error", "xT"});
  out.cost = reader.number(node["J"], path + "/J");
  out.energy = reader.number(node["energy"], path + "/energy");
  out.terminal_error = reader.state(node["terminal_error"], path + "/terminal_error");
  out.final_state = reader.state(node["xT"], path + "/xT");
  if (node.contains("feasible")) {
    if (!node["feasible"].is_boolean()) {
      reader.fail(path + "/feasible", "expected true or false, got " + quote(node["feasible"]));
    }
    out.feasible = node["feasible"].get<bool>();
  }
}

// result.run_best: the run's best point with its own controls, stored as the controls are.
RunBest read_run_best(const Json& node, const Session& session, const Reader& reader) {
  const std::string path = "/result/run_best";
  reader.object(node, path);
  const bool spline = session.controls.basis == BasisKind::kSpline;
  const std::string key = spline ? "knots" : "coefficients";
  reader.only_keys(node, path,
                   {"at_controls", "J", "energy", "terminal_error", "xT", "feasible", key});
  reader.require_keys(node, path, {"at_controls", key});
  RunBest best;
  best.at_controls = reader.boolean(node["at_controls"], path + "/at_controls");
  read_evaluation(node, path, reader, best);
  const Json& values = node[key];
  if (!values.is_array() || values.size() != kInputDim) {
    reader.fail(path + "/" + key, "expected an array of 3 arrays (u1, u2, u3), got " +
                                      (values.is_array() ? std::to_string(values.size()) + " arrays"
                                                         : quote(values)));
  }
  // Their count is checked with the rest of the result, after the settings (check_run_best).
  for (int j = 0; j < kInputDim; ++j) {
    best.coefficients[j] = reader.numbers(values[static_cast<std::size_t>(j)],
                                          path + "/" + key + "/" + std::to_string(j), {});
  }
  return best;
}

// The run's best is stored like the controls: as many values per input as the basis holds. A
// swarm that does not fit the settings is named first (validate_session), then this.
void check_run_best(const Session& session, const Reader& reader) {
  if (!session.result || !session.result->run_best) return;
  const std::size_t n = static_cast<std::size_t>(session.controls.values_per_input());
  const std::string key = session.controls.basis == BasisKind::kSpline ? "knots" : "coefficients";
  for (int j = 0; j < kInputDim; ++j) {
    const std::size_t size = session.result->run_best->coefficients[j].size();
    if (size != n) {
      reader.fail(
          "/result/run_best/" + key + "/" + std::to_string(j),
          "expected an array of " + std::to_string(n) + " numbers, got " + std::to_string(size));
    }
  }
}

RunResult read_result(const Json& node, const Session& session, const Reader& reader) {
  const std::string path = "/result";
  reader.object(node, path);
  reader.only_keys(node, path,
                   {"J", "energy", "terminal_error", "xT", "feasible", "run_best", "history",
                    "iterations", "evaluations", "seconds", "swarm", "polish", "mlsl"});
  RunResult result;
  read_evaluation(node, path, reader, result);
  if (node.contains("run_best") && !node["run_best"].is_null()) {
    result.run_best = read_run_best(node["run_best"], session, reader);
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
  if (node.contains("polish") && !node["polish"].is_null()) {
    result.polish = read_polish_record(node["polish"], path + "/polish", reader);
  }
  if (node.contains("mlsl") && !node["mlsl"].is_null()) {
    result.mlsl = detail::read_mlsl_state(node["mlsl"], path + "/mlsl", reader);
  }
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

// Sessions written before the polish settings joined the parameter table could hold
// "optimizer.polish": null for "all defaults"; it reads as the object left out.
void drop_null_polish(Json& document) {
  if (document.is_object() && document.contains("optimizer") && document["optimizer"].is_object() &&
      document["optimizer"].contains("polish") && document["optimizer"]["polish"].is_null()) {
    document["optimizer"].erase("polish");
  }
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
  if (doc.contains("result") && !doc["result"].is_null()) {
    session.result = read_result(doc["result"], session, reader);
  }
  if (doc.contains("ui") && !doc["ui"].is_null()) session.ui = doc["ui"].dump();
  validate_session(session, reader.source());
  check_run_best(session, reader);
  // What the file says of its result is a claim: the result is made again from the controls and
  // the run, and a claim that was not true is kept aside for the readers that say so.
  if (session.result) {
    std::optional<StaleResult> stale;
    try {
      stale = refresh_result(session);
    } catch (const SessionError& e) {
      reader.fail(e.path(), e.message());
    }
    session.result->stale_on_load = std::move(stale);
  }
  return session;
}

}  // namespace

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
  drop_null_polish(current);
  return read_current(current, reader);
}

}  // namespace felis
