// Writing the "felis-session" format: every parameter of the table at its JSON pointer, the
// controls, the stored run with its result made true of the controls, and the viewers' "ui"
// object, pretty-printed in a stable order.
#include <algorithm>
#include <variant>

#include "format_parts.hpp"

namespace felis {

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

using detail::vector_json;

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

void evaluation_json(const ControlsEvaluation& e, Json& out) {
  out["J"] = e.cost;
  out["energy"] = e.energy;
  out["terminal_error"] = vector_json(e.terminal_error);
  out["xT"] = vector_json(e.final_state);
  out["feasible"] = e.feasible;
}

Json coefficients_json(const std::array<std::vector<double>, kInputDim>& coefficients) {
  Json out = Json::array();
  for (const auto& values : coefficients) out.push_back(values);
  return out;
}

Json result_json(const RunResult& r, BasisKind basis) {
  Json out = Json::object();
  evaluation_json(r, out);
  if (r.run_best) {
    Json best = Json::object();
    best["at_controls"] = r.run_best->at_controls;
    evaluation_json(*r.run_best, best);
    best[basis == BasisKind::kSpline ? "knots" : "coefficients"] =
        coefficients_json(r.run_best->coefficients);
    out["run_best"] = std::move(best);
  }
  out["iterations"] = r.iterations;
  out["evaluations"] = r.evaluations;
  out["seconds"] = r.seconds;
  out["history"] = r.history;
  if (r.swarm) out["swarm"] = swarm_json(*r.swarm);
  if (r.polish) out["polish"] = detail::polish_record_json(*r.polish);
  if (r.mlsl) out["mlsl"] = detail::mlsl_state_json(*r.mlsl);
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
  doc["controls"][session.controls.basis == BasisKind::kSpline ? "knots" : "coefficients"] =
      coefficients_json(session.controls.coefficients);
  if (session.result) {
    // What a file says about its result is made true here, whatever the caller's copy holds (a
    // knot or a setting edited since the run): the evaluation of these controls and of the run's
    // best under these settings (refresh_result, the rule's owner).
    Session fresh = session;
    refresh_result(fresh);
    doc["result"] = result_json(*fresh.result, session.controls.basis);
  }
  if (!session.ui.empty()) doc["ui"] = Json::parse(session.ui);
  return doc;
}

std::string dump_session(const Session& session) {
  std::string out;
  write_pretty(session_to_json(session), 0, out);
  out += "\n";
  return out;
}

Json session_ui(const Session& session) {
  if (session.ui.empty()) return Json::object();
  return Json::parse(session.ui);  // read by parse_session, or written by set_session_ui
}

void set_session_ui(Session& session, const Json& ui) {
  session.ui = ui.is_null() ? std::string() : ui.dump();
}

}  // namespace felis
