// The optimiser's hot loop: classical RK4 on W candidates at once, one per SIMD lane, with the
// inputs precomputed at every stage time. Instantiated for double (W = 1) and for SSE2 (W = 2) and
// AVX (W = 4) vectors in their own translation units; every lane computes exactly the operations of
// the scalar case, so a candidate's result is the same in any lane and any width.
// Private to the engine. Only the Eigen-free tksm_rhs.hpp and compiler builtins are used here, so
// the AVX translation unit emits no inline function that the linker could share with other code.
#pragma once

#include "felis/tksm_rhs.hpp"

namespace felis::detail {

struct LaneBatch {
  const ModelParams* model;
  const double* initial;       // x0, 9 values (the same for every lane)
  double step;                 // h [s]
  int steps;                   // number of RK4 steps
  const double* stage_inputs;  // u at t = j·h/2: [(j·3 + input)·W + lane], j = 0 … 2·steps
};

// Each writes the final states [component·W + lane] and, per lane, the step index after which the
// lane left the domain (−1 when it stayed inside to the end). Widths 1, 2 (SSE2) and 4 (AVX).
void rk4_lanes_scalar(const LaneBatch& batch, double* final_states, int* failed_after_step);
void rk4_lanes_sse2(const LaneBatch& batch, double* final_states, int* failed_after_step);
void rk4_lanes_avx(const LaneBatch& batch, double* final_states, int* failed_after_step);

template <typename V, int W>
inline double lane_of(const V& v, int lane) {
  if constexpr (W == 1) {
    (void)lane;
    return v;
  } else {
    return v[lane];
  }
}

template <typename V, int W>
inline V load_lanes(const double* p) {
  V v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}

template <typename V, int W>
void rk4_lanes_impl(const LaneBatch& batch, double* final_states, int* failed_after_step) {
  const ModelParams& p = *batch.model;
  const double h = batch.step;
  V x[kStateDim], k1[kStateDim], k2[kStateDim], k3[kStateDim], k4[kStateDim], stage[kStateDim];
  for (int i = 0; i < kStateDim; ++i) x[i] = V{} + batch.initial[i];
  int pending = W;
  for (int l = 0; l < W; ++l) failed_after_step[l] = -1;
  V u0[kInputDim], u_mid[kInputDim], u1[kInputDim];
  for (int k = 0; k < batch.steps && pending > 0; ++k) {
    const double* row = batch.stage_inputs + static_cast<long>(2 * k) * kInputDim * W;
    for (int i = 0; i < kInputDim; ++i) {
      u0[i] = load_lanes<V, W>(row + i * W);
      u_mid[i] = load_lanes<V, W>(row + (kInputDim + i) * W);
      u1[i] = load_lanes<V, W>(row + (2 * kInputDim + i) * W);
    }
    // The same operations, in the same order, as rk4_step() on Eigen vectors.
    tksm_rhs<V>(p, x, u0, k1);
    for (int i = 0; i < kStateDim; ++i) stage[i] = x[i] + (0.5 * h) * k1[i];
    tksm_rhs<V>(p, stage, u_mid, k2);
    for (int i = 0; i < kStateDim; ++i) stage[i] = x[i] + (0.5 * h) * k2[i];
    tksm_rhs<V>(p, stage, u_mid, k3);
    for (int i = 0; i < kStateDim; ++i) stage[i] = x[i] + h * k3[i];
    tksm_rhs<V>(p, stage, u1, k4);
    for (int i = 0; i < kStateDim; ++i) {
      x[i] = x[i] + (h / 6.0) * (((k1[i] + 2.0 * k2[i]) + 2.0 * k3[i]) + k4[i]);
    }
    for (int l = 0; l < W; ++l) {
      if (failed_after_step[l] >= 0) continue;
      bool inside = true;
      for (int i = 0; i < kStateDim; ++i)
        inside = inside && __builtin_isfinite(lane_of<V, W>(x[i], l));
      const double bend = lane_of<V, W>(x[kBend], l);
      const double pitch = lane_of<V, W>(x[kEuler3], l);
      if (!inside || bend <= 0.0 || bend >= kPi || __builtin_fabs(pitch) >= kPi / 2) {
        failed_after_step[l] = k;
        --pending;
      }
    }
  }
  for (int i = 0; i < kStateDim; ++i) {
    for (int l = 0; l < W; ++l) final_states[i * W + l] = lane_of<V, W>(x[i], l);
  }
}

}  // namespace felis::detail
