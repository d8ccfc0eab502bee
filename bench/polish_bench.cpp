// Speed of the exact gradients and the polish: J alone, J with ∂J/∂c, the x(T) Jacobian, one
// L-BFGS polish from a PSO point, and whole pso+polish runs of the paper preset per seed.
#include <benchmark/benchmark.h>

#include <memory>

#include "felis/polish/gradient.hpp"
#include "felis/polish/method.hpp"

namespace felis {
namespace {

FlipProblem paper_problem() {
  return FlipProblem(ModelParams{}, ProblemSettings{},
                     std::make_shared<CubicSplineBasis>(2.5, 5, true));
}

Eigen::VectorXd pso_point(const FlipProblem& problem) {
  PsoSettings s;
  s.threads = 1;
  const Pso pso(s);
  Swarm swarm = pso.initialize(problem);
  pso.run(problem, swarm, 50);
  return swarm.global_best;
}

void BM_Fitness(benchmark::State& state) {
  const FlipProblem problem = paper_problem();
  const Eigen::VectorXd c = pso_point(problem);
  FlipProblem::Workspace work = problem.make_workspace();
  for (auto _ : state) benchmark::DoNotOptimize(problem.fitness(c.data(), work));
}
BENCHMARK(BM_Fitness);

void BM_CostGradient(benchmark::State& state) {
  const FlipProblem problem = paper_problem();
  const Eigen::VectorXd c = pso_point(problem);
  SensitivityWorkspace work = make_sensitivity_workspace(problem);
  Eigen::VectorXd gradient(problem.dimension());
  TerminalJacobian jacobian(kStateDim, problem.dimension());
  for (auto _ : state) {
    benchmark::DoNotOptimize(cost_gradient(problem, c.data(), gradient.data(), work, jacobian));
    benchmark::DoNotOptimize(gradient.data());
  }
}
BENCHMARK(BM_CostGradient);

// The same J and gradient by the adjoint (reverse) pass, which the L-BFGS polish uses.
void BM_CostGradientAdjoint(benchmark::State& state) {
  const FlipProblem problem = paper_problem();
  const Eigen::VectorXd c = pso_point(problem);
  SensitivityWorkspace work = make_sensitivity_workspace(problem);
  Eigen::VectorXd gradient(problem.dimension());
  for (auto _ : state) {
    benchmark::DoNotOptimize(cost_gradient_adjoint(problem, c.data(), gradient.data(), work));
    benchmark::DoNotOptimize(gradient.data());
  }
}
BENCHMARK(BM_CostGradientAdjoint);

void BM_ModelJacobians(benchmark::State& state) {
  const ModelParams model;
  State x = paper_initial_state();
  x[kMeanTwistRate] = 0.7;
  x[kDiffTwistRate] = -0.3;
  const Input u(1.0, -2.0, 0.5);
  StateMatrix fx;
  InputMatrix fu;
  for (auto _ : state) {
    tksm_jacobians(model, x, u, fx, fu);
    benchmark::DoNotOptimize(fx.data());
  }
}
BENCHMARK(BM_ModelJacobians);

void BM_PolishLbfgs(benchmark::State& state) {
  const FlipProblem problem = paper_problem();
  const Eigen::VectorXd start = pso_point(problem);
  const Polish polish(PolishSettings{});
  for (auto _ : state) {
    PolishState p = polish.initialize(problem, start);
    polish.run_to_convergence(problem, p);
    state.counters["J"] = p.cost;
    state.counters["evaluations"] = static_cast<double>(p.evaluations);
  }
}
BENCHMARK(BM_PolishLbfgs)->Unit(benchmark::kMillisecond);

void BM_PolishConstrained(benchmark::State& state) {
  const FlipProblem problem = paper_problem();
  const Eigen::VectorXd start = pso_point(problem);
  PolishSettings settings;
  settings.algorithm = PolishAlgorithm::kConstrained;
  const Polish polish(settings);
  for (auto _ : state) {
    PolishState p = polish.initialize(problem, start);
    polish.run_to_convergence(problem, p);
    state.counters["energy"] = p.energy;
    state.counters["violation"] = p.constraint_violation;
  }
}
BENCHMARK(BM_PolishConstrained)->Unit(benchmark::kMillisecond);

// Args: seed, PSO iterations. Table I's settings, both cores.
void BM_PsoPlusPolish(benchmark::State& state) {
  const FlipProblem problem = paper_problem();
  MethodSettings settings;
  settings.pso.seed = static_cast<std::uint64_t>(state.range(0));
  settings.pso.threads = 2;
  for (auto _ : state) {
    MethodState run;
    run_method(problem, settings, run, static_cast<int>(state.range(1)), std::nullopt);
    state.counters["J"] = best_of(run).cost;
    state.counters["pso_J"] = run.swarm.global_best_cost;
  }
}
BENCHMARK(BM_PsoPlusPolish)
    ->ArgsProduct({benchmark::CreateDenseRange(1, 10, 1), {100, 500}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace felis

BENCHMARK_MAIN();
