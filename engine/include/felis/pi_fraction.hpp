// Angles written as fractions of π ("7π/12", "-2π"): the one place that finds the fraction, for the
// parameter table's ranges, the workbench's angle fields ("7pi/12", which the session reads back)
// and the plots' tick labels.
#pragma once

#include <optional>
#include <string>

namespace felis {

struct PiFraction {
  long numerator = 0;    // ≠ 0
  long denominator = 1;  // 1, 2, 3, 4, 6 or 12, in lowest terms with the numerator
};

// value = numerator·π/denominator within `tolerance` (on value·denominator/π) and with |numerator|
// at most max_numerator; nullopt otherwise, and for 0.
std::optional<PiFraction> pi_fraction(double value, double tolerance, long max_numerator);

// "7π/12", "-π", "2π" with `pi` for π and `minus` for the sign (e.g. "pi" and "-" for text a
// session reads back, "π" and U+2212 for a tick label).
std::string pi_fraction_text(const PiFraction& fraction, const char* pi = "π",
                             const char* minus = "-");

}  // namespace felis
