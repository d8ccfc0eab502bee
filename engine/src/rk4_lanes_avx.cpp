// RK4 on four candidates at once. Compiled with -mavx but never -mfma (the results must equal the
// SSE2 and scalar lanes bit for bit), and called only when the CPU reports AVX.
#include <sleef.h>

#include "rk4_lanes.hpp"

namespace felis {

using Double4 = double __attribute__((vector_size(32)));

template <>
struct ScalarOps<Double4> {
  static void sincos(const Double4& x, Double4* s, Double4* c) {
    __m256d in;
    __builtin_memcpy(&in, &x, sizeof in);
    const Sleef___m256d_2 r = Sleef_cinz_sincosd4_u35avx(in);
    __builtin_memcpy(s, &r.x, sizeof *s);
    __builtin_memcpy(c, &r.y, sizeof *c);
  }
};

namespace detail {

void rk4_lanes_avx(const LaneBatch& batch, double* final_states, int* failed_after_step) {
  rk4_lanes_impl<Double4, 4>(batch, final_states, failed_after_step);
}

}  // namespace detail
}  // namespace felis
