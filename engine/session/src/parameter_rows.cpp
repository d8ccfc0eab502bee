// The optimiser's rows of the parameter table: the method, the PSO (paper Sec. IV, Table I) and
// the gradient polish (felis/polish/polish.hpp, method.hpp).
#include "parameter_rows.hpp"

// Designated initialisers: see parameters.cpp.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace felis::parameter_rows {

void add_optimizer_rows(std::vector<Parameter>& rows) {
  const Session defaults;
  const PsoSettings pso;
  rows.push_back({
      .key = "optimizer.method",
      .type = ParameterType::kChoice,
      .default_value = std::string(defaults.optimizer.method),
      .choices = optimizer_methods(),
      .tooltip = "Optimisation method",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.method; },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.method = std::get<std::string>(v); },
  });
  rows.push_back({
      .key = "optimizer.iterations",
      .type = ParameterType::kInteger,
      .default_value = integer(defaults.optimizer.iterations),
      .low = 0,
      .high = kMaxIterations,
      .tooltip =
          "Iterations one `felis optimize` runs (a stored swarm continues for this many more)",
      .get = [](const Session& s) -> ParameterValue { return integer(s.optimizer.iterations); },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.iterations = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.warm_start",
      .type = ParameterType::kBoolean,
      .default_value = defaults.optimizer.warm_start,
      .tooltip = "Start particle 0 of a new swarm at the session's current controls",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.warm_start; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.warm_start = as_bool(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.particles",
      .type = ParameterType::kInteger,
      .default_value = integer(pso.particles),
      .low = 1,
      .high = 100000,
      .tooltip = "M, number of particles",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return integer(s.optimizer.pso.particles); },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.pso.particles = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.inertia",
      .type = ParameterType::kReal,
      .default_value = pso.inertia,
      .low = 0.0,
      .high = 10.0,
      .tooltip = "ω, inertia weight of eq. (10)",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.pso.inertia; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.pso.inertia = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.cognitive",
      .type = ParameterType::kReal,
      .default_value = pso.cognitive,
      .low = 0.0,
      .high = 10.0,
      .tooltip = "c1, pull towards the particle's own best",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.pso.cognitive; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.pso.cognitive = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.social",
      .type = ParameterType::kReal,
      .default_value = pso.social,
      .low = 0.0,
      .high = 10.0,
      .tooltip = "c2, pull towards the swarm's best",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.pso.social; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.pso.social = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.init_low",
      .type = ParameterType::kReal,
      .default_value = pso.init_low,
      .low = -1e6,
      .high = 1e6,
      .unit = "N·m",
      .tooltip = "Lower end of the initial box of every coefficient",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.pso.init_low; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.pso.init_low = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.init_high",
      .type = ParameterType::kReal,
      .default_value = pso.init_high,
      .low = -1e6,
      .high = 1e6,
      .unit = "N·m",
      .tooltip = "Upper end of the initial box of every coefficient",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.pso.init_high; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.pso.init_high = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.initial_velocity",
      .type = ParameterType::kReal,
      .default_value = pso.initial_velocity,
      .low = 0.0,
      .high = 100.0,
      .tooltip = "Initial velocities are uniform in ± this times the box width",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.pso.initial_velocity; },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.pso.initial_velocity = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.bound_low",
      .type = ParameterType::kReal,
      .default_value = std::monostate{},
      .low = -1e6,
      .high = 1e6,
      .nullable = true,
      .unit = "N·m",
      .tooltip = "Hard lower bound on positions (null: off, as the paper)",
      .get = [](const Session& s) -> ParameterValue {
        return from_optional(s.optimizer.pso.bound_low);
      },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.pso.bound_low = as_optional_real(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.bound_high",
      .type = ParameterType::kReal,
      .default_value = std::monostate{},
      .low = -1e6,
      .high = 1e6,
      .nullable = true,
      .unit = "N·m",
      .tooltip = "Hard upper bound on positions (null: off, as the paper)",
      .get = [](const Session& s) -> ParameterValue {
        return from_optional(s.optimizer.pso.bound_high);
      },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.pso.bound_high = as_optional_real(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.max_velocity",
      .type = ParameterType::kReal,
      .default_value = std::monostate{},
      .low = 0.0,
      .high = 1e6,
      .low_open = true,
      .nullable = true,
      .unit = "N·m",
      .tooltip = "Clamp |V| per component (null: off, as the paper)",
      .get = [](const Session& s) -> ParameterValue {
        return from_optional(s.optimizer.pso.max_velocity);
      },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.pso.max_velocity = as_optional_real(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.seed",
      .type = ParameterType::kSeed,
      .default_value = pso.seed,
      .low = 0.0,
      .high = 18446744073709551615.0,
      .tooltip = "Seed of the counter-based random generator (64-bit)",
      .resets_run = true,
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.pso.seed; },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.pso.seed = std::get<std::uint64_t>(v); },
  });
  rows.push_back({
      .key = "optimizer.pso.threads",
      .type = ParameterType::kInteger,
      .default_value = integer(pso.threads),
      .low = 0,
      .high = 1024,
      .tooltip = "Threads evaluating the swarm (0: all cores); never changes a result",
      .get = [](const Session& s) -> ParameterValue { return integer(s.optimizer.pso.threads); },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.pso.threads = as_int(v); },
  });

  // The gradient polish (polish and pso+polish; felis/polish/polish.hpp, method.hpp).
  const OptimizerConfig optimizer;
  const PolishSettings& polish = optimizer.polish;
  rows.push_back({
      .key = "optimizer.polish.algorithm",
      .type = ParameterType::kChoice,
      .default_value = std::string(to_string(polish.algorithm)),
      .choices = {"lbfgs", "slsqp"},
      .tooltip = "lbfgs minimises J; slsqp minimises the energy with x(T) = x_f as 9 equality "
                 "constraints",
      .get = [](const Session& s) -> ParameterValue {
        return std::string(to_string(s.optimizer.polish.algorithm));
      },
      .set =
          [](Session& s, const ParameterValue& v) {
            s.optimizer.polish.algorithm = parse_polish_algorithm(std::get<std::string>(v));
          },
  });
  rows.push_back({
      .key = "optimizer.polish.max_evaluations",
      .type = ParameterType::kInteger,
      .default_value = integer(polish.max_evaluations),
      .low = 1,
      .high = 10'000'000,
      .tooltip = "Most objective and gradient evaluations of one polish round (one NLopt run)",
      .get = [](const Session& s) -> ParameterValue {
        return integer(s.optimizer.polish.max_evaluations);
      },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.polish.max_evaluations = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.max_rounds",
      .type = ParameterType::kInteger,
      .default_value = integer(polish.max_rounds),
      .low = 1,
      .high = 100'000,
      .tooltip = "Most rounds each polish runs (fewer when a round improves by < converged_rel)",
      .get = [](const Session& s) -> ParameterValue {
        return integer(s.optimizer.polish.max_rounds);
      },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.polish.max_rounds = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.ftol_rel",
      .type = ParameterType::kReal,
      .default_value = polish.ftol_rel,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .tooltip = "NLopt's relative tolerance on the objective within a round (0: off)",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.polish.ftol_rel; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.polish.ftol_rel = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.xtol_rel",
      .type = ParameterType::kReal,
      .default_value = polish.xtol_rel,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .tooltip = "NLopt's relative tolerance on the decision vector within a round (0: off)",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.polish.xtol_rel; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.polish.xtol_rel = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.converged_rel",
      .type = ParameterType::kReal,
      .default_value = polish.converged_rel,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .tooltip = "A round that lowers the objective by less than this (relative) ends the polish",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.polish.converged_rel; },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.polish.converged_rel = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.memory",
      .type = ParameterType::kInteger,
      .default_value = integer(polish.memory),
      .low = 1,
      .high = 1000,
      .tooltip = "lbfgs: stored corrections (at least the dimension makes it full quasi-Newton)",
      .get = [](const Session& s) -> ParameterValue { return integer(s.optimizer.polish.memory); },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.polish.memory = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.constraint_tol",
      .type = ParameterType::kReal,
      .default_value = polish.constraint_tol,
      .low = 0.0,
      .high = kInf,
      .low_open = true,
      .high_open = true,
      .unit = "rad",
      .tooltip = "slsqp: tolerance on each |x_i(T) − x_f,i|",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.polish.constraint_tol; },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.polish.constraint_tol = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.candidates",
      .type = ParameterType::kInteger,
      .default_value = integer(optimizer.candidates),
      .low = 1,
      .high = 10000,
      .tooltip =
          "pso+polish: polish the global best and up to this many − 1 distinct personal bests",
      .get = [](const Session& s) -> ParameterValue { return integer(s.optimizer.candidates); },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.candidates = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.distinct_distance",
      .type = ParameterType::kReal,
      .default_value = optimizer.distinct_distance,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .unit = "N·m",
      .tooltip = "pso+polish: a further start lies at least this far (Euclidean) from every other",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.distinct_distance; },
      .set = [](Session& s,
                const ParameterValue& v) { s.optimizer.distinct_distance = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.handover_window",
      .type = ParameterType::kInteger,
      .default_value = integer(optimizer.handover_window),
      .low = 0,
      .high = kMaxIterations,
      .tooltip = "pso+polish: the stagnation hand-over's window, in iterations: the polish takes "
                 "over once the best J improved by at most handover_rel over it (0: off)",
      .get = [](const Session& s) -> ParameterValue {
        return integer(s.optimizer.handover_window);
      },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.handover_window = as_int(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.handover_rel",
      .type = ParameterType::kReal,
      .default_value = optimizer.handover_rel,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .tooltip = "pso+polish: the stagnation hand-over's threshold, the best J's relative "
                 "improvement over handover_window iterations",
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.handover_rel; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.handover_rel = as_real(v); },
  });
  rows.push_back({
      .key = "optimizer.polish.handover_min",
      .type = ParameterType::kInteger,
      .default_value = integer(optimizer.handover_min),
      .low = 0,
      .high = kMaxIterations,
      .tooltip = "pso+polish: PSO iterations before the stagnation hand-over may end the PSO phase",
      .get = [](const Session& s) -> ParameterValue { return integer(s.optimizer.handover_min); },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.handover_min = as_int(v); },
  });
  add_mlsl_rows(rows);
}

}  // namespace felis::parameter_rows
