// RK4 on two candidates at once (SSE2, every x86-64), SLEEF's deterministic sincos per lane pair.
#include <sleef.h>

#include "rk4_lanes.hpp"

namespace felis {

using Double2 = double __attribute__((vector_size(16)));

template <>
struct ScalarOps<Double2> {
  static void sincos(const Double2& x, Double2* s, Double2* c) {
    __m128d in;
    __builtin_memcpy(&in, &x, sizeof in);
    const Sleef___m128d_2 r = Sleef_cinz_sincosd2_u35sse2(in);
    __builtin_memcpy(s, &r.x, sizeof *s);
    __builtin_memcpy(c, &r.y, sizeof *c);
  }
};

namespace detail {

void rk4_lanes_sse2(const LaneBatch& batch, double* final_states, int* failed_after_step) {
  rk4_lanes_impl<Double2, 2>(batch, final_states, failed_after_step);
}

}  // namespace detail
}  // namespace felis
