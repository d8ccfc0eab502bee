// MethodSettings and MethodState in the session JSON: "optimizer.polish" and "result.polish".
// [SECTION] readers
// [SECTION] settings
// [SECTION] state
#include "felis/polish_session.hpp"

#include <cmath>
#include <limits>

namespace felis {

// [SECTION] readers

namespace {

// Reads typed values from JSON, every failure a SessionError at a JSON path.
class Fields {
 public:
  explicit Fields(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw SessionError(source_, path, message);
  }
  double number(const Json& v, const std::string& path) const {
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      fail(path, "expected a finite number, got " + v.dump());
    }
    return v.get<double>();
  }
  std::int64_t integer(const Json& v, const std::string& path, std::int64_t low,
                       std::int64_t high) const {
    if (!v.is_number_integer() ||
        (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(high))) {
      fail(path, "expected an integer in [" + std::to_string(low) + ", " + std::to_string(high) +
                     "], got " + v.dump());
    }
    const auto value = v.get<std::int64_t>();
    if (value < low || value > high) {
      fail(path, "expected an integer in [" + std::to_string(low) + ", " + std::to_string(high) +
                     "], got " + v.dump());
    }
    return value;
  }
  bool boolean(const Json& v, const std::string& path) const {
    if (!v.is_boolean()) fail(path, "expected true or false, got " + v.dump());
    return v.get<bool>();
  }
  std::string text(const Json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string, got " + v.dump());
    return v.get<std::string>();
  }
  std::vector<double> numbers(const Json& v, const std::string& path) const {
    if (!v.is_array()) fail(path, "expected an array of numbers, got " + v.dump());
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(number(v[i], path + "/" + std::to_string(i)));
    return out;
  }
  void only_keys(const Json& v, const std::string& path,
                 const std::vector<std::string>& keys) const {
    if (!v.is_object()) fail(path, "expected an object, got " + v.dump());
    for (const auto& item : v.items()) {
      if (std::find(keys.begin(), keys.end(), item.key()) == keys.end()) {
        std::string known;
        for (const std::string& k : keys) known += (known.empty() ? "" : ", ") + k;
        fail(path + "/" + item.key(), "unknown key; the keys here are: " + known);
      }
    }
  }
  void require_keys(const Json& v, const std::string& path,
                    const std::vector<std::string>& keys) const {
    for (const std::string& k : keys) {
      if (!v.contains(k)) fail(path + "/" + k, "missing");
    }
  }

 private:
  std::string source_;
};

Json vector_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.begin(), v.end());
}

}  // namespace

// [SECTION] settings

MethodSettings method_settings(const Session& session, const std::string& source_name) {
  const Fields f(source_name);
  MethodSettings s;
  try {
    s.method = parse_method(session.optimizer.method);
  } catch (const std::invalid_argument& e) {
    f.fail("/optimizer/method", e.what());
  }
  s.pso = session.optimizer.pso;
  const Json& node = session.optimizer.polish;
  const std::string path = "/optimizer/polish";
  if (!node.is_null()) {
    f.only_keys(node, path,
                {"algorithm", "max_evaluations", "max_rounds", "ftol_rel", "xtol_rel",
                 "converged_rel", "memory", "constraint_tol", "candidates", "distinct_distance"});
    PolishSettings& p = s.polish;
    if (node.contains("algorithm")) {
      try {
        p.algorithm = parse_polish_algorithm(f.text(node["algorithm"], path + "/algorithm"));
      } catch (const std::invalid_argument& e) {
        f.fail(path + "/algorithm", e.what());
      }
    }
    const auto integer = [&](const char* key, int& out, int low, int high) {
      if (node.contains(key)) {
        out = static_cast<int>(f.integer(node[key], path + "/" + key, low, high));
      }
    };
    const auto real = [&](const char* key, double& out, double low, bool open) {
      if (!node.contains(key)) return;
      const double v = f.number(node[key], path + "/" + key);
      if (open ? !(v > low) : !(v >= low)) {
        f.fail(path + "/" + key, std::string("expected a number ") + (open ? "> " : ">= ") +
                                     std::to_string(low) + ", got " + node[key].dump());
      }
      out = v;
    };
    integer("max_evaluations", p.max_evaluations, 1, 10'000'000);
    integer("max_rounds", p.max_rounds, 1, 100'000);
    real("ftol_rel", p.ftol_rel, 0.0, false);
    real("xtol_rel", p.xtol_rel, 0.0, false);
    real("converged_rel", p.converged_rel, 0.0, false);
    integer("memory", p.memory, 1, 1000);
    real("constraint_tol", p.constraint_tol, 0.0, true);
    integer("candidates", s.candidates, 1, 10000);
    real("distinct_distance", s.distinct_distance, 0.0, false);
  }
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    f.fail(path, e.what());
  }
  return s;
}

Json polish_settings_json(const MethodSettings& s) {
  Json out = Json::object();
  out["algorithm"] = to_string(s.polish.algorithm);
  out["max_evaluations"] = s.polish.max_evaluations;
  out["max_rounds"] = s.polish.max_rounds;
  out["ftol_rel"] = s.polish.ftol_rel;
  out["xtol_rel"] = s.polish.xtol_rel;
  out["converged_rel"] = s.polish.converged_rel;
  out["memory"] = s.polish.memory;
  out["constraint_tol"] = s.polish.constraint_tol;
  out["candidates"] = s.candidates;
  out["distinct_distance"] = s.distinct_distance;
  return out;
}

// [SECTION] state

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

