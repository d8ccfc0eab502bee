// Fractions of π: every k·π/d with d in {1, 2, 3, 4, 6, 12} is found in lowest terms and written
// so that it reads the same; near misses, zero, and numerators past the limit are not fractions.
#include <gtest/gtest.h>

#include <numeric>

#include "felis/pi_fraction.hpp"
#include "felis/tksm_rhs.hpp"

namespace felis {
namespace {

TEST(PiFraction, FindsEveryFractionInLowestTerms) {
  for (long d : {1L, 2L, 3L, 4L, 6L, 12L}) {
    for (long n = -48; n <= 48; ++n) {
      if (n == 0) continue;
      const auto f = pi_fraction(static_cast<double>(n) * kPi / static_cast<double>(d), 1e-9, 48);
      const long g = std::gcd(n < 0 ? -n : n, d);
      if ((n < 0 ? -n : n) / g > 48) continue;
      ASSERT_TRUE(f.has_value()) << n << "π/" << d;
      EXPECT_EQ(f->numerator, n / g) << n << "π/" << d;
      EXPECT_EQ(f->denominator, d / g) << n << "π/" << d;
    }
  }
}

TEST(PiFraction, NearMissesZeroAndLargeNumeratorsAreNone) {
  EXPECT_FALSE(pi_fraction(0.0, 1e-9, 48));
  EXPECT_FALSE(pi_fraction(kPi * (1.0 + 1e-6), 1e-9, 48));
  EXPECT_FALSE(pi_fraction(1.0, 1e-9, 48));
  EXPECT_FALSE(pi_fraction(49.0 * kPi, 1e-9, 48));
  EXPECT_TRUE(pi_fraction(49.0 * kPi, 1e-9, 100));
  EXPECT_TRUE(pi_fraction(kPi * (1.0 + 1e-7), 1e-6, 48));  // within a looser tolerance
}

TEST(PiFraction, TextInEitherStyle) {
  EXPECT_EQ(pi_fraction_text({7, 12}), "7π/12");
  EXPECT_EQ(pi_fraction_text({-2, 1}), "-2π");
  EXPECT_EQ(pi_fraction_text({1, 1}), "π");
  EXPECT_EQ(pi_fraction_text({-1, 2}, "pi", "-"), "-pi/2");
  EXPECT_EQ(pi_fraction_text({-5, 6}, "π", "\xE2\x88\x92"),
            "\xE2\x88\x92"
            "5π/6");
}

}  // namespace
}  // namespace felis
