// The plot widget's ticks and labels: π fractions, 1-2-5 steps, decades, the figures' specs, and
// the samples a long series is drawn with.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>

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

// The convergence figure is kept between frames (copying a 400,000-iteration history into a new
// one took 45 ms a frame) and made again when what it shows changes.
TEST(Figures, TheConvergenceFigureFollowsItsHistoryAndReference) {
  ViewModel view = test::paper_view({50.0, 40.0, 30.0});
  const PlotSpec& first = convergence_figure(view);
  ASSERT_EQ(first.series.size(), 1u);
  EXPECT_EQ(first.series[0].y, (std::vector<double>{50.0, 40.0, 30.0}));
  EXPECT_EQ(first.series[0].x, (std::vector<double>{0.0, 1.0, 2.0}));
  EXPECT_EQ(&convergence_figure(view), &first);  // the same figure while nothing changed
  view.cost_history.back() = 20.0;               // a value changed in place
  EXPECT_EQ(convergence_figure(view).series[0].y.back(), 20.0);
  view.cost_history.push_back(10.0);
  EXPECT_EQ(convergence_figure(view).series[0].y.size(), 4u);
  view.reference_cost = 0.0;
  // The history (made up here) ends at 10, the controls shown give the replay's J: marked.
  ASSERT_EQ(convergence_figure(view).targets.size(), 1u);
  EXPECT_EQ(convergence_figure(view).targets[0].value, view.evaluation.cost);
  EXPECT_EQ(convergence_figure(view).targets[0].label.rfind("knots shown: J = ", 0), 0u);
  view.cost_history.back() = view.evaluation.cost;  // the run ended at the controls shown
  EXPECT_TRUE(convergence_figure(view).targets.empty());
  view.cost_history.back() = 10.0;
  const ViewModel copy = view;  // a copy shows its own history
  view.cost_history.assign(1, 5.0);
  EXPECT_EQ(convergence_figure(copy).series[0].y.size(), 4u);
  EXPECT_EQ(convergence_figure(view).series[0].y, (std::vector<double>{5.0}));
}

// Issue 12, defect 5: the polish is drawn as its own phase after the PSO's iterations, so the
// curve ends at the J the headline shows (it ended at the PSO's 155 where pso+polish said 34.48).
TEST(Figures, TheConvergenceFigureDrawsThePolishAfterThePso) {
  ViewModel view = test::paper_view({300.0, 200.0, 155.0});
  view.polish_history = {155.0, 40.0, 34.48};
  const PlotSpec& spec = convergence_figure(view);
  ASSERT_EQ(spec.series.size(), 2u);
  EXPECT_EQ(spec.series[1].label, "polish");
  EXPECT_EQ(spec.series[1].x, (std::vector<double>{2.0, 3.0, 4.0}));  // from the PSO's last
  EXPECT_EQ(spec.series[1].y, view.polish_history);
  EXPECT_EQ(spec.x_label, "iteration, then polish round");
  view.polish_history.clear();  // made again without it
  EXPECT_EQ(convergence_figure(view).series.size(), 1u);
}

// [SECTION] Samples to draw

// The screen column display_samples assigns to a sample, computed here on its own: before the
// reach, after it, or ⌊screen x⌋.
std::int64_t column_of(const SampleMap& map, double x) {
  const double sx = map.x_origin + map.x_scale * x;
  if (sx < map.left) return std::numeric_limits<std::int64_t>::min();
  if (sx > map.right) return std::numeric_limits<std::int64_t>::max();
  return static_cast<std::int64_t>(std::floor(sx));
}

std::size_t bound_of(const SampleMap& map) {
  return static_cast<std::size_t>(4.0 * (std::floor(map.right) - std::floor(map.left) + 3.0));
}

// Per column: the first and last sample, the lowest and highest value.
struct ColumnSummary {
  std::size_t first = 0, last = 0;
  double lowest = 0.0, highest = 0.0;
};

std::map<std::int64_t, ColumnSummary> summarise(const SampleMap& map, const std::vector<double>& x,
                                                const std::vector<double>& y,
                                                const std::vector<std::size_t>& indices) {
  std::map<std::int64_t, ColumnSummary> columns;
  for (const std::size_t i : indices) {
    const auto [it, added] =
        columns.try_emplace(column_of(map, x[i]), ColumnSummary{i, i, y[i], y[i]});
    if (added) continue;
    it->second.last = i;
    it->second.lowest = std::min(it->second.lowest, y[i]);
    it->second.highest = std::max(it->second.highest, y[i]);
  }
  return columns;
}

std::vector<std::size_t> all_indices(std::size_t n) {
  std::vector<std::size_t> indices(n);
  for (std::size_t i = 0; i < n; ++i) indices[i] = i;
  return indices;
}

// A plot area 700 columns wide at a fractional offset, its reach 8 px either side.
SampleMap area_for(double x_min, double x_max) {
  SampleMap map;
  map.x_scale = 700.0 / (x_max - x_min);
  map.x_origin = 60.3 - x_min * map.x_scale;
  map.left = 60.3 - 8.0;
  map.right = 760.3 + 8.0;
  return map;
}

