// The mlsl method: NLopt's G_MLSL_LDS with L-BFGS on the exact gradient, one MLSL run per unit.
#include "felis/polish/mlsl.hpp"
#include "felis/checks.hpp"

#include <nlopt.h>

#include <algorithm>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "felis/polish/gradient.hpp"
#include "felis/pso.hpp"

namespace felis {

void validate(const MlslSettings& s) {
  require(s.max_evaluations >= 1 && s.max_evaluations <= 10'000'000,
          "max_evaluations must be in [1, 10000000], got " + std::to_string(s.max_evaluations));
  require(s.samples >= 0 && s.samples <= 100'000,
          "samples must be in [0, 100000], got " + std::to_string(s.samples));
  require(s.local_max_evaluations >= 1 && s.local_max_evaluations <= 10'000'000,
          "local_max_evaluations must be in [1, 10000000], got " +
              std::to_string(s.local_max_evaluations));
  require_finite_nonnegative(s.local_ftol_rel, "local_ftol_rel");
  require_finite_nonnegative(s.local_xtol_rel, "local_xtol_rel");
  require(s.memory >= 1 && s.memory <= 1000,
          "memory must be in [1, 1000], got " + std::to_string(s.memory));
  require(s.units >= 1 && s.units <= 1'000'000,
          "units must be in [1, 1000000], got " + std::to_string(s.units));
}

namespace {

const char* result_name(nlopt_result result) {
  switch (result) {
    case NLOPT_SUCCESS:
      return "success";
    case NLOPT_MAXEVAL_REACHED:
      return "max_evaluations reached";
    case NLOPT_FTOL_REACHED:
      return "ftol_rel reached";
    case NLOPT_XTOL_REACHED:
      return "xtol_rel reached";
    case NLOPT_ROUNDOFF_LIMITED:
      return "roundoff limited";
    case NLOPT_FORCED_STOP:
      return "forced stop";
    case NLOPT_FAILURE:
      return "a local search failed";
    case NLOPT_INVALID_ARGS:
      return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY:
      return "out of memory";
    default:
      return result < 0 ? "failure" : "success";
  }
}

// One unit's callbacks: NLopt works on y in the box; the cost is J at x with
// x_j = y_{perm_j}, or low + high − y_{perm_j} where flip_j.
struct UnitContext {
  const FlipProblem* problem = nullptr;
  nlopt_opt opt = nullptr;
  const std::atomic<bool>* stop = nullptr;
  bool stopped = false;
  std::vector<int> perm;
  std::vector<char> flip;
  double low = 0.0;
  double high = 0.0;
  FlipProblem::Workspace plain;
  SensitivityWorkspace work;
  TerminalJacobian jacobian;
  Eigen::VectorXd x;
  Eigen::VectorXd gradient;
  Eigen::VectorXd best_point;
  double best_cost = 0.0;
  bool have_best = false;
  std::int64_t evaluations = 0;
  std::int64_t gradient_evaluations = 0;

