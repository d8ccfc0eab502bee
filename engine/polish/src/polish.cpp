// The polish: NLopt's L-BFGS on J, or SLSQP on the energy with x(T) = x_f, one NLopt run per round.
// [SECTION] settings and names
// [SECTION] NLopt callbacks
// [SECTION] Polish
#include "felis/polish/polish.hpp"
#include "felis/checks.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "felis/polish/gradient.hpp"

namespace felis {

// [SECTION] settings and names

namespace {

const char* result_name(nlopt_result result) {
  switch (result) {
    case NLOPT_SUCCESS:
      return "success";
    case NLOPT_STOPVAL_REACHED:
      return "stopval reached";
    case NLOPT_FTOL_REACHED:
      return "ftol_rel reached";
    case NLOPT_XTOL_REACHED:
      return "xtol_rel reached";
    case NLOPT_MAXEVAL_REACHED:
      return "max_evaluations reached";
    case NLOPT_MAXTIME_REACHED:
      return "max time reached";
    case NLOPT_FAILURE:
      return "failure";
    case NLOPT_INVALID_ARGS:
      return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY:
      return "out of memory";
    case NLOPT_ROUNDOFF_LIMITED:
      return "roundoff limited";
    case NLOPT_FORCED_STOP:
      return "forced stop";
    default:
      return "unknown result";
  }
}

}  // namespace

const char* to_string(PolishAlgorithm algorithm) {
  return algorithm == PolishAlgorithm::kLbfgs ? "lbfgs" : "slsqp";
}

PolishAlgorithm parse_polish_algorithm(const std::string& name) {
  // NLopt's own names are accepted too.
  if (name == "lbfgs" || name == "LD_LBFGS") return PolishAlgorithm::kLbfgs;
  if (name == "slsqp" || name == "constrained" || name == "LD_SLSQP") {
    return PolishAlgorithm::kConstrained;
  }
  throw std::invalid_argument("unknown polish algorithm '" + name +
                              "': use lbfgs (soft penalty J) or slsqp (x(T) = x_f exactly)");
}

void validate(const PolishSettings& s) {
  require(s.max_evaluations >= 1 && s.max_evaluations <= 10'000'000,
          "max_evaluations must be in [1, 10000000], got " + std::to_string(s.max_evaluations));
  require(s.max_rounds >= 1 && s.max_rounds <= 100'000,
          "max_rounds must be in [1, 100000], got " + std::to_string(s.max_rounds));
  require_finite_nonnegative(s.ftol_rel, "ftol_rel");
  require_finite_nonnegative(s.xtol_rel, "xtol_rel");
  require_finite_nonnegative(s.converged_rel, "converged_rel");
  require(s.memory >= 1 && s.memory <= 1000,
          "memory must be in [1, 1000], got " + std::to_string(s.memory));
  require(std::isfinite(s.constraint_tol) && s.constraint_tol > 0.0,
          "constraint_tol must be a finite number > 0, got " + format_number(s.constraint_tol));
}

// [SECTION] NLopt callbacks

namespace {

// Everything one NLopt run's callbacks need; one per run, so parallel runs share nothing.
struct RoundContext {
  const FlipProblem* problem = nullptr;
  nlopt_opt opt = nullptr;
  const std::atomic<bool>* stop = nullptr;
  bool stopped = false;  // the stop was seen: NLopt is told to end, the round is discarded
  SensitivityWorkspace work;
  TerminalJacobian jacobian;
  Eigen::VectorXd best_point;  // lbfgs: the lowest feasible J seen in this round
  double best_cost = 0.0;
  bool have_best = false;
  std::int64_t evaluations = 0;
};

// True when the run is to stop: then NLopt is told to end the round, and the callback returns at
// once without simulating (the round is discarded, so what it returns does not matter).
bool stopping(RoundContext& ctx) {
  if (!ctx.stopped && ctx.stop && ctx.stop->load(std::memory_order_relaxed)) {
    ctx.stopped = true;
    nlopt_force_stop(ctx.opt);
  }
  return ctx.stopped;
}

// J and ∂J/∂c. At an infeasible point the graded infeasible cost (far above any feasible J) and a
// zero gradient: the line search then sees a failed trial step and shortens it.
double soft_objective(unsigned n, const double* x, double* grad, void* data) {
  auto& ctx = *static_cast<RoundContext*>(data);
  Eigen::Map<Eigen::VectorXd> g(grad, grad ? n : 0);
  if (stopping(ctx)) {
    if (grad) g.setZero();
    return kInfeasibleCost;
  }
  Eigen::VectorXd scratch;
  double* gradient = grad;
  if (!grad) {
    scratch.resize(n);
    gradient = scratch.data();
  }
  // The adjoint pass: the same J, the gradient to round-off, at a third of the forward cost.
  const CostGradient r = cost_gradient_adjoint(*ctx.problem, x, gradient, ctx.work);
  ++ctx.evaluations;
  if (!r.feasible()) {
    if (grad) g.setZero();
    return r.cost;
  }
  if (!ctx.have_best || r.cost < ctx.best_cost) {
    ctx.best_point = Eigen::Map<const Eigen::VectorXd>(x, n);
    ctx.best_cost = r.cost;
    ctx.have_best = true;
  }
  return r.cost;
}

// The energy cᵀGc (per input, summed) and its gradient 2Gc: no simulation needed.
double energy_objective(unsigned n, const double* x, double* grad, void* data) {
  auto& ctx = *static_cast<RoundContext*>(data);
  if (stopping(ctx)) {
    if (grad) std::fill(grad, grad + n, 0.0);
    return 0.0;
  }
  Eigen::VectorXd gradient(n);
  energy_gradient(ctx.problem->basis(), x, gradient.data());
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = gradient;
  return 0.5 * Eigen::Map<const Eigen::VectorXd>(x, n).dot(gradient);
}

// The nine equalities x(T) − x_f = 0 and their Jacobian (NLopt wants it row-major: m × n).
// Outside the domain a large residual with no slope, which SLSQP's line search rejects.
void terminal_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                          void* data) {
  auto& ctx = *static_cast<RoundContext*>(data);
  if (stopping(ctx)) {
    std::fill(result, result + m, 0.0);
    if (grad) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
    return;
  }
  const TerminalSensitivity r = terminal_jacobian(*ctx.problem, x, ctx.jacobian, ctx.work);
  ++ctx.evaluations;
  const State& target = ctx.problem->settings().target;
  if (!r.feasible()) {
    for (unsigned i = 0; i < m; ++i) result[i] = 1e6;
    if (grad) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
    return;
  }
  for (unsigned i = 0; i < m; ++i) result[i] = r.final_state[i] - target[i];
  if (grad) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) =
        ctx.jacobian;
  }
}

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using OptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

}  // namespace

