// The baseline of bench/process_bench.sh: the paper's Table I problem (MODEL.md; the same model,
// RK4 with ΔT = 0.05 s, natural cubic splines with zero ends, closed-form energy, penalty τ) as a
// plain scalar objective, written straightforwardly and on its own (no felis code, no SIMD), under
// pagmo2's pso with Table I's settings. Prints J of the best particle after 500 generations.
// Usage: pagmo_baseline [seed]   (seed 1 by default)
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>
#include <string>
#include <utility>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kKnots = 6;     // N = 5 intervals
constexpr int kFree = 4;      // interior knots per input (ends fixed at 0)
constexpr double kT = 2.5;    // T [s]
constexpr double kDt = 0.05;  // ΔT, the RK4 step [s]
constexpr double kTau = 194.85;
constexpr double kI1 = 1.5833, kNu = 0.3158, kLambda = 2.5263;

using State = std::array<double, 9>;
using Input = std::array<double, 3>;

// ẋ = f(x, u), MODEL.md "State equation".
State rhs(const State& x, const Input& u) {
  const double s = std::sin(x[0] / 2), c = std::cos(x[0] / 2);
  const double a = c * c + kNu * s * s, b = (1 + kLambda) * s * s + kNu * c * c;
  const double psi_dot = x[6], phi1_dot = x[7], phi2_dot = x[8];
  const double mix = s * std::cos(x[3]) * phi1_dot / a - c * std::sin(x[3]) * phi2_dot / b;
  State dx;
  dx[0] = psi_dot;
  dx[1] = phi1_dot + phi2_dot;
  dx[2] = phi1_dot - phi2_dot;
  dx[3] = kNu * std::tan(x[5]) * mix;
  dx[4] = -kNu * mix / std::cos(x[5]);
  dx[5] = -kNu * (s * std::sin(x[3]) * phi1_dot / a + c * std::cos(x[3]) * phi2_dot / b);
  const double f4 = 2 * s * c / (1 + kLambda * c * c) *
                    (kLambda / 4 * psi_dot * psi_dot - kNu * kNu / (a * a) * phi1_dot * phi1_dot +
                     (1 + kLambda) * kNu * kNu / (b * b) * phi2_dot * phi2_dot);
  const double f5 = kNu * s / (a * c) * psi_dot * phi1_dot;
  const double f6 = -kNu * c / (b * s) * psi_dot * phi2_dot;
  const double f7 = 2 / (kI1 * (1 + kLambda * c * c));
  const double f8 = a / (2 * kNu * kI1 * c * c);
  const double f9 = b / (2 * kNu * kI1 * (1 + kLambda) * s * s);
  dx[6] = f4 + f7 * u[0];
  dx[7] = f5 + f8 * (u[1] + u[2]);
  dx[8] = f6 + f9 * (u[1] - u[2]);
  return dx;
}

// A natural cubic spline through 6 uniform knots: the knot values and second derivatives M.
struct Spline {
  std::array<double, kKnots> y{};
  std::array<double, kKnots> m{};
  double h = kT / (kKnots - 1);

  explicit Spline(const double* interior) {
    for (int k = 0; k < kFree; ++k) y[k + 1] = interior[k];
    // M_0 = M_N = 0, M_{i−1} + 4 M_i + M_{i+1} = 6 (y_{i−1} − 2 y_i + y_{i+1}) / h² (Thomas).
    std::array<double, kKnots> cp{}, dp{};
    for (int i = 1; i < kKnots - 1; ++i) {
      const double r = 6 * (y[i - 1] - 2 * y[i] + y[i + 1]) / (h * h);
      const double denom = 4 - (i > 1 ? cp[i - 1] : 0);
      cp[i] = 1 / denom;
      dp[i] = (r - (i > 1 ? dp[i - 1] : 0)) / denom;
    }
    for (int i = kKnots - 2; i >= 1; --i) m[i] = dp[i] - cp[i] * m[i + 1];
  }

  double operator()(double t) const {
    int i = static_cast<int>(t / h);
    if (i > kKnots - 2) i = kKnots - 2;
    if (i < 0) i = 0;
    const double b = (t - i * h) / h, a = 1 - b;
    return a * y[i] + b * y[i + 1] +
           ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h * h / 6;
  }

