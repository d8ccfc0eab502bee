// "result.mlsl" in the session format: the mlsl run's state (MlslState), every field required,
// every failure at its JSON path.
#include <limits>

#include "format_parts.hpp"

namespace felis::detail {

Json mlsl_state_json(const MlslState& m) {
  Json out = Json::object();
  out["seed"] = m.seed;
  out["units"] = m.units;
  out["unit_target"] = m.unit_target;
  out["point"] = vector_json(m.point);
  out["J"] = m.cost;
  out["feasible"] = m.feasible;
  out["evaluations"] = m.evaluations;
  out["gradient_evaluations"] = m.gradient_evaluations;
  out["status"] = m.status;
  out["history"] = m.history;
  return out;
}

MlslState read_mlsl_state(const Json& node, const std::string& path, const Reader& reader) {
  const std::vector<std::string> keys = {
      "seed",     "units",       "unit_target",          "point",  "J",
      "feasible", "evaluations", "gradient_evaluations", "status", "history"};
  reader.object(node, path);
  reader.only_keys(node, path, keys);
  reader.require_keys(node, path, keys);
  MlslState m;
  m.seed = reader.unsigned_integer(node["seed"], path + "/seed");
  m.units = static_cast<int>(reader.integer(node["units"], path + "/units", 0, kMaxInt));
  m.unit_target =
      static_cast<int>(reader.integer(node["unit_target"], path + "/unit_target", 0, kMaxInt));
  if (m.unit_target < m.units) {
    reader.fail(path + "/unit_target",
                "expected a count >= units (" + std::to_string(m.units) + ")");
  }
  const std::vector<double> point = reader.numbers(node["point"], path + "/point", {});
  if (point.empty()) reader.fail(path + "/point", "expected at least one value");
  m.point =
      Eigen::Map<const Eigen::VectorXd>(point.data(), static_cast<Eigen::Index>(point.size()));
  m.cost = reader.number(node["J"], path + "/J");
  m.feasible = reader.boolean(node["feasible"], path + "/feasible");
  m.evaluations = reader.integer(node["evaluations"], path + "/evaluations", 0);
  m.gradient_evaluations =
      reader.integer(node["gradient_evaluations"], path + "/gradient_evaluations", 0);
  if (m.gradient_evaluations > m.evaluations) {
    reader.fail(path + "/gradient_evaluations", "expected a count <= evaluations");
  }
  m.status = reader.text(node["status"], path + "/status");
  m.history = reader.numbers(node["history"], path + "/history", {});
  if (m.history.size() != static_cast<std::size_t>(m.units) + 1) {
    reader.fail(path + "/history", "expected " + std::to_string(m.units + 1) +
                                       " values (the start and one per unit), got " +
                                       std::to_string(m.history.size()));
  }
  return m;
}

}  // namespace felis::detail