// [SECTION] Polish

Polish::Polish(const PolishSettings& settings) : settings_(settings) {
  validate(settings_);
}

void Polish::check_compatible(const FlipProblem& problem, const PolishState& state) const {
  require(!state.empty(), "the polish has no point: initialise it first");
  require(state.point.size() == problem.dimension(),
          "the polish point has " + std::to_string(state.point.size()) +
              " values, the problem needs " + std::to_string(problem.dimension()));
  require(state.point.allFinite(), "the polish point has a non-finite value");
  require(state.rounds >= 0 && state.evaluations >= 0,
          "the polish state has a negative round or evaluation count");
}

void Polish::refresh(const FlipProblem& problem, PolishState& state) const {
  const Evaluation e = problem.evaluate(state.point);
  state.cost = e.cost;
  state.energy = e.energy;
  state.feasible = e.feasible();
  state.constraint_violation = e.terminal_error.cwiseAbs().maxCoeff();
  state.objective = settings_.algorithm == PolishAlgorithm::kLbfgs ? e.cost : e.energy;
}

PolishState Polish::initialize(const FlipProblem& problem, const Eigen::VectorXd& start) const {
  make_sensitivity_workspace(problem);  // throws for a non-RK4 problem, with the reason
  PolishState state;
  state.point = start;
  check_compatible(problem, state);
  refresh(problem, state);
  state.status = state.feasible ? "initialised" : "start point is outside the domain";
  state.history.push_back(state.objective);
  return state;
}

