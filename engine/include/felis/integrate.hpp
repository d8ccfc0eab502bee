// Time integration of the TKSM: classical RK4 with a fixed step (the paper's ΔT) and an adaptive
// Dormand–Prince 5(4) as the accuracy reference. Both stop at the first state outside the domain.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "felis/model.hpp"

namespace felis {

enum class Integrator { kRk4, kDopri5 };

// "rk4" / "dopri5"; parse throws std::invalid_argument on anything else.
const char* to_string(Integrator integrator);
Integrator parse_integrator(const std::string& name);

// Tolerances of the adaptive reference integrator.
struct Dopri5Settings {
  double rtol = 1e-10;
  double atol = 1e-12;
  double initial_step = 1e-3;  // [s]
  double min_step = 1e-12;     // [s]; a smaller step is a step-size underflow and ends the run
  int max_steps = 1'000'000;   // accepted and rejected steps; 1 … kMaxDopri5Steps
  bool operator==(const Dopri5Settings&) const = default;
};

// The most steps a dopri5 run may take. Every accepted step is a sample of the trajectory, so this
// bounds what one run stores, as kMaxRk4Steps does for RK4 (see Trajectory).
inline constexpr int kMaxDopri5Steps = 1'000'000;

// Number of RK4 steps for duration T and step dt. T/dt must be an integer (to 1e-9 relative):
// Felis rejects other combinations rather than shortening the last step, so every step of a run is
// the same ΔT the paper uses. Throws std::invalid_argument with both numbers in the message.
// At most kMaxRk4Steps steps.
inline constexpr int kMaxRk4Steps = 1'000'000;
int rk4_step_count(double duration, double dt);

using InputFunction = std::function<Input(double)>;

// Samples (t, x, u) of a simulated motion. RK4 stores every step; Dopri5 every accepted step. A
// sample is 13 doubles (104 bytes), so a trajectory holds at most 1,000,001 samples (about 104 MB)
// by kMaxRk4Steps and kMaxDopri5Steps.
struct Trajectory {
  std::vector<double> time;
  std::vector<State> states;
  std::vector<Input> inputs;
  std::optional<DomainViolation> violation;  // set when the run left the domain (and stopped)
  bool step_underflow = false;               // Dopri5 only: the step fell below min_step
  int rejected_steps = 0;                    // Dopri5 only

  [[nodiscard]] bool completed() const { return !violation && !step_underflow; }

  // Appends the sample (t, x, u); when x is outside the domain, records the violation and returns
  // false (the integrators then stop).
  bool record(double t, const State& x, const Input& u);
  [[nodiscard]] const State& final_state() const { return states.back(); }
};

// One classical RK4 step of size h from (t, x) with inputs u(t), u(t+h/2), u(t+h).
State rk4_step(const ModelParams& p, const State& x, double h, const Input& u0, const Input& u_mid,
               const Input& u1);

// Which samples an integrator keeps: all of them (for plots and CSV), or only the first and the
// last (a cost needs x(T) alone, and then a run's memory does not grow with its length).
enum class Samples { kEvery, kEnds };

Trajectory integrate_rk4(const ModelParams& p, const State& x0, double duration, double dt,
                         const InputFunction& u, Samples keep = Samples::kEvery);

// Throws std::invalid_argument when T is not finite and > 0, a tolerance or step is not > 0, or
// max_steps is outside 1 … kMaxDopri5Steps. More steps than max_steps end the run as a step
// underflow.
Trajectory integrate_dopri5(const ModelParams& p, const State& x0, double duration,
                            const Dopri5Settings& settings, const InputFunction& u,
                            Samples keep = Samples::kEvery);

}  // namespace felis