  // ∫_0^T S² dt, exact: on each interval S is a combination of a, b, (a³−a)h²/6, (b³−b)h²/6,
  // whose products integrate to rationals.
  double energy() const {
    double sum = 0;
    for (int i = 0; i + 1 < kKnots; ++i) {
      const double p = y[i], q = y[i + 1], r = m[i] * h * h / 6, w = m[i + 1] * h * h / 6;
      sum += h * ((p * p + q * q) / 3 + p * q / 3 - 2 * (p * r + q * w) * 2 / 15 -
                  2 * (p * w + q * r) * 7 / 60 + (r * r + w * w) * 8 / 105 + 2 * r * w * 31 / 420);
    }
    return sum;
  }
};

struct FlipProblem {
  // J = ∫u·u dt + τ‖x(T) − x_f‖²; a candidate that leaves the domain costs 1e10·(2 − t/T).
  [[nodiscard]] pagmo::vector_double fitness(const pagmo::vector_double& z) const {
    const Spline u1(z.data()), u2(z.data() + kFree), u3(z.data() + 2 * kFree);
    const double energy = u1.energy() + u2.energy() + u3.energy();
    State x{7 * kPi / 12, 0, 0, 0, 0, 0, 0, 0, 0};
    const int steps = static_cast<int>(std::lround(kT / kDt));
    for (int k = 0; k < steps; ++k) {
      const double t = k * kDt;
      const Input ua{u1(t), u2(t), u3(t)};
      const Input um{u1(t + kDt / 2), u2(t + kDt / 2), u3(t + kDt / 2)};
      const Input ub{u1(t + kDt), u2(t + kDt), u3(t + kDt)};
      State stage;
      const State k1 = rhs(x, ua);
      for (int i = 0; i < 9; ++i) stage[i] = x[i] + kDt / 2 * k1[i];
      const State k2 = rhs(stage, um);
      for (int i = 0; i < 9; ++i) stage[i] = x[i] + kDt / 2 * k2[i];
      const State k3 = rhs(stage, um);
      for (int i = 0; i < 9; ++i) stage[i] = x[i] + kDt * k3[i];
      const State k4 = rhs(stage, ub);
      bool inside = true;
      for (int i = 0; i < 9; ++i) {
        x[i] += kDt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        inside = inside && std::isfinite(x[i]);
      }
      if (!inside || x[0] <= 0 || x[0] >= kPi || std::abs(x[5]) >= kPi / 2) {
        return {1e10 * (2 - (k + 1) * kDt / kT)};
      }
    }
    const State target{5 * kPi / 6, -2 * kPi, -2 * kPi, 0, kPi, 0, 0, 0, 0};
    double error = 0;
    for (int i = 0; i < 9; ++i) error += (x[i] - target[i]) * (x[i] - target[i]);
    return {energy + kTau * error};
  }
  // pagmo needs a box: felis's initial box ±8 for every knot value.
  [[nodiscard]] std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(3 * kFree, -8.0), pagmo::vector_double(3 * kFree, 8.0)};
  }
};

}  // namespace

int main(int argc, char** argv) {
  unsigned seed = 1;
  if (argc > 2 ||
      (argc == 2 && std::string(argv[1]).find_first_not_of("0123456789") != std::string::npos)) {
    std::fprintf(stderr, "usage: pagmo_baseline [seed]  (seed: a non-negative integer)\n");
    return 2;
  }
  if (argc == 2) seed = static_cast<unsigned>(std::strtoul(argv[1], nullptr, 10));
  // Table I: 20 particles, 500 generations, ω = 0.729, c1 = c2 = 1.494. Variant 1 is the paper's
  // inertia-weight update with r1, r2 per dimension; gbest topology (neighb_type 1); max_vel 1 (a
  // velocity clamp at the box's width, pagmo's loosest: felis clamps none).
  const pagmo::problem problem{FlipProblem{}};
  pagmo::population swarm{problem, 20u, seed};
  const pagmo::algorithm pso{pagmo::pso(500u, 0.729, 1.494, 1.494, 1.0, 1u, 1u, 4u, false, seed)};
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t start_cpu = std::clock();
  swarm = pso.evolve(swarm);
  const std::chrono::duration<double> evolve = std::chrono::steady_clock::now() - start;
  const double evolve_cpu = static_cast<double>(std::clock() - start_cpu) / CLOCKS_PER_SEC;
  std::printf(
      "pagmo2 pso, seed %u: J = %.4f after %llu evaluations; evolve %.3f s wall, %.3f s CPU\n",
      seed, swarm.champion_f()[0],
      static_cast<unsigned long long>(swarm.get_problem().get_fevals()), evolve.count(),
      evolve_cpu);
  return 0;
}
