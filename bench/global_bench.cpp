// Which of NLopt's global algorithms to offer beside pso+polish: on the paper preset (D = 12), J
// reached, evaluations and CPU time of G_MLSL_LDS with L-BFGS on the exact gradient (felis's
// `mlsl` method, one unit) against GN_CRS2_LM, GN_ISRES, GD_STOGO and GN_DIRECT_L, each followed
// by the L-BFGS polish, at a few evaluation budgets, seeds 1–5, on one thread. The box is the
// PSO's init box ±8; every run starts from the same random point of it per seed (the method's
// default start, the box's centre, is a row of its own), and "L-BFGS alone" is the polish from
// that point with no global search. StoGO is skipped when NLopt was built without it (Debian's).
// Prints a Markdown table (median [min–max] over the seeds).
//   build/bench/global_bench [budget ...]      (default: 500 1500 5000)
#include <nlopt.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "felis/polish/gradient.hpp"
#include "felis/polish/mlsl.hpp"
#include "felis/polish/polish.hpp"
#include "felis/pso.hpp"

namespace felis {
namespace {

FlipProblem paper_problem() {
  return FlipProblem(ModelParams{}, ProblemSettings{},
                     std::make_shared<CubicSplineBasis>(2.5, 5, true));
}

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Outcome {
  double cost = 0.0;
  long long evaluations = 0;
  double seconds = 0.0;
};

Eigen::VectorXd random_start(const FlipProblem& problem, unsigned seed) {
  Eigen::VectorXd x(problem.dimension());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    x[j] = -8.0 + 16.0 * counter_uniform(seed, 7, static_cast<std::uint64_t>(j), 0, 0);
  }
  return x;
}

struct Plain {
  const FlipProblem* problem = nullptr;
  FlipProblem::Workspace plain;
  SensitivityWorkspace work;
  TerminalJacobian jacobian;
  Eigen::VectorXd gradient;
  long long evaluations = 0;
};

double plain_objective(unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Plain*>(data);
  ++c.evaluations;
  if (!grad) return c.problem->fitness(x, c.plain);
  const CostGradient r = cost_gradient(*c.problem, x, c.gradient.data(), c.work, c.jacobian);
  for (unsigned j = 0; j < n; ++j) grad[j] = r.feasible() ? c.gradient[j] : 0.0;
  return r.cost;
}

// A global NLopt algorithm for `budget` evaluations from a random point of the box, then the
// polish (L-BFGS on the exact gradient, to convergence) from its result.
Outcome global_then_polish(const FlipProblem& problem, nlopt_algorithm algorithm, int budget,
                           unsigned seed) {
  const double begin = cpu_seconds();
  const auto n = static_cast<unsigned>(problem.dimension());
  Plain c;
  c.problem = &problem;
  c.plain = problem.make_workspace();
  c.work = make_sensitivity_workspace(problem);
  c.jacobian.resize(kStateDim, problem.dimension());
  c.gradient.resize(problem.dimension());
  nlopt_srand(seed);
  nlopt_opt opt = nlopt_create(algorithm, n);
  nlopt_set_lower_bounds1(opt, -8.0);
  nlopt_set_upper_bounds1(opt, 8.0);
  nlopt_set_maxeval(opt, budget);
  nlopt_set_min_objective(opt, plain_objective, &c);
  const Eigen::VectorXd start = random_start(problem, seed);
  std::vector<double> x(start.data(), start.data() + n);
  double value = 0.0;
  const nlopt_result result = nlopt_optimize(opt, x.data(), &value);
  nlopt_destroy(opt);
  if (result < 0 && result != NLOPT_ROUNDOFF_LIMITED) {
    std::fprintf(stderr, "global_bench: %s failed (%d)\n", nlopt_algorithm_name(algorithm),
                 static_cast<int>(result));
  }
  const Polish polish(PolishSettings{});
  PolishState p = polish.initialize(problem, Eigen::Map<Eigen::VectorXd>(x.data(), n));
  polish.run_to_convergence(problem, p);
  return {p.cost, c.evaluations + p.evaluations, cpu_seconds() - begin};
}

Outcome polish_alone(const FlipProblem& problem, unsigned seed) {
  const double begin = cpu_seconds();
  const Polish polish(PolishSettings{});
  PolishState p = polish.initialize(problem, random_start(problem, seed));
  polish.run_to_convergence(problem, p);
  return {p.cost, p.evaluations, cpu_seconds() - begin};
}

Outcome mlsl(const FlipProblem& problem, int budget, unsigned seed, bool centre) {
  const double begin = cpu_seconds();
  MlslSettings settings;
  settings.max_evaluations = budget;
  MlslState state = mlsl_initialize(
      problem, centre ? Eigen::VectorXd::Zero(problem.dimension()) : random_start(problem, seed),
      seed);
  mlsl_step(problem, settings, MlslBox{}, state);
  return {state.cost, state.evaluations, cpu_seconds() - begin};
}

std::string summary(std::vector<double> v, const char* format) {
  std::sort(v.begin(), v.end());
  char buffer[160];
  const std::string f = std::string(format) + " [" + format + "–" + format + "]";
  std::snprintf(buffer, sizeof buffer, f.c_str(), v[v.size() / 2], v.front(), v.back());
  return buffer;
}

}  // namespace
}  // namespace felis

