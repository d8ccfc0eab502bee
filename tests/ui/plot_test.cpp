// The plot widget's ticks and labels: π fractions, 1-2-5 steps, decades, and the figures' specs.
#include <gtest/gtest.h>

#include <cmath>

#include "felis/ui/dashboard.hpp"
#include "felis/ui/plot.hpp"
#include "test_support.hpp"

namespace felis::ui {
namespace {

TEST(PiFractions, ReducedFractionsWithATrueMinusSign) {
  EXPECT_EQ(format_pi_fraction(0.0), "0");
  EXPECT_EQ(format_pi_fraction(kPi), "π");
  EXPECT_EQ(format_pi_fraction(-2 * kPi), "−2π");
  EXPECT_EQ(format_pi_fraction(kPi / 2), "π/2");
  EXPECT_EQ(format_pi_fraction(5 * kPi / 6), "5π/6");
  EXPECT_EQ(format_pi_fraction(-3 * kPi / 4), "−3π/4");
  EXPECT_EQ(format_pi_fraction(7 * kPi / 12), "7π/12");
  EXPECT_EQ(format_pi_fraction(2 * kPi / 4), "π/2");  // reduced, not 2π/4
  EXPECT_EQ(format_pi_fraction(1.0), "1.00");         // not a multiple of π/12
}

TEST(Ticks, AnglesInRadiansStepByFractionsOfPi) {
  const auto ticks =
      make_ticks(-7.5, 3.2, 5, AxisScale::kLinear, ValueFormat::kAngle, AngleUnit::kRadians);
  ASSERT_GE(ticks.size(), 3u);
  const double step = ticks[1].value - ticks[0].value;
  EXPECT_NEAR(std::remainder(step, kPi / 2), 0.0, 1e-12);
  for (const Tick& t : ticks) {
    EXPECT_GE(t.value, -7.5 - 1e-9);
    EXPECT_LE(t.value, 3.2 + 1e-9);
    if (t.value != 0.0) {
      EXPECT_NE(t.label.find("π"), std::string::npos) << t.label;
    }
  }
}

TEST(Ticks, NumbersUseOneTwoFiveStepsAndDegreesCarryTheirUnit) {
  const auto ticks =
      make_ticks(0.0, 2.5, 5, AxisScale::kLinear, ValueFormat::kNumber, AngleUnit::kRadians);
  ASSERT_EQ(ticks.size(), 6u);
  EXPECT_EQ(ticks[1].label, "0.5");
  EXPECT_EQ(ticks.back().label, "2.5");
  const auto negative =
      make_ticks(-10.0, 10.0, 4, AxisScale::kLinear, ValueFormat::kNumber, AngleUnit::kRadians);
  EXPECT_EQ(negative.front().label, "−10");
  const auto degrees =
      make_ticks(0.0, 360.0, 4, AxisScale::kLinear, ValueFormat::kAngle, AngleUnit::kDegrees);
  EXPECT_EQ(degrees[1].label, "90°");  // degree steps divide a turn
  const auto twists =
      make_ticks(-380.0, 10.0, 5, AxisScale::kLinear, ValueFormat::kAngle, AngleUnit::kDegrees);
  EXPECT_EQ(twists.front().label, "−360°");
}

TEST(Ticks, LogAxisAtDecades) {
  // Plotted values on a log axis are log10 of the data: 10 … 10⁴.
  const auto ticks =
      make_ticks(1.0, 4.0, 5, AxisScale::kLog, ValueFormat::kNumber, AngleUnit::kRadians);
  ASSERT_EQ(ticks.size(), 4u);
  EXPECT_EQ(ticks[0].label, "10");
  EXPECT_EQ(ticks[3].label, "10000");
  const auto narrow =
      make_ticks(1.75, 1.95, 5, AxisScale::kLog, ValueFormat::kNumber, AngleUnit::kRadians);
  ASSERT_FALSE(narrow.empty());
  EXPECT_EQ(narrow[0].label, "60");  // within less than a decade: no tick lost
  EXPECT_TRUE(make_ticks(1.0, 1.0, 5, AxisScale::kLinear, ValueFormat::kNumber, AngleUnit::kRadians)
                  .empty());
}

TEST(Figures, TargetsAreTheProblemsTerminalState) {
  const ViewModel view = test::paper_view();
  const PlotSpec angles = angle_figure(view, AngleUnit::kRadians);
  ASSERT_EQ(angles.series.size(), 3u);
  // ψ_f = 5π/6 and θ1_f = θ2_f = −2π: two markers, the shared one labelled for both twists.
  ASSERT_EQ(angles.targets.size(), 2u);
  EXPECT_DOUBLE_EQ(angles.targets[0].value, 5 * kPi / 6);
  EXPECT_DOUBLE_EQ(angles.targets[1].value, -2 * kPi);
  EXPECT_NE(angles.targets[1].label.find("θ1"), std::string::npos);
  EXPECT_NE(angles.targets[1].label.find("θ2"), std::string::npos);
  const PlotSpec euler = euler_figure(view, AngleUnit::kDegrees);
  EXPECT_EQ(euler.angle_unit, AngleUnit::kDegrees);
  bool has_pi = false;
  for (const PlotTarget& t : euler.targets) has_pi = has_pi || std::abs(t.value - kPi) < 1e-15;
  EXPECT_TRUE(has_pi);
  // Fig. 2: three curves plus three knot series, the knots at t_k = kT/N.
  const PlotSpec torques = torque_figure(view);
  ASSERT_EQ(torques.series.size(), 6u);
  EXPECT_TRUE(torques.series[3].markers);
  EXPECT_DOUBLE_EQ(torques.series[3].x[2], 1.0);
  // The convergence curve is on a log axis with the paper's J as a marker.
  const PlotSpec convergence = convergence_figure(view);
  EXPECT_EQ(convergence.y_scale, AxisScale::kLog);
  ASSERT_EQ(convergence.targets.size(), 1u);
  EXPECT_TRUE(convergence.series.empty());
}

}  // namespace
}  // namespace felis::ui