PolishState read_polish_state(const Json& node, const std::string& path,
                              const std::string& source_name) {
  const Fields f(source_name);
  const std::vector<std::string> keys = {
      "point",       "objective", "J",      "energy", "constraint_violation", "feasible", "rounds",
      "evaluations", "converged", "status", "history"};
  f.only_keys(node, path, keys);
  f.require_keys(node, path, keys);
  PolishState p;
  const std::vector<double> point = f.numbers(node["point"], path + "/point");
  if (point.empty()) f.fail(path + "/point", "expected at least one value");
  p.point =
      Eigen::Map<const Eigen::VectorXd>(point.data(), static_cast<Eigen::Index>(point.size()));
  p.objective = f.number(node["objective"], path + "/objective");
  p.cost = f.number(node["J"], path + "/J");
  p.energy = f.number(node["energy"], path + "/energy");
  p.constraint_violation = f.number(node["constraint_violation"], path + "/constraint_violation");
  p.feasible = f.boolean(node["feasible"], path + "/feasible");
  p.rounds = static_cast<int>(
      f.integer(node["rounds"], path + "/rounds", 0, std::numeric_limits<int>::max()));
  p.evaluations = f.integer(node["evaluations"], path + "/evaluations", 0,
                            std::numeric_limits<std::int64_t>::max());
  p.converged = f.boolean(node["converged"], path + "/converged");
  p.status = f.text(node["status"], path + "/status");
  p.history = f.numbers(node["history"], path + "/history");
  if (p.history.size() != static_cast<std::size_t>(p.rounds) + 1) {
    f.fail(path + "/history", "expected " + std::to_string(p.rounds + 1) +
                                  " values (the start and one per round), got " +
                                  std::to_string(p.history.size()));
  }
  return p;
}

MethodState method_state(const Session& session, const std::string& source_name) {
  MethodState state;
  if (!session.result) return state;
  const Fields f(source_name);
  const RunResult& r = *session.result;
  if (r.swarm) {
    state.swarm = *r.swarm;
    state.pso_target = r.swarm->iteration;
    state.method = Method::kPso;
  }
  const Json& node = r.polish;
  if (node.is_null()) return state;
  const std::string path = "/result/polish";
  f.only_keys(node, path, {"method", "pso_target", "round_target", "polished_at", "runs"});
  f.require_keys(node, path, {"method", "pso_target", "round_target", "polished_at", "runs"});
  try {
    state.method = parse_method(f.text(node["method"], path + "/method"));
  } catch (const std::invalid_argument& e) {
    f.fail(path + "/method", e.what());
  }
  constexpr std::int64_t kMaxInt = std::numeric_limits<int>::max();
  state.pso_target =
      static_cast<int>(f.integer(node["pso_target"], path + "/pso_target", 0, kMaxInt));
  state.polish_round_target =
      static_cast<int>(f.integer(node["round_target"], path + "/round_target", 0, kMaxInt));
  state.polished_at =
      static_cast<int>(f.integer(node["polished_at"], path + "/polished_at", -1, kMaxInt));
  const Json& runs = node["runs"];
  if (!runs.is_array()) f.fail(path + "/runs", "expected an array, got " + runs.dump());
  for (std::size_t k = 0; k < runs.size(); ++k) {
    state.polishes.push_back(
        read_polish_state(runs[k], path + "/runs/" + std::to_string(k), source_name));
  }
  if (uses_pso(state.method) && state.swarm.empty()) {
    f.fail(path + "/method", std::string("method ") + to_string(state.method) +
                                 " needs result.swarm, which is missing");
  }
  if (uses_pso(state.method) && state.pso_target < state.swarm.iteration) {
    f.fail(path + "/pso_target",
           "expected an iteration >= the swarm's (" + std::to_string(state.swarm.iteration) + ")");
  }
  return state;
}

void store_method_state(Session& session, const FlipProblem& problem, const MethodState& state,
                        double seconds) {
  const double previous = session.result ? session.result->seconds : 0.0;
  const MethodBest best = best_of(state);
  const Evaluation e = problem.evaluate(best.decision);
  set_decision_vector(session, best.decision);
  RunResult r = RunResult::from_evaluation(e);
  if (!state.swarm.empty()) {
    r.history = state.swarm.history;
    r.iterations = state.swarm.iteration;
    r.evaluations = state.swarm.evaluations;
    r.swarm = state.swarm;
  }
  if (uses_polish(state.method)) {
    Json runs = Json::array();
    double polished = std::numeric_limits<double>::infinity();
    for (const PolishState& p : state.polishes) {
      runs.push_back(polish_state_json(p));
      r.evaluations += p.evaluations;
      if (p.feasible) polished = std::min(polished, p.cost);
    }
    if (std::isfinite(polished)) r.history.push_back(polished);  // the best J after the polish
    r.polish = Json::object();
    r.polish["method"] = to_string(state.method);
    r.polish["pso_target"] = state.pso_target;
    r.polish["round_target"] = state.polish_round_target;
    r.polish["polished_at"] = state.polished_at;
    r.polish["runs"] = runs;
  }
  r.seconds = previous + seconds;
  session.result = std::move(r);
}

void validate_polish(const Session& session, const std::string& source_name) {
  (void)method_settings(session, source_name);
  const MethodState state = method_state(session, source_name);
  const ControlsConfig& c = session.controls;
  const int per_input =
      c.basis == BasisKind::kFourier ? 2 * c.harmonics + 1 : c.intervals + (c.zero_ends ? -1 : 1);
  const int dimension = kInputDim * per_input;
  for (std::size_t k = 0; k < state.polishes.size(); ++k) {
    const Eigen::Index size = state.polishes[k].point.size();
    if (size != dimension) {
      throw SessionError(source_name, "/result/polish/runs/" + std::to_string(k) + "/point",
                         "expected " + std::to_string(dimension) +
                             " values (the free coefficients of the controls), got " +
                             std::to_string(size));
    }
  }
}

}  // namespace felis
