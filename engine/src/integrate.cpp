// Classical RK4 with a fixed step and Dormand–Prince 5(4) with step-size control.
#include "felis/integrate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace felis {

const char* to_string(Integrator integrator) {
  return integrator == Integrator::kRk4 ? "rk4" : "dopri5";
}

Integrator parse_integrator(const std::string& name) {
  if (name == "rk4") return Integrator::kRk4;
  if (name == "dopri5") return Integrator::kDopri5;
  throw std::invalid_argument("unknown integrator '" + name + "' (expected rk4 or dopri5)");
}

bool Trajectory::record(double t, const State& x, const Input& u) {
  time.push_back(t);
  states.push_back(x);
  inputs.push_back(u);
  violation = check_domain(x, t);
  return !violation;
}

namespace {

// Trajectory::record that keeps only the first and the latest sample when asked to.
bool keep_sample(Trajectory& out, Samples keep, double t, const State& x, const Input& u) {
  if (keep == Samples::kEnds && out.time.size() == 2) {
    out.time.pop_back();
    out.states.pop_back();
    out.inputs.pop_back();
  }
  return out.record(t, x, u);
}

}  // namespace

int rk4_step_count(double duration, double dt) {
  char buffer[200];
  if (!std::isfinite(duration) || duration <= 0.0) {
    std::snprintf(buffer, sizeof buffer, "duration T must be a finite number > 0, got %g",
                  duration);
    throw std::invalid_argument(buffer);
  }
  if (!std::isfinite(dt) || dt <= 0.0) {
    std::snprintf(buffer, sizeof buffer, "step dt must be a finite number > 0, got %g", dt);
    throw std::invalid_argument(buffer);
  }
  const double ratio = duration / dt;
  if (ratio > kMaxRk4Steps) {
    std::snprintf(buffer, sizeof buffer, "T/dt = %g steps is more than the limit of %d", ratio,
                  kMaxRk4Steps);
    throw std::invalid_argument(buffer);
  }
  const double steps = std::round(ratio);
  if (steps < 1.0 || std::abs(ratio - steps) > 1e-9 * std::max(1.0, ratio)) {
    std::snprintf(buffer, sizeof buffer,
                  "T = %g s is not a whole number of steps dt = %g s (T/dt = %.9g); choose dt so "
                  "that T/dt is an integer",
                  duration, dt, ratio);
    throw std::invalid_argument(buffer);
  }
  return static_cast<int>(steps);
}

State rk4_step(const ModelParams& p, const State& x, double h, const Input& u0, const Input& u_mid,
               const Input& u1) {
  State k1, k2, k3, k4;
  tksm_rhs(p, x.data(), u0.data(), k1.data());
  const State x2 = x + (0.5 * h) * k1;
  tksm_rhs(p, x2.data(), u_mid.data(), k2.data());
  const State x3 = x + (0.5 * h) * k2;
  tksm_rhs(p, x3.data(), u_mid.data(), k3.data());
  const State x4 = x + h * k3;
  tksm_rhs(p, x4.data(), u1.data(), k4.data());
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

Trajectory integrate_rk4(const ModelParams& p, const State& x0, double duration, double dt,
                         const InputFunction& u, Samples keep) {
  const int steps = rk4_step_count(duration, dt);
  const double h = duration / steps;
  Trajectory out;
  const int samples = keep == Samples::kEvery ? steps + 1 : 2;
  out.time.reserve(samples);
  out.states.reserve(samples);
  out.inputs.reserve(samples);
  State x = x0;
  Input u_start = u(0.0);
  if (!keep_sample(out, keep, 0.0, x, u_start)) return out;
  for (int k = 0; k < steps; ++k) {
    const double t = k * h;
    const double t_next = (k + 1) * h;
    const Input u_end = u(t_next);
    x = rk4_step(p, x, h, u_start, u(t + 0.5 * h), u_end);
    if (!keep_sample(out, keep, t_next, x, u_end)) return out;
    u_start = u_end;
  }
  return out;
}

namespace {

// Dormand–Prince 5(4) tableau (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Table II.5.2).
constexpr double kC[7] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0};
constexpr double kA[7][6] = {
    {0, 0, 0, 0, 0, 0},
    {1.0 / 5, 0, 0, 0, 0, 0},
    {3.0 / 40, 9.0 / 40, 0, 0, 0, 0},
    {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0, 0},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0, 0},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656, 0},
    {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
// Fifth-order weights (= last row of A, FSAL) minus the embedded fourth-order weights.
constexpr double kE[7] = {35.0 / 384 - 5179.0 / 57600,
                          0.0,
                          500.0 / 1113 - 7571.0 / 16695,
                          125.0 / 192 - 393.0 / 640,
                          -2187.0 / 6784 + 92097.0 / 339200,
                          11.0 / 84 - 187.0 / 2100,
                          -1.0 / 40};

}  // namespace

