// A small reusable plot widget drawn on ImGui's ImDrawList (no ImGui plotting library is packaged):
// axes with ticks and labels, title, legend, several series, hover readout, fit, zoom and pan, a
// vertical time cursor shared with the 3D view, horizontal target markers, a log scale, and a
// right-click menu (fit, log/linear, series on and off, copy values, save, axis ranges, maximise).
#pragma once

#include <imgui.h>

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "felis/ui/plot_spec.hpp"

namespace felis::ui {

// The "Axis ranges…" popup's fields while it is open: x min, x max, y min, y max as typed, in the
// units the axes show (degrees on a degree axis, data values on a log axis, not their log10), and
// why each was refused (empty when it was not).
struct AxisRangeForm {
  static constexpr std::size_t kFields = 4;
  std::array<std::array<char, 40>, kFields> text{};
  std::array<std::string, kFields> error;
};

// A screen rectangle, min inclusive, max exclusive; empty when it has no area.
struct PlotRect {
  ImVec2 min = ImVec2(0, 0), max = ImVec2(0, 0);
  [[nodiscard]] bool empty() const { return !(max.x > min.x && max.y > min.y); }
};
// Whether two rectangles share any pixel (an empty one shares none).
bool overlaps(const PlotRect& a, const PlotRect& b);
// Whether inner lies wholly within outer.
bool contains(const PlotRect& outer, const PlotRect& inner);

// What draw_plot places the legend and the target labels from, in screen pixels.
struct LegendLayoutInput {
  PlotRect area;                           // the data area
  float line_height = 0.0f;                // of the font
  std::vector<float> entry_widths;         // each legend entry's label width
  std::vector<float> target_lines;         // each target's dashed line (screen y)
  std::vector<ImVec2> target_label_sizes;  // each target's label size; zero: no label
  // The series shown as screen polylines (a lone point for a series of markers), which the
  // legend avoids.
  std::vector<std::vector<ImVec2>> data;
};

// Where they go (legend_and_target_label_rects).
struct LegendLayout {
  PlotRect legend;                      // the legend's box; empty without entries
  std::vector<PlotRect> entries;        // each entry's line and label, where a click toggles it
  std::vector<PlotRect> target_labels;  // each label's text; empty when its line is out of view
};

// The legend and the target labels, apart and inside the area (issue 12, defect 10: legends
// covered the targets' labels, and a label at the top was cut by the plot's edge). The legend's
// entries wrap into rows no wider than the area; the legend goes in the corner of the area (top
// left, top right, bottom left, bottom right: the first of the best) where fewest target labels
// cannot be placed clear of it, then where it hides the least length of series and target lines.
// Each label goes at its line's right end above it, else below it, else at the left end above or
// below: the first of these inside the area that overlaps neither the legend nor an earlier label
// (the first inside the area when none is clear).
LegendLayout legend_and_target_label_rects(const LegendLayoutInput& input);

// Everything a plot remembers between frames; owned by the caller so that zoom, pan and the menu's
// choices persist across frames (no statics: a frame is a function of this state and the input).
struct PlotState {
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;  // y in plotted units (log10 on log)
  bool fit = true;                                            // refit to the data on the next draw
  // The user chose the range (wheel, drag, typed ranges): a caller refitting after new data
  // leaves it; Fit (double-click, the menu) clears it.
  bool user_range = false;
  // Written by draw_plot: the data area's screen rectangle in the last draw (for overlays).
  ImVec2 area_min = ImVec2(0, 0), area_max = ImVec2(0, 0);
  // The y scale chosen in the menu; unset: the spec's (see shown_y_scale).
  std::optional<AxisScale> y_scale;
  // Labels of the legend entries switched off: not drawn, not fitted, greyed in the legend.
  std::vector<std::string> hidden;
  // Set by the menu ("Maximise"/"Restore") and by M over the plot: the caller gives this plot the
  // room of its panel while it is set. draw_plot only toggles it.
  bool maximised = false;
  // Set by the menu's "Save PNG…": the caller saves the plot as a picture and clears it (a plot
  // writes no files).
  bool save_requested = false;
  AxisRangeForm ranges;
  // Written by draw_plot: where the legend and the target labels went in the last draw.
  LegendLayout layout;
};

// The y scale the plot shows: the menu's choice, else the spec's.
AxisScale shown_y_scale(const PlotSpec& spec, const PlotState& state);
// Whether a series is drawn and fitted: its legend entry (or that of shown_with) is not hidden.
bool series_shown(const PlotState& state, const PlotSeries& series);

// "Copy values": a tab-separated table with a header row (the x label, then each shown series of
// the legend with the y unit) and one row per distinct sample x of those series, in increasing x;
// each series' y at its own samples, an empty cell where a series has no sample at that x. Values
// in the units shown (degrees on a degree axis), each in the shortest text that reads back exactly.
std::string plot_values_text(const PlotSpec& spec, const PlotState& state);

// The axis-range form filled with the state's ranges in the units shown, errors cleared.
void fill_axis_range_form(const PlotSpec& spec, PlotState& state);
// Applies the form to the state's ranges when every field is valid (a number; min < max; > 0 on
// a log axis) and returns true; otherwise writes each refused field's reason into the form,
// changes no range and returns false.
bool apply_axis_range_form(const PlotSpec& spec, PlotState& state);

// A tick at value (plotted units) with its text.
struct Tick {
  double value = 0.0;
  std::string label;
};

// "0", "π", "−π/2", "3π/4": a multiple of π as a fraction with denominator 1, 2, 3, 4, 6 or 12;
// other values fall back to a decimal.
std::string format_pi_fraction(double value);
// Ticks covering [low, high] at a 1-2-5 step (or a π-fraction step for angles in radians, or
// decades on a log axis, whose values are log10 of the data). About `target` ticks.
std::vector<Tick> make_ticks(double low, double high, int target, AxisScale scale,
                             ValueFormat format, AngleUnit unit);

// How draw_plot places a series' samples on the screen, for display_samples: screen x =
// x_origin + x_scale · x, plotted y = y_factor · y (then log10 on a log axis, where y ≤ 0 is not
// drawn). Only the columns in [left, right] can show anything (the plot area with room for a line's
// width and a marker's radius).
struct SampleMap {
  double x_origin = 0.0;
  double x_scale = 1.0;
  double y_factor = 1.0;  // > 0 (180/π for degrees), so the lowest sample stays the lowest
  bool y_log = false;
  double left = 0.0;
  double right = 0.0;
};

// The samples (indices, increasing) that draw the same polyline as all of x, y at one pixel column
// each: of every run of consecutive drawable samples in one screen column, the first, the lowest,
// the highest and the last, in their order, so that each column's lowest and highest drawn point
// and the segments between columns are exactly the data's. Runs beyond left or right count as one
// column each side. Samples whose x or plotted y is not finite are skipped (draw_plot joins across
// them). For increasing x, at most 4 · (⌊right⌋ − ⌊left⌋ + 3) samples; a series of no more samples
// than that comes back whole (less the skipped ones). x and y may differ in length: the shorter
// one counts.
std::vector<std::size_t> display_samples(const std::vector<double>& x, const std::vector<double>& y,
                                         const SampleMap& map);

// Keeps the still part of a widget (a plot's frame, grid, ticks, series and legend) as a texture
// while it is unchanged, so that a frame that only moves a cursor over it draws one quad instead of
// thousands of small triangles (on llvmpipe a triangle costs far more than its pixels).
// felis::ui::Renderer implements it.
class LayerCache {
 public:
  virtual ~LayerCache() = default;
  // Appends `layer` to `into` as it would look drawn there directly: from a texture that holds
  // `layer` rendered over [min, max] (screen pixels), rendered again only when `layer`'s vertices,
  // indices or commands differ from what slot `id` holds. A slot not used for a frame is freed.
  virtual void draw(ImDrawList& into, ImGuiID id, ImDrawList& layer, ImVec2 min, ImVec2 max) = 0;
  // Layers rendered into a texture so far; every other draw reused one.
  [[nodiscard]] virtual int renders() const = 0;
};

// Draws the plot at the cursor in the current window with the given size. time_cursor (optional) is
// drawn as a vertical line; a click without dragging in the plot moves it. Wheel zooms around the
// mouse, drag pans, double-click fits, a click on a legend entry shows or hides its series, the
// right button opens the plot's menu and M toggles state.maximised. With a cache, everything but
// the cursor and the hover readout is drawn through it; the picture is the same either way.
void draw_plot(const char* id, const PlotSpec& spec, PlotState& state, ImVec2 size,
               double* time_cursor = nullptr, LayerCache* cache = nullptr);

}  // namespace felis::ui
