// What the stagnation hand-over of pso+polish costs and reaches on the paper preset: for each seed,
// the optimisation's CPU time (the process CPU clock around begin_run and the driver's units, the
// session's thread setting, and also one thread), the iteration the PSO handed over at, the polish
// evaluations and the best J, with their medians. The settings are those of
// `felis optimize sessions/paper.json --method pso+polish`; --set KEY=VALUE changes any of them.
//
//   build/bench/handover_bench [--session sessions/paper.json] [--seeds 1..10] [--repeats 5]
//                              [--set optimizer.polish.handover_window=0 ...]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "felis/polish/method.hpp"
#include "felis/session/files.hpp"
#include "felis/session/parameters.hpp"
#include "felis/session/session.hpp"

namespace felis {
namespace {

double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

struct Outcome {
  double cpu_ms = 0.0;  // the fastest of the repeats (the others only add noise of the machine)
  int handed_over_at = 0;
  long long polish_evaluations = 0;
  double cost = 0.0;
};

// One whole run as the CLI does it: a fresh swarm, the session's iterations, the driver's units.
// The driver (and its workers) is made before the clock starts, as `felis optimize` keeps it.
Outcome run_once(const FlipProblem& problem, const MethodSettings& settings, int iterations,
                 int repeats) {
  Outcome out;
  out.cpu_ms = 1e300;
  const MethodDriver driver(settings);
  for (int r = 0; r < repeats; ++r) {
    MethodState state;
    const double begin = process_cpu_ms();
    begin_run(problem, settings, state, iterations, std::nullopt);
    while (driver.advance(problem, state)) {
    }
    out.cpu_ms = std::min(out.cpu_ms, process_cpu_ms() - begin);
    out.handed_over_at = state.polished_at;
    out.polish_evaluations = 0;
    for (const PolishState& p : state.polishes) out.polish_evaluations += p.evaluations;
    out.cost = best_of(state).cost;
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

int bench(int argc, char** argv) {
  std::string path = "sessions/paper.json";
  int first = 1, last = 10, repeats = 5;
  std::vector<std::string> sets = {"optimizer.method=pso+polish"};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--session" && has_value) {
      path = argv[++i];
    } else if (arg == "--seeds" && has_value) {
      const std::string range = argv[++i];
      const std::size_t dots = range.find("..");
      first = std::atoi(range.substr(0, dots).c_str());
      last = dots == std::string::npos ? first : std::atoi(range.substr(dots + 2).c_str());
    } else if (arg == "--repeats" && has_value) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--set" && has_value) {
      sets.emplace_back(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: handover_bench [--session FILE] [--seeds A..B] [--repeats N] "
                   "[--set KEY=VALUE]...\n");
      return 2;
    }
  }
  Session session = load_session(path);
  for (const std::string& s : sets) apply_setting(session, s);
  const FlipProblem problem = make_problem(session);
  MethodSettings settings = method_settings(session, path);
  MethodSettings one_thread = settings;
  one_thread.pso.threads = 1;
  const int iterations = session.optimizer.iterations;
  std::printf(
      "%s, %s, %d iterations planned, hand-over window %d, rel %g, %d candidates, "
      "threads %d (0: all cores); CPU time: the fastest of %d runs\n",
      path.c_str(), to_string(settings.method), iterations, settings.handover_window,
      settings.handover_rel, settings.candidates, settings.pso.threads, repeats);
  std::printf(
      "| seed | handed over at | polish evaluations | J | CPU, threads %d [ms] | CPU, 1 "
      "thread [ms] |\n|---|---|---|---|---|---|\n",
      settings.pso.threads);
  std::vector<double> cpu, cpu1, at, evaluations;
  double worst = 0.0;
  for (int seed = first; seed <= last; ++seed) {
    settings.pso.seed = one_thread.pso.seed = static_cast<std::uint64_t>(seed);
    const Outcome o = run_once(problem, settings, iterations, repeats);
    const Outcome o1 = run_once(problem, one_thread, iterations, repeats);
    if (o1.cost != o.cost || o1.handed_over_at != o.handed_over_at) {
      std::fprintf(stderr, "seed %d: one thread gave another result\n", seed);
      return 1;
    }
    std::printf("| %d | %d | %lld | %.4f | %.1f | %.1f |\n", seed, o.handed_over_at,
                o.polish_evaluations, o.cost, o.cpu_ms, o1.cpu_ms);
    std::fflush(stdout);
    cpu.push_back(o.cpu_ms);
    cpu1.push_back(o1.cpu_ms);
    at.push_back(o.handed_over_at);
    evaluations.push_back(static_cast<double>(o.polish_evaluations));
    worst = std::max(worst, o.cost);
  }
  std::printf("| median | %.1f | %.0f | %.4f (worst) | %.1f | %.1f |\n", median(at),
              median(evaluations), worst, median(cpu), median(cpu1));
  return 0;
}

}  // namespace
}  // namespace felis

int main(int argc, char** argv) {
  try {
    return felis::bench(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "handover_bench: %s\n", e.what());
    return 2;
  }
}