Trajectory integrate_dopri5(const ModelParams& p, const State& x0, double duration,
                            const Dopri5Settings& settings, const InputFunction& u, Samples keep) {
  if (!std::isfinite(duration) || duration <= 0.0) {
    throw std::invalid_argument("duration T must be a finite number > 0");
  }
  if (!(settings.rtol > 0.0) || !(settings.atol > 0.0) || !(settings.min_step > 0.0) ||
      !(settings.initial_step > 0.0)) {
    throw std::invalid_argument("dopri5 rtol, atol, initial_step and min_step must be > 0");
  }
  if (settings.max_steps < 1 || settings.max_steps > kMaxDopri5Steps) {
    throw std::invalid_argument("dopri5 max_steps must be in [1, " +
                                std::to_string(kMaxDopri5Steps) + "], got " +
                                std::to_string(settings.max_steps));
  }
  Trajectory out;
  State x = x0;
  double t = 0.0;
  if (!keep_sample(out, keep, t, x, u(t))) return out;
  std::array<State, 7> k;
  {
    const Input u0 = u(t);
    tksm_rhs(p, x.data(), u0.data(), k[0].data());
  }
  double h = std::min(settings.initial_step, duration);
  int steps = 0;
  while (t < duration) {
    if (++steps > settings.max_steps) {
      out.step_underflow = true;
      return out;
    }
    const bool last = t + h >= duration;
    if (last) h = duration - t;
    State stage;
    for (int s = 1; s < 7; ++s) {
      stage = x;
      for (int j = 0; j < s; ++j) stage += (h * kA[s][j]) * k[j];
      const Input us = u(t + kC[s] * h);
      tksm_rhs(p, stage.data(), us.data(), k[s].data());
    }
    const State x_new = stage;  // row 7 of A is the fifth-order solution (FSAL)
    State err = State::Zero();
    for (int s = 0; s < 7; ++s) err += (h * kE[s]) * k[s];
    double norm = 0.0;
    for (int i = 0; i < kStateDim; ++i) {
      const double scale =
          settings.atol + settings.rtol * std::max(std::abs(x[i]), std::abs(x_new[i]));
      norm += (err[i] / scale) * (err[i] / scale);
    }
    norm = std::sqrt(norm / kStateDim);
    if (!std::isfinite(norm)) norm = 1e10;  // left the domain inside the step: shrink
    if (norm <= 1.0) {
      t = last ? duration : t + h;
      x = x_new;
      k[0] = k[6];
      if (!keep_sample(out, keep, t, x, u(t))) return out;
    } else {
      ++out.rejected_steps;
    }
    const double factor = norm == 0.0 ? 5.0 : std::clamp(0.9 * std::pow(norm, -0.2), 0.2, 5.0);
    h *= factor;
    if (h < settings.min_step && t < duration) {
      out.step_underflow = true;
      return out;
    }
  }
  return out;
}

}  // namespace felis
