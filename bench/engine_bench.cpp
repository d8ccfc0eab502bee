// Engine benchmarks: one cost evaluation (the optimiser's hot path), the whole Table I run
// (500 iterations × 20 particles), and the peak memory of such a run.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <memory>

#include "felis/pso.hpp"

namespace {

felis::FlipProblem paper_problem() {
  return felis::FlipProblem(felis::ModelParams{}, felis::ProblemSettings{},
                            std::make_shared<felis::CubicSplineBasis>(2.5, 5, true));
}

void BM_FitnessOneEvaluation(benchmark::State& state) {
  const felis::FlipProblem problem = paper_problem();
  felis::FlipProblem::Workspace work = problem.make_workspace();
  Eigen::VectorXd z = felis::paper_printed_optimum();
  for (auto _ : state) {
    benchmark::DoNotOptimize(problem.fitness(z.data(), work));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FitnessOneEvaluation);

// A batch of 20 evaluations, the swarm's size, on one thread (SIMD lanes across particles).
void BM_FitnessSwarmOfTwenty(benchmark::State& state) {
  const felis::FlipProblem problem = paper_problem();
  Eigen::MatrixXd positions(12, 20);
  for (int i = 0; i < 20; ++i) positions.col(i) = felis::paper_printed_optimum() * (0.5 + 0.05 * i);
  Eigen::VectorXd costs(20);
  felis::FlipProblem::Workspace work = problem.make_workspace();
  for (auto _ : state) {
    problem.fitness_batch(positions.data(), 20, costs.data(), work);
    benchmark::DoNotOptimize(costs.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * 20);
}
BENCHMARK(BM_FitnessSwarmOfTwenty);

void BM_TableIRun(benchmark::State& state) {
  const felis::FlipProblem problem = paper_problem();
  felis::PsoSettings settings;
  settings.threads = static_cast<int>(state.range(0));
  const felis::Pso pso(settings);
  double best = 0.0;
  for (auto _ : state) {
    felis::Swarm swarm = pso.initialize(problem);
    pso.run(problem, swarm, 500);
    best = swarm.global_best_cost;
    // The const overload: Google Benchmark 1.7's "+m,r" one miscompiles with GCC 12 (it clobbered
    // this double).
    benchmark::DoNotOptimize(static_cast<const double&>(best));
  }
  state.counters["J"] = best;
  state.counters["evaluations"] = 20 + 500 * 20;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MiB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_TableIRun)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