bool Polish::step(const FlipProblem& problem, PolishState& state,
                  const std::atomic<bool>* stop) const {
  check_compatible(problem, state);
  const unsigned n = static_cast<unsigned>(problem.dimension());
  RoundContext ctx;
  ctx.problem = &problem;
  ctx.work = make_sensitivity_workspace(problem);
  ctx.jacobian.resize(kStateDim, problem.dimension());

  const bool soft = settings_.algorithm == PolishAlgorithm::kLbfgs;
  OptHandle opt(nlopt_create(soft ? NLOPT_LD_LBFGS : NLOPT_LD_SLSQP, n));
  if (!opt) throw std::runtime_error("NLopt could not create the optimiser");
  ctx.opt = opt.get();
  ctx.stop = stop;
  nlopt_set_ftol_rel(opt.get(), settings_.ftol_rel);
  nlopt_set_xtol_rel(opt.get(), settings_.xtol_rel);
  nlopt_set_maxeval(opt.get(), settings_.max_evaluations);
  if (soft) {
    nlopt_set_vector_storage(opt.get(), static_cast<unsigned>(settings_.memory));
    nlopt_set_min_objective(opt.get(), soft_objective, &ctx);
  } else {
    nlopt_set_min_objective(opt.get(), energy_objective, &ctx);
    const std::vector<double> tolerances(kStateDim, settings_.constraint_tol);
    nlopt_add_equality_mconstraint(opt.get(), kStateDim, terminal_constraints, &ctx,
                                   tolerances.data());
  }

  const PolishState before = state;
  std::vector<double> x(state.point.data(), state.point.data() + n);
  double final_value = 0.0;
  const nlopt_result result = nlopt_optimize(opt.get(), x.data(), &final_value);
  if (ctx.stopped) return false;
  state.evaluations += ctx.evaluations;
  state.rounds += 1;
  state.status = result_name(result);

  if (soft) {
    // The lowest feasible J seen, never worse than the start: L-BFGS's own final point is the
    // same except after a failed line search, where NLopt may return the last trial.
    if (ctx.have_best && (!before.feasible || ctx.best_cost < before.cost)) {
      state.point = ctx.best_point;
    }
  } else {
    const Eigen::Map<const Eigen::VectorXd> end(x.data(), n);
    if (end.allFinite()) state.point = end;
  }
  refresh(problem, state);
  if (!soft && !state.feasible && before.feasible) {
    state = before;  // SLSQP stepped outside the domain: keep the last point inside it
    state.rounds += 1;
    state.evaluations += ctx.evaluations;
    state.status = std::string(result_name(result)) + ", ended outside the domain";
  }
  const double change = std::abs(before.objective - state.objective);
  const double scale = std::max(1.0, std::abs(state.objective));
  const bool violation_settled =
      soft || std::abs(before.constraint_violation - state.constraint_violation) <=
                  settings_.constraint_tol;
  state.converged =
      state.feasible && change <= settings_.converged_rel * scale && violation_settled;
  if (result == NLOPT_FAILURE && state.converged) {
    // L-BFGS's line search finds no lower point: what NLopt reports at a minimum in round-off.
    state.status = "converged (NLopt: line search found no lower point)";
  }
  state.history.push_back(state.objective);
  return true;
}

void Polish::run(const FlipProblem& problem, PolishState& state, int rounds) const {
  for (int k = 0; k < rounds; ++k) step(problem, state);
}

int Polish::run_to_convergence(const FlipProblem& problem, PolishState& state) const {
  int taken = 0;
  while (!state.converged && state.rounds < settings_.max_rounds) {
    step(problem, state);
    ++taken;
  }
  return taken;
}

}  // namespace felis