TEST(DisplaySamples, KeepEachColumnsFirstLowestHighestAndLastOfRandomDataWithSpikes) {
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> step(0.0, 2.0);
  std::uniform_int_distribution<int> spike(0, 999);
  const std::size_t n = 250000;
  std::vector<double> x(n), y(n);
  double t = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    t += step(random) + 1e-9;  // strictly increasing, uneven: crowded and empty columns
    x[i] = t;
    y[i] = std::sin(t * 1e-3) + 0.1 * noise(random);
    if (spike(random) == 0) y[i] += (spike(random) % 2 == 0 ? 50.0 : -50.0) * (1.0 + noise(random));
  }
  const SampleMap map = area_for(x.front(), x.back());
  const std::vector<std::size_t> kept = display_samples(x, y, map);
  EXPECT_LE(kept.size(), bound_of(map));
  EXPECT_GT(kept.size(), 700u);  // not vacuous: every column keeps a sample
  ASSERT_FALSE(kept.empty());
  EXPECT_EQ(kept.front(), 0u);
  EXPECT_EQ(kept.back(), n - 1);
  for (std::size_t k = 1; k < kept.size(); ++k) {
    ASSERT_LT(kept[k - 1], kept[k]);
    ASSERT_LT(x[kept[k - 1]], x[kept[k]]);  // increasing x stays increasing
  }
  // Every column's lowest and highest point (spikes included) and its first and last sample, so
  // the segments between columns are the data's too.
  const auto full = summarise(map, x, y, all_indices(n));
  const auto drawn = summarise(map, x, y, kept);
  ASSERT_EQ(full.size(), drawn.size());
  for (const auto& [column, want] : full) {
    const ColumnSummary& got = drawn.at(column);
    EXPECT_EQ(got.first, want.first) << column;
    EXPECT_EQ(got.last, want.last) << column;
    EXPECT_EQ(got.lowest, want.lowest) << column;
    EXPECT_EQ(got.highest, want.highest) << column;
  }
}

TEST(DisplaySamples, AShortSeriesIsDrawnWhole) {
  std::vector<double> x, y;
  for (int i = 0; i < 500; ++i) {
    x.push_back(i * 1e-3);  // all in a few columns: short still means whole
    y.push_back(std::cos(i));
  }
  const SampleMap map = area_for(0.0, 100.0);
  EXPECT_EQ(display_samples(x, y, map), all_indices(x.size()));
  // Samples that are not drawn are left out, as draw_plot leaves them out.
  y[3] = std::numeric_limits<double>::quiet_NaN();
  x[7] = std::numeric_limits<double>::infinity();
  std::vector<std::size_t> want = all_indices(x.size());
  want.erase(want.begin() + 7);
  want.erase(want.begin() + 3);
  EXPECT_EQ(display_samples(x, y, map), want);
  EXPECT_TRUE(display_samples({}, {}, map).empty());
  // x and y of different lengths: the shorter counts.
  EXPECT_EQ(display_samples(x, {1.0, 2.0}, map), (std::vector<std::size_t>{0, 1}));
}

TEST(DisplaySamples, AZoomedViewKeepsTheSamplesThatCrossItsEdges) {
  const std::size_t n = 400000;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<double>(i);
    y[i] = std::sin(static_cast<double>(i) * 0.37) * static_cast<double>(i % 11);
  }
  // 5000 of the samples over 700 columns, several in each.
  const SampleMap map = area_for(200000.0, 205000.0);
  const std::vector<std::size_t> kept = display_samples(x, y, map);
  EXPECT_LE(kept.size(), bound_of(map));
  // The reach ends 8 px beyond the edges; the last sample before it and the first after it draw
  // the lines into the area.
  const double reach = 8.0 / map.x_scale;
  const auto first_seen = static_cast<std::size_t>(std::ceil(200000.0 - reach));
  const auto last_seen = static_cast<std::size_t>(std::floor(205000.0 + reach));
  EXPECT_NE(std::find(kept.begin(), kept.end(), first_seen - 1), kept.end());
  EXPECT_NE(std::find(kept.begin(), kept.end(), last_seen + 1), kept.end());
  const auto full = summarise(map, x, y, all_indices(n));
  const auto drawn = summarise(map, x, y, kept);
  for (const auto& [column, want] : full) {
    if (column == std::numeric_limits<std::int64_t>::min() ||
        column == std::numeric_limits<std::int64_t>::max()) {
      continue;  // beyond the reach only the ends count, checked above
    }
    EXPECT_EQ(drawn.at(column).first, want.first);
    EXPECT_EQ(drawn.at(column).last, want.last);
    EXPECT_EQ(drawn.at(column).lowest, want.lowest);
    EXPECT_EQ(drawn.at(column).highest, want.highest);
  }
}

TEST(DisplaySamples, OnALogAxisOnlyPositiveValuesCountAndDegreesKeepTheOrder) {
  const std::size_t n = 100000;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<double>(i);
    // Every 97th value is ≤ 0 and every 89th very large: a log axis skips the first.
    y[i] = i % 97 == 0 ? -1.0 : (i % 89 == 0 ? 1e12 : 1.0 + static_cast<double>(i % 13));
  }
  SampleMap map = area_for(0.0, static_cast<double>(n - 1));
  map.y_log = true;
  const std::vector<std::size_t> kept = display_samples(x, y, map);
  EXPECT_LE(kept.size(), bound_of(map));
  std::vector<std::size_t> positive;
  for (std::size_t i = 0; i < n; ++i) {
    if (y[i] > 0.0) positive.push_back(i);
  }
  for (const std::size_t i : kept) EXPECT_GT(y[i], 0.0) << i;
  const auto full = summarise(map, x, y, positive);
  const auto drawn = summarise(map, x, y, kept);
  ASSERT_EQ(full.size(), drawn.size());
  for (const auto& [column, want] : full) {
    EXPECT_EQ(drawn.at(column).lowest, want.lowest);
    EXPECT_EQ(drawn.at(column).highest, want.highest);
  }
  // Degrees scale y by 180/π > 0: the same samples.
  map.y_factor = 180.0 / kPi;
  EXPECT_EQ(display_samples(x, y, map), kept);
}

}  // namespace
}  // namespace felis::ui