int main(int argc, char** argv) {
  using namespace felis;
  std::vector<int> budgets;
  for (int i = 1; i < argc; ++i) budgets.push_back(std::atoi(argv[i]));
  if (budgets.empty()) budgets = {500, 1500, 5000};
  const FlipProblem problem = paper_problem();
  struct Algo {
    const char* name;
    nlopt_algorithm algorithm;
  };
  const std::vector<Algo> algos = {{"L-BFGS alone (the polish), no global search", NLOPT_LD_LBFGS},
                                   {"G_MLSL_LDS + LD_LBFGS, from the box's centre", NLOPT_G_MLSL},
                                   {"G_MLSL_LDS + LD_LBFGS (exact gradient)", NLOPT_G_MLSL_LDS},
                                   {"GN_CRS2_LM, then polish", NLOPT_GN_CRS2_LM},
                                   {"GN_ISRES, then polish", NLOPT_GN_ISRES},
                                   {"GD_STOGO, then polish", NLOPT_GD_STOGO},
                                   {"GN_DIRECT_L, then polish", NLOPT_GN_DIRECT_L}};
  std::printf(
      "| algorithm | budget | J: median [min–max], seeds 1–5 | J <= 34.478 | evaluations "
      "| CPU time [ms] |\n|---|---|---|---|---|---|\n");
  for (const Algo& a : algos) {
    if (std::string(nlopt_algorithm_name(a.algorithm)).find("NOT COMPILED") != std::string::npos) {
      std::printf("| %s | | not in this NLopt build | | | |\n", a.name);
      continue;
    }
    for (int budget : budgets) {
      if (a.algorithm == NLOPT_LD_LBFGS && budget != budgets.front()) continue;
      std::vector<double> costs, evaluations, ms;
      int reached = 0;
      for (unsigned seed = 1; seed <= 5; ++seed) {
        const Outcome o = a.algorithm == NLOPT_LD_LBFGS ? polish_alone(problem, seed)
                          : a.algorithm == NLOPT_G_MLSL ? mlsl(problem, budget, seed, true)
                          : a.algorithm == NLOPT_G_MLSL_LDS
                              ? mlsl(problem, budget, seed, false)
                              : global_then_polish(problem, a.algorithm, budget, seed);
        costs.push_back(o.cost);
        evaluations.push_back(static_cast<double>(o.evaluations));
        ms.push_back(1e3 * o.seconds);
        reached += o.cost <= 34.478 ? 1 : 0;
      }
      const std::string label =
          a.algorithm == NLOPT_LD_LBFGS ? "to convergence" : std::to_string(budget);
      std::printf("| %s | %s | %s | %d/5 | %s | %s |\n", a.name, label.c_str(),
                  summary(costs, "%.4f").c_str(), reached, summary(evaluations, "%.0f").c_str(),
                  summary(ms, "%.0f").c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}
