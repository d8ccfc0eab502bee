// The cross-field checks of a session (parameters.hpp: validate_session).
#include <cmath>
#include <cstdio>

#include "felis/session/parameters.hpp"

namespace felis {

namespace {

// Failures name the session's source and the JSON path.
struct Failure {
  const std::string& source;
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw SessionError(source, path, message);
  }
};

// A number as "%g" writes it, for messages.
std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

}  // namespace

// [SECTION] validation
void validate_session(const Session& session, const std::string& source_name) {
  const Failure invalid{source_name};
  for (const Parameter& p : parameters()) {
    const ParameterValue value = p.get(session);
    if (auto problem = check_value(p, value)) {
      invalid.fail(p.json_pointer(), *problem + ", got " + format_value(value));
    }
  }
  try {
    rk4_step_count(session.problem.duration, session.problem.dt);
  } catch (const std::invalid_argument& e) {
    invalid.fail("/problem/dt", e.what());
  }
  try {
    validate(session.problem);
  } catch (const std::invalid_argument& e) {
    invalid.fail("/problem", e.what());
  }

  const ControlsConfig& c = session.controls;
  const std::string key =
      c.basis == BasisKind::kSpline ? "/controls/knots" : "/controls/coefficients";
  for (int j = 0; j < kInputDim; ++j) {
    const auto& values = c.coefficients[j];
    const std::string path = key + "/" + std::to_string(j);
    if (static_cast<int>(values.size()) != c.values_per_input()) {
      invalid.fail(path, "expected " + std::to_string(c.values_per_input()) + " numbers, got " +
                             std::to_string(values.size()));
    }
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (!std::isfinite(values[k])) {
        invalid.fail(path + "/" + std::to_string(k), "expected a finite number");
      }
    }
    if (c.basis == BasisKind::kSpline && c.zero_ends) {
      for (std::size_t k : {std::size_t{0}, values.size() - 1}) {
        if (values[k] != 0.0) {
          invalid.fail(path + "/" + std::to_string(k),
                       "expected 0: controls.zero_ends fixes the first and last knot values, got " +
                           number_text(values[k]));
        }
      }
    }
  }

  // The decision vector's size, from the basis (which owns the map from the stored values).
  int dimension = 0;
  try {
    dimension = make_basis(session)->dimension();
  } catch (const SessionError& e) {
    invalid.fail(e.path(), e.message());
  }

  const PsoSettings& pso = session.optimizer.pso;
  if (!(pso.init_low < pso.init_high)) {
    invalid.fail("/optimizer/pso/init_high", "expected a number > init_low (" +
                                                 number_text(pso.init_low) + "), got " +
                                                 number_text(pso.init_high));
  }
  if (pso.bound_low.has_value() != pso.bound_high.has_value()) {
    invalid.fail(pso.bound_low ? "/optimizer/pso/bound_high" : "/optimizer/pso/bound_low",
                 "bound_low and bound_high are both numbers (bounds on) or both null (off)");
  }
  if (pso.bound_low && !(*pso.bound_low < *pso.bound_high)) {
    invalid.fail("/optimizer/pso/bound_high", "expected a number > bound_low (" +
                                                  number_text(*pso.bound_low) + "), got " +
                                                  number_text(*pso.bound_high));
  }
  try {
    validate(pso);
  } catch (const std::invalid_argument& e) {
    invalid.fail("/optimizer/pso", e.what());
  }
  // The swarm's size limit, whatever the method: `--method pso` may run any session.
  try {
    check_swarm_size(dimension, pso.particles);
  } catch (const std::invalid_argument& e) {
    invalid.fail("/optimizer/pso/particles", e.what());
  }
  // The polish follows the exact gradients of the RK4 steps (make_sensitivity_workspace).
  if (session.optimizer.method != "pso" && session.problem.integrator != Integrator::kRk4) {
    invalid.fail("/optimizer/method", "\"" + session.optimizer.method +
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
    if (s.dimension() != dimension) {
      invalid.fail(path + "/positions/0",
                   "expected " + std::to_string(dimension) +
                       " values (the free coefficients of the controls), got " +
                       std::to_string(s.dimension()));
    }
    if (s.particles() != pso.particles) {
      invalid.fail(path + "/positions", "expected " + std::to_string(pso.particles) +
                                            " particles (optimizer.pso.particles), got " +
                                            std::to_string(s.particles()));
    }
    if (s.seed != pso.seed) {
      invalid.fail(path + "/seed", "expected the seed of optimizer.pso.seed (" +
                                       std::to_string(pso.seed) + "), got " +
                                       std::to_string(s.seed));
    }
    if (s.history.size() != static_cast<std::size_t>(s.iteration) + 1) {
      invalid.fail(path + "/history", "expected " +
                                          std::to_string(static_cast<long long>(s.iteration) + 1) +
                                          " values (one per iteration and the initial one), got " +
                                          std::to_string(s.history.size()));
    }
  }
  // The polish's settings, and a stored polish that fits the swarm and the controls.
  (void)method_settings(session, source_name);
  const MethodState state = method_state(session, source_name);
  for (std::size_t k = 0; k < state.polishes.size(); ++k) {
    const Eigen::Index size = state.polishes[k].point.size();
    if (size != dimension) {
      invalid.fail("/result/polish/runs/" + std::to_string(k) + "/point",
                   "expected " + std::to_string(dimension) +
                       " values (the free coefficients of the controls), got " +
                       std::to_string(size));
    }
  }
  if (!state.mlsl.empty() && state.mlsl.point.size() != dimension) {
    invalid.fail("/result/mlsl/point", "expected " + std::to_string(dimension) +
                                           " values (the free coefficients of the controls), got " +
                                           std::to_string(state.mlsl.point.size()));
  }
  // What only the engine knows (e.g. the input table's size limit), so that a session that loads
  // is one every command can use.
  try {
    make_problem(session);
  } catch (const SessionError& e) {
    invalid.fail(e.path(), e.message());
  }
}

}  // namespace felis