  void to_x(const double* y) {
    for (std::size_t j = 0; j < perm.size(); ++j) {
      const double v = y[perm[j]];
      x[static_cast<Eigen::Index>(j)] = flip[j] ? low + high - v : v;
    }
  }
  void to_y(const Eigen::VectorXd& point, double* y) const {
    for (std::size_t j = 0; j < perm.size(); ++j) {
      const double v = point[static_cast<Eigen::Index>(j)];
      y[perm[j]] = std::clamp(flip[j] ? low + high - v : v, low, high);
    }
  }
};

double objective(unsigned n, const double* y, double* grad, void* data) {
  auto& ctx = *static_cast<UnitContext*>(data);
  if (!ctx.stopped && ctx.stop && ctx.stop->load(std::memory_order_relaxed)) {
    ctx.stopped = true;
    nlopt_force_stop(ctx.opt);
  }
  if (ctx.stopped) {
    if (grad) std::fill(grad, grad + n, 0.0);
    return kInfeasibleCost;
  }
  ctx.to_x(y);
  ++ctx.evaluations;
  double cost = 0.0;
  bool feasible = false;
  if (grad) {
    ++ctx.gradient_evaluations;
    const CostGradient r =
        cost_gradient(*ctx.problem, ctx.x.data(), ctx.gradient.data(), ctx.work, ctx.jacobian);
    cost = r.cost;
    feasible = r.feasible();
    for (std::size_t j = 0; j < ctx.perm.size(); ++j) {
      const double g = feasible ? ctx.gradient[static_cast<Eigen::Index>(j)] : 0.0;
      grad[ctx.perm[j]] = ctx.flip[j] ? -g : g;
    }
  } else {
    cost = ctx.problem->fitness(ctx.x.data(), ctx.plain);
    feasible = cost < kInfeasibleCost;
  }
  if (feasible && (!ctx.have_best || cost < ctx.best_cost)) {
    ctx.best_point = ctx.x;
    ctx.best_cost = cost;
    ctx.have_best = true;
  }
  return cost;
}

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using OptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

}  // namespace

void mlsl_check_compatible(const FlipProblem& problem, const MlslState& state) {
  require(!state.empty(), "the mlsl run has no point: initialise it first");
  require(state.point.size() == problem.dimension(),
          "the mlsl point has " + std::to_string(state.point.size()) +
              " values, the problem needs " + std::to_string(problem.dimension()));
  require(state.point.allFinite(), "the mlsl point has a non-finite value");
  require(state.units >= 0 && state.unit_target >= 0 && state.evaluations >= 0 &&
              state.gradient_evaluations >= 0 && state.gradient_evaluations <= state.evaluations,
          "the mlsl state has a negative or inconsistent count");
}

MlslState mlsl_initialize(const FlipProblem& problem, const Eigen::VectorXd& start,
                          std::uint64_t seed) {
  (void)make_sensitivity_workspace(problem);  // throws for a non-RK4 problem, with the reason
  MlslState state;
  state.seed = seed;
  state.point = start;
  mlsl_check_compatible(problem, state);
  state.cost = problem.fitness(start);
  state.feasible = state.cost < kInfeasibleCost;
  state.evaluations = 1;
  state.status = "initialised";
  state.history.push_back(state.cost);
  return state;
}

bool mlsl_step(const FlipProblem& problem, const MlslSettings& settings, const MlslBox& box,
               MlslState& state, const std::atomic<bool>* stop) {
  validate(settings);
  mlsl_check_compatible(problem, state);
  require(box.low < box.high, "the mlsl search box is empty");
  const auto n = static_cast<unsigned>(problem.dimension());
  UnitContext ctx;
  ctx.problem = &problem;
  ctx.stop = stop;
  ctx.low = box.low;
  ctx.high = box.high;
  ctx.plain = problem.make_workspace();
  ctx.work = make_sensitivity_workspace(problem);
  ctx.jacobian.resize(kStateDim, problem.dimension());
  ctx.x.resize(problem.dimension());
  ctx.gradient.resize(problem.dimension());
  // NLopt's MLSL ends its whole run when one local search fails (L-BFGS's line search finding no
  // lower point, e.g. from a start whose neighbourhood leaves the domain, where J has no
  // gradient). The unit then starts MLSL again, in a new frame, from the best point so far, with
  // the evaluations left, until the budget is spent or a run ends otherwise.
  const auto unit = static_cast<std::uint64_t>(state.units);
  nlopt_result result = NLOPT_SUCCESS;
  int restarts = 0;
  for (std::uint64_t run = 0;; ++run) {
    const std::int64_t left = settings.max_evaluations - ctx.evaluations;
    if (left < 2) break;
    // The run's frame: a permutation (Fisher–Yates) and reflections, a pure function of
    // (seed, unit, run).
    const Eigen::VectorXd from = ctx.have_best ? ctx.best_point : state.point;
    ctx.perm.resize(n);
    std::iota(ctx.perm.begin(), ctx.perm.end(), 0);
    ctx.flip.assign(n, 0);
    for (unsigned j = 0; j < n; ++j) {
      const unsigned rest = n - j;
      const auto pick = std::min(
          rest - 1, static_cast<unsigned>(counter_uniform(state.seed, unit, 1, j, run) * rest));
      std::swap(ctx.perm[j], ctx.perm[j + pick]);
      ctx.flip[j] = counter_uniform(state.seed, unit, 2, j, run) < 0.5 ? 1 : 0;
    }
    OptHandle opt(nlopt_create(NLOPT_G_MLSL_LDS, n));
    OptHandle local(nlopt_create(NLOPT_LD_LBFGS, n));
    if (!opt || !local) throw std::runtime_error("NLopt could not create the optimiser");
    ctx.opt = opt.get();
    nlopt_set_ftol_rel(local.get(), settings.local_ftol_rel);
    nlopt_set_xtol_rel(local.get(), settings.local_xtol_rel);
    nlopt_set_maxeval(local.get(), settings.local_max_evaluations);
    nlopt_set_vector_storage(local.get(), static_cast<unsigned>(settings.memory));
    nlopt_set_local_optimizer(opt.get(), local.get());
    nlopt_set_lower_bounds1(opt.get(), box.low);
    nlopt_set_upper_bounds1(opt.get(), box.high);
    nlopt_set_maxeval(opt.get(), static_cast<int>(left));
    if (settings.samples > 0) {
      nlopt_set_population(opt.get(), static_cast<unsigned>(settings.samples));
    }
    nlopt_set_min_objective(opt.get(), objective, &ctx);
    std::vector<double> y(n);
    ctx.to_y(from, y.data());
    double final_value = 0.0;
    result = nlopt_optimize(opt.get(), y.data(), &final_value);
    if (ctx.stopped) return false;
    if (result == NLOPT_INVALID_ARGS || result == NLOPT_OUT_OF_MEMORY) {
      throw std::runtime_error(std::string("NLopt's MLSL failed: ") + result_name(result));
    }
    if (result != NLOPT_FAILURE) break;
    ++restarts;
  }
  state.units += 1;
  state.evaluations += ctx.evaluations;
  state.gradient_evaluations += ctx.gradient_evaluations;
  state.status = result_name(result);
  if (restarts > 0) {
    state.status += ", after " + std::to_string(restarts) + " restart" + (restarts > 1 ? "s" : "") +
                    " (a local search failed)";
  }
  if (ctx.have_best && (!state.feasible || ctx.best_cost < state.cost)) {
    state.point = ctx.best_point;
    state.cost = ctx.best_cost;
    state.feasible = true;
  }
  state.history.push_back(state.cost);
  return true;
}

}  // namespace felis
