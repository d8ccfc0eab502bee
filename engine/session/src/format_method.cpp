// "result.polish" in the session format: the polish part of a stored run (PolishRecord), every
// field required, every failure at its JSON path.
#include <limits>

#include "format_parts.hpp"

namespace felis::detail {

namespace {

Json polish_state_json(const PolishState& p) {
  Json out = Json::object();
  out["point"] = vector_json(p.point);
  out["objective"] = p.objective;
  out["J"] = p.cost;
  out["energy"] = p.energy;
  out["constraint_violation"] = p.constraint_violation;
  out["feasible"] = p.feasible;
  out["rounds"] = p.rounds;
  out["evaluations"] = p.evaluations;
  out["converged"] = p.converged;
  out["status"] = p.status;
  out["history"] = p.history;
  return out;
}

PolishState read_polish_state(const Json& node, const std::string& path, const Reader& reader) {
  const std::vector<std::string> keys = {
      "point",       "objective", "J",      "energy", "constraint_violation", "feasible", "rounds",
      "evaluations", "converged", "status", "history"};
  reader.object(node, path);
  reader.only_keys(node, path, keys);
  reader.require_keys(node, path, keys);
  PolishState p;
  const std::vector<double> point = reader.numbers(node["point"], path + "/point", {});
  if (point.empty()) reader.fail(path + "/point", "expected at least one value");
  p.point =
      Eigen::Map<const Eigen::VectorXd>(point.data(), static_cast<Eigen::Index>(point.size()));
  p.objective = reader.number(node["objective"], path + "/objective");
  p.cost = reader.number(node["J"], path + "/J");
  p.energy = reader.number(node["energy"], path + "/energy");
  p.constraint_violation =
      reader.number(node["constraint_violation"], path + "/constraint_violation");
  p.feasible = reader.boolean(node["feasible"], path + "/feasible");
  p.rounds = static_cast<int>(reader.integer(node["rounds"], path + "/rounds", 0, kMaxInt));
  p.evaluations = reader.integer(node["evaluations"], path + "/evaluations", 0);
  p.converged = reader.boolean(node["converged"], path + "/converged");
  p.status = reader.text(node["status"], path + "/status");
  p.history = reader.numbers(node["history"], path + "/history", {});
  if (p.history.size() != static_cast<std::size_t>(p.rounds) + 1) {
    reader.fail(path + "/history", "expected " + std::to_string(p.rounds + 1) +
                                       " values (the start and one per round), got " +
                                       std::to_string(p.history.size()));
  }
  return p;
}

}  // namespace

Json polish_record_json(const PolishRecord& record) {
  Json runs = Json::array();
  for (const PolishState& p : record.runs) runs.push_back(polish_state_json(p));
  Json out = Json::object();
  out["method"] = to_string(record.method);
  out["pso_target"] = record.pso_target;
  out["round_target"] = record.round_target;
  out["polished_at"] = record.polished_at;
  out["runs"] = std::move(runs);
  return out;
}

PolishRecord read_polish_record(const Json& node, const std::string& path, const Reader& reader) {
  const std::vector<std::string> keys = {"method", "pso_target", "round_target", "polished_at",
                                         "runs"};
  reader.object(node, path);
  reader.only_keys(node, path, keys);
  reader.require_keys(node, path, keys);
  PolishRecord record;
  try {
    record.method = parse_method(reader.text(node["method"], path + "/method"));
  } catch (const std::invalid_argument& e) {
    reader.fail(path + "/method", e.what());
  }
  record.pso_target =
      static_cast<int>(reader.integer(node["pso_target"], path + "/pso_target", 0, kMaxInt));
  record.round_target =
      static_cast<int>(reader.integer(node["round_target"], path + "/round_target", 0, kMaxInt));
  record.polished_at =
      static_cast<int>(reader.integer(node["polished_at"], path + "/polished_at", -1, kMaxInt));
  const Json& runs = node["runs"];
  if (!runs.is_array()) reader.fail(path + "/runs", "expected an array, got " + quote(runs));
  for (std::size_t k = 0; k < runs.size(); ++k) {
    record.runs.push_back(read_polish_state(runs[k], path + "/runs/" + std::to_string(k), reader));
  }
  return record;
}

}  // namespace felis::detail
