// Fractions of π (see pi_fraction.hpp).
#include "felis/pi_fraction.hpp"

#include <cmath>
#include <cstdlib>

#include "felis/tksm_rhs.hpp"

namespace felis {

std::optional<PiFraction> pi_fraction(double value, double tolerance, long max_numerator) {
  if (value == 0.0 || !std::isfinite(value)) return std::nullopt;
  // The smallest denominator that fits gives the fraction in lowest terms.
  for (long denominator : {1L, 2L, 3L, 4L, 6L, 12L}) {
    const double k = value * static_cast<double>(denominator) / kPi;
    const double rounded = std::round(k);
    if (std::abs(k - rounded) <= tolerance && rounded != 0.0 &&
        std::abs(rounded) <= static_cast<double>(max_numerator)) {
      return PiFraction{std::lround(rounded), denominator};
    }
  }
  return std::nullopt;
}

std::string pi_fraction_text(const PiFraction& fraction, const char* pi, const char* minus) {
  std::string text;
  text.reserve(24);
  if (fraction.numerator < 0) text.append(minus);
  if (std::labs(fraction.numerator) != 1)
    text.append(std::to_string(std::labs(fraction.numerator)));
  text.append(pi);
  if (fraction.denominator != 1) {
    text.push_back('/');
    text.append(std::to_string(fraction.denominator));
  }
  return text;
}

}  // namespace felis
