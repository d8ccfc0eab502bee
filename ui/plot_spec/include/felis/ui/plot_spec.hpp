// What a plot shows — its series, target lines, scales and labels — as plain data without ImGui:
// the CLI builds a study's figure from it and the draw library's plot widget (plot.hpp) draws it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace felis::ui {

// A colour packed as ImGui packs one (IM_COL32: red in the low byte, alpha in the high byte);
// plot.cpp checks that the two agree.
using Colour = std::uint32_t;
constexpr Colour rgba(std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint8_t a) {
  return static_cast<Colour>(r) | static_cast<Colour>(g) << 8 | static_cast<Colour>(b) << 16 |
         static_cast<Colour>(a) << 24;
}

enum class AxisScale { kLinear, kLog };
enum class ValueFormat { kNumber, kAngle };   // how y values are labelled
enum class AngleUnit { kRadians, kDegrees };  // radians are labelled as fractions of π

// Any length draws: draw_plot draws at most four samples per pixel column (display_samples).
struct PlotSeries {
  std::string label;
  std::vector<double> x;  // increasing
  std::vector<double> y;  // same length as x
  Colour colour = rgba(0, 0, 0, 255);
  float thickness = 2.0f;
  bool line = true;
  bool markers = false;  // a ring at every drawn sample (e.g. spline knots; see display_samples)
  bool in_legend = true;
  // The legend entry (by label) whose switch also shows and hides this series, for a series that
  // has none of its own (a curve's knots follow the curve). Empty: shown whenever its own entry is.
  std::string shown_with = {};
};

// A horizontal dashed line at a value (e.g. the target x_f of one state).
struct PlotTarget {
  double value = 0.0;
  std::string label;
  Colour colour = rgba(0, 0, 0, 255);
};

struct PlotSpec {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotTarget> targets;
  AxisScale y_scale = AxisScale::kLinear;
  ValueFormat y_format = ValueFormat::kNumber;
  AngleUnit angle_unit = AngleUnit::kRadians;  // only for ValueFormat::kAngle
  std::string note;                            // shown centred when there is nothing to plot
  bool x_whole = false;  // x counts something (iterations): the hover readout shows whole numbers
};

}  // namespace felis::ui
