// The plot's right-click menu driven headless with scripted mouse and keys: fit, log/linear, series
// on and off (menu and legend), copy values, save and maximise requests, typed axis ranges; and
// where the legend and the target labels go (issue 12, defect 10).
#include <gtest/gtest.h>
#include <imgui_internal.h>  // the open popup and the hovered item, to find menu items by label

#include <cmath>
#include <map>
#include <string>

#include "felis/ui/dashboard.hpp"
#include "felis/ui/plot.hpp"
#include "felis/ui/renderer.hpp"
#include "test_support.hpp"

namespace felis::ui {
namespace {

using test::count_colour;
using test::paper_view;

constexpr ImU32 kRed = IM_COL32(220, 30, 30, 255);
constexpr ImU32 kBlue = IM_COL32(30, 60, 220, 255);
constexpr std::uint32_t kRedRgb = 0xDC1E1E;
constexpr std::uint32_t kBlueRgb = 0x1E3CDC;

PlotSeries make_series(const std::string& label, std::vector<double> x, std::vector<double> y,
                       ImU32 colour) {
  PlotSeries s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.colour = colour;
  s.thickness = 3.0f;
  return s;
}

// Two series far apart in y: "low" (red) in [0, 1], "high" (blue) in [5, 10].
PlotSpec two_series() {
  PlotSpec spec;
  spec.title = "two series";
  spec.x_label = "t [s]";
  spec.y_label = "N·m";
  spec.series.push_back(make_series("low", {0.0, 1.0, 2.0}, {0.0, 1.0, 0.5}, kRed));
  spec.series.push_back(make_series("high", {0.0, 1.0, 2.0}, {5.0, 10.0, 7.0}, kBlue));
  return spec;
}

// One plot filling a 640×400 headless frame, driven by a mouse that the test moves.
class PlotMenu : public ::testing::Test {
 protected:
  PlotMenu() : renderer_(make_renderer()) {}

  static Renderer make_renderer() {
    RendererOptions options;
    options.backend.kind = BackendKind::kHeadless;
    options.backend.width = 640;
    options.backend.height = 400;
    return Renderer(options);
  }

  // Frames until the mouse is at `at` with only `button` held (−1: none), `typed` typed and only
  // `key` down (the input queue may need more than one frame: a press after a move waits a frame);
  // the last frame's picture.
  Image frame(ImVec2 at, int button = -1, const std::string& typed = "", int key = -1) {
    test::reach(renderer_.input(), at, button, key, typed);
    Image image;
    do {
      renderer_.new_frame();
      ImGui::SetNextWindowPos(ImVec2(0, 0));
      ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
      ImGui::Begin("plot", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground);
      draw_plot("plot", spec, state, ImGui::GetContentRegionAvail(), &cursor,
                cached ? &renderer_.layers() : nullptr);
      ImGui::End();
      renderer_.render();
      image = renderer_.read_pixels();
      renderer_.end_frame();
    } while (!renderer_.input().empty());
    return image;
  }

  // Press and release at `at`, then wait out ImGui's double-click time (0.3 s at 60 frames/s),
  // so that the next click is a click of its own.
  void click(ImVec2 at, int button = 0) {
    frame(at);
    frame(at, button);
    frame(at);
    for (int k = 0; k < 20; ++k) frame(ImVec2(-100, -100));
  }

  // A picture with the mouse away and no menu.
  Image still() {
    frame(ImVec2(-100, -100));
    return frame(ImVec2(-100, -100));
  }

  [[nodiscard]] static int open_popups() { return GImGui->OpenPopupStack.Size; }

  // Right-click in the plot; the menu is laid out on the frame after it opens.
  void open_menu() {
    frame(kInPlot);
    frame(kInPlot, 1);
    frame(kInPlot);
    frame(kInPlot);
  }

  Image open_menu_picture() {
    open_menu();
    return frame(kInPlot);
  }

  // Where the item `label` of the topmost popup is: the mouse is moved down the popup until
  // ImGui says that item is hovered.
  ImVec2 find_item(const char* label) {
    EXPECT_GT(open_popups(), 0) << label;
    if (open_popups() == 0) return ImVec2(-100, -100);
    ImGuiWindow* popup = GImGui->OpenPopupStack.back().Window;
    EXPECT_NE(popup, nullptr);
    if (popup == nullptr) return ImVec2(-100, -100);
    const ImGuiID id = popup->GetIDNoKeepAlive(label);
    const ImVec2 pos = popup->Pos, size = popup->Size;
    // Down the popup at the left (menu items, buttons) and a little further in (fields after their
    // labels), then along the rows of items found (a row of buttons).
    std::vector<float> rows;
    for (const float column : {30.0f, 90.0f}) {
      for (float y = pos.y + 3.0f; y < pos.y + size.y; y += 3.0f) {
        const ImVec2 at(pos.x + column, y);
        frame(at);
        if (GImGui->HoveredId == id) return at;
        if (GImGui->HoveredId != 0 && (rows.empty() || y - rows.back() > 12.0f)) rows.push_back(y);
      }
    }
    for (const float y : rows) {
      for (float x = pos.x + 40.0f; x < pos.x + size.x; x += 10.0f) {
        frame(ImVec2(x, y));
        if (GImGui->HoveredId == id) return ImVec2(x, y);
      }
    }
    ADD_FAILURE() << "no item " << label << " in the open popup " << popup->Name << " at " << pos.x
                  << "," << pos.y << " size " << size.x << "x" << size.y;
    return ImVec2(-100, -100);
  }

  void choose(const char* label) {
    open_menu();
    const ImVec2 at = find_item(label);
    frame(at, 0);
    frame(at);
    frame(ImVec2(-100, -100));
  }

  // The centre of a legend entry where draw_plot put it in the last frame.
  [[nodiscard]] ImVec2 legend_entry_centre(const std::string& label) const {
    std::size_t k = 0;
    for (const PlotSeries& s : spec.series) {
      if (!s.in_legend || s.label.empty()) continue;
      if (s.label == label && k < state.layout.entries.size()) {
        const PlotRect& e = state.layout.entries[k];
        return ImVec2((e.min.x + e.max.x) * 0.5f, (e.min.y + e.max.y) * 0.5f);
      }
      ++k;
    }
    ADD_FAILURE() << "no legend entry " << label;
    return ImVec2(-100, -100);
  }

  const ImVec2 kInPlot = ImVec2(300.0f, 200.0f);  // inside the plot area, off the legend
  Renderer renderer_;
  PlotSpec spec = two_series();
  PlotState state;
  double cursor = 0.5;
  bool cached = false;
};

TEST_F(PlotMenu, TheRightButtonOpensTheMenuAndTheLeftDoesNot) {
  still();
  click(kInPlot, 0);
  EXPECT_EQ(open_popups(), 0);
  test::keep(open_menu_picture(), "plot_menu.png");
  ASSERT_EQ(open_popups(), 1);
  for (const char* item : {"Fit to data", "Log scale", "low", "high", "Copy values", "Save PNG…",
                           "Axis ranges…", "Maximise"}) {
    const ImVec2 at = find_item(item);
    EXPECT_GT(at.y, 0.0f) << item;
  }
  // Outside the menu a click closes it and changes nothing.
  const PlotState before = state;
  click(ImVec2(5, 395));
  EXPECT_EQ(open_popups(), 0);
  EXPECT_EQ(state.x_min, before.x_min);
  EXPECT_EQ(state.y_max, before.y_max);
  EXPECT_TRUE(state.hidden.empty());
}

TEST_F(PlotMenu, FitToDataUndoesAZoom) {
  still();
  const double x_max = state.x_max, y_max = state.y_max;
  state.x_max = 50.0;
  state.y_max = -3.0;
  choose("Fit to data");
  EXPECT_DOUBLE_EQ(state.x_max, x_max);
  EXPECT_DOUBLE_EQ(state.y_max, y_max);
}

TEST_F(PlotMenu, LogAndLinearScaleToggleAndTheTicksBecomeDecades) {
  // Decades of positive values, with a zero and a negative sample that a log axis leaves out.
  spec.series = {make_series("J", {0, 1, 2, 3, 4, 5}, {1000.0, 100.0, 0.0, 10.0, -5.0, 1.0}, kRed)};
  const Image linear = still();
  ASSERT_FALSE(state.y_scale.has_value());
  auto tick_labels = [&] {
    std::vector<std::string> labels;
    for (const Tick& t : make_ticks(state.y_min, state.y_max, 6, shown_y_scale(spec, state),
                                    spec.y_format, spec.angle_unit)) {
      labels.push_back(t.label);
    }
    return labels;
  };
  EXPECT_LT(state.y_min, -5.0);  // linear: the negative sample counts
  choose("Log scale");
  ASSERT_EQ(state.y_scale, AxisScale::kLog);
  const Image log = still();
  // y is fitted again in log10 units over the positive samples (1 … 1000), x is kept.
  const double pad = 3.0 * 0.07;
  EXPECT_NEAR(state.y_min, 0.0 - pad, 1e-12);
  EXPECT_NEAR(state.y_max, 3.0 + pad, 1e-12);
  EXPECT_EQ(tick_labels(), (std::vector<std::string>{"1", "10", "100", "1000"}));
  EXPECT_NE(linear, log);
  choose("Linear scale");
  EXPECT_EQ(state.y_scale, AxisScale::kLinear);
  EXPECT_LT(state.y_min, -5.0);
  EXPECT_EQ(still(), linear);  // the same picture as before the round trip
  // A plot that is logarithmic by its spec goes linear and back.
  spec.y_scale = AxisScale::kLog;
  state = PlotState{};
  still();
  choose("Linear scale");
  EXPECT_EQ(shown_y_scale(spec, state), AxisScale::kLinear);
  choose("Log scale");
  EXPECT_EQ(shown_y_scale(spec, state), AxisScale::kLog);
}

TEST_F(PlotMenu, AHiddenSeriesIsNotDrawnNotFittedAndComesBackFromTheLegend) {
  const Image both = still();
  EXPECT_GT(count_colour(both, kBlueRgb, 40), 100);
  EXPECT_GT(state.y_max, 10.0);
  choose("high");
  EXPECT_EQ(state.hidden, (std::vector<std::string>{"high"}));
  const Image without = still();
  // Only its legend line is left, greyed: no blue at all.
  EXPECT_EQ(count_colour(without, kBlueRgb, 40), 0);
  EXPECT_GT(count_colour(without, kRedRgb, 40), 100);
  choose("Fit to data");
  EXPECT_LT(state.y_max, 2.0);  // fitted to the red series alone
  // A click on its greyed legend entry shows it again (and does not move the cursor).
  still();
  const double cursor_before = cursor;
  click(legend_entry_centre("high"));
  EXPECT_TRUE(state.hidden.empty());
  EXPECT_EQ(cursor, cursor_before);
  EXPECT_GT(count_colour(still(), kBlueRgb, 40), 0);  // its legend line, the curve out of range
  choose("Fit to data");
  EXPECT_GT(count_colour(still(), kBlueRgb, 40), 100);
  // A click elsewhere in the plot still moves the cursor.
  click(kInPlot);
  EXPECT_NE(cursor, cursor_before);
}

TEST_F(PlotMenu, HidingASeriesRedrawsTheCachedLayer) {
  cached = true;
  still();
  const int renders = renderer_.layers().renders();
  choose("high");
  const Image hidden = still();
  EXPECT_GT(renderer_.layers().renders(), renders);
  EXPECT_EQ(count_colour(hidden, kBlueRgb, 40), 0);
}

TEST_F(PlotMenu, TheKnotsOfAHiddenTorqueHideWithIt) {
  const PlotSpec torques = torque_figure(paper_view());
  ASSERT_EQ(torques.series.size(), 6u);
  PlotState s;
  s.hidden = {torques.series[0].label};
  EXPECT_FALSE(series_shown(s, torques.series[0]));
  EXPECT_FALSE(series_shown(s, torques.series[3]));  // u1's knots
  EXPECT_TRUE(series_shown(s, torques.series[1]));
  EXPECT_TRUE(series_shown(s, torques.series[4]));
}

TEST_F(PlotMenu, CopyValuesPutsTheShownSeriesOnTheClipboard) {
  spec.y_label = "deg";
  spec.y_format = ValueFormat::kAngle;
  spec.angle_unit = AngleUnit::kDegrees;
  spec.series = {make_series("ψ", {0.0, 0.5, 1.0}, {0.0, kPi / 2, kPi}, kRed),
                 make_series("θ1", {0.0, 0.25}, {-kPi, 0.25}, kBlue),
                 make_series("off", {0.0}, {1.0}, kBlue),
                 make_series("", {0.75}, {3.0}, kBlue)};  // no legend entry: not a column
  state.hidden = {"off"};
  still();
  ImGui::SetClipboardText("");
  choose("Copy values");
  EXPECT_EQ(std::string(ImGui::GetClipboardText()),
            "t [s]\tψ [deg]\tθ1 [deg]\n"
            "0\t0\t-180\n"
            "0.25\t\t14.32394487827058\n"
            "0.5\t90\t\n"
            "1\t180\t\n");
}

TEST_F(PlotMenu, SaveAndMaximiseAreRequestsInTheState) {
  still();
  choose("Save PNG…");
  EXPECT_TRUE(state.save_requested);
  EXPECT_FALSE(state.maximised);
  choose("Maximise");
  EXPECT_TRUE(state.maximised);
  choose("Restore");
  EXPECT_FALSE(state.maximised);
  // M over the plot toggles it too; not while the mouse is elsewhere.
  frame(kInPlot, -1, "", 'M');
  frame(kInPlot);
  EXPECT_TRUE(state.maximised);
  frame(ImVec2(-100, -100), -1, "", 'M');
  EXPECT_TRUE(state.maximised);
}

TEST_F(PlotMenu, AxisRangesAreTypedInTheUnitsShown) {
  spec.y_label = "deg";
  spec.y_format = ValueFormat::kAngle;
  spec.angle_unit = AngleUnit::kDegrees;
  still();
  choose("Axis ranges…");
  ASSERT_EQ(open_popups(), 1);
  // The fields hold the ranges shown: y in degrees.
  const PlotState fitted = state;
  EXPECT_EQ(std::stod(state.ranges.text[3].data()), fitted.y_max);
  EXPECT_GT(fitted.y_max, 500.0);  // 10 rad in degrees, not radians
  // Typed: a click selects the field's text, the keys replace it.
  const ImVec2 field = find_item("##y max");
  click(field);
  frame(field, -1, "90");
  frame(field);
  std::snprintf(state.ranges.text[0].data(), state.ranges.text[0].size(), "0.5");
  std::snprintf(state.ranges.text[1].data(), state.ranges.text[1].size(), "2");
  std::snprintf(state.ranges.text[2].data(), state.ranges.text[2].size(), "−45");
  const ImVec2 apply = find_item("Apply");
  click(apply);
  EXPECT_EQ(open_popups(), 0);
  EXPECT_EQ(state.x_min, 0.5);
  EXPECT_EQ(state.x_max, 2.0);
  EXPECT_EQ(state.y_min, -45.0);
  EXPECT_EQ(state.y_max, 90.0);  // plotted units: degrees on a degree axis
  EXPECT_FALSE(state.fit);
  // The 90° tick is the top of the plot area.
  const auto ticks = make_ticks(state.y_min, state.y_max, 4, AxisScale::kLinear,
                                ValueFormat::kAngle, AngleUnit::kDegrees);
  ASSERT_FALSE(ticks.empty());
  EXPECT_EQ(ticks.back().label, "90°");
  EXPECT_EQ(ticks.back().value, state.y_max);
}

TEST_F(PlotMenu, RefusedRangesChangeNothingAndSayWhy) {
  still();
  choose("Axis ranges…");
  const PlotState before = state;
  auto set = [&](std::array<const char*, 4> texts) {
    for (std::size_t k = 0; k < 4; ++k) {
      std::snprintf(state.ranges.text[k].data(), state.ranges.text[k].size(), "%s", texts[k]);
    }
  };
  auto unchanged = [&] {
    return state.x_min == before.x_min && state.x_max == before.x_max &&
           state.y_min == before.y_min && state.y_max == before.y_max;
  };
  set({"abc", "2", "3", "2"});
  click(find_item("Apply"));
  EXPECT_EQ(open_popups(), 1);  // still open, showing why
  test::keep(frame(ImVec2(-100, -100)), "plot_ranges_refused.png");
  EXPECT_TRUE(unchanged());
  EXPECT_EQ(state.ranges.error[0], "not a number");
  EXPECT_EQ(state.ranges.error[1], "");
  EXPECT_EQ(state.ranges.error[3], "must be above the min");
  set({"1", "1", "0", "1e400"});  // min = max, and a number too large for a double
  EXPECT_FALSE(apply_axis_range_form(spec, state));
  EXPECT_TRUE(unchanged());
  EXPECT_EQ(state.ranges.error[1], "must be above the min");
  EXPECT_EQ(state.ranges.error[3], "not a number");
  set({"1", "2", "3 4", ""});
  EXPECT_FALSE(apply_axis_range_form(spec, state));
  EXPECT_EQ(state.ranges.error[2], "not a number");
  EXPECT_EQ(state.ranges.error[3], "not a number");
  // On a log axis y is typed as values (not log10) and must be positive.
  state.y_scale = AxisScale::kLog;
  set({"0", "1", "0", "100"});
  EXPECT_FALSE(apply_axis_range_form(spec, state));
  EXPECT_EQ(state.ranges.error[2], "must be > 0 on a log axis");
  EXPECT_TRUE(unchanged());
  set({"0", "1", "0.01", "100"});
  EXPECT_TRUE(apply_axis_range_form(spec, state));
  EXPECT_DOUBLE_EQ(state.y_min, -2.0);
  EXPECT_DOUBLE_EQ(state.y_max, 2.0);
  // Cancel leaves the ranges as they were.
  const PlotState applied = state;
  click(ImVec2(5, 395));  // closes the popup, which covers where the menu opens
  ASSERT_EQ(open_popups(), 0);
  choose("Axis ranges…");
  set({"5", "6", "7", "8"});
  click(find_item("Cancel"));
  EXPECT_EQ(open_popups(), 0);
  EXPECT_EQ(state.x_min, applied.x_min);
  EXPECT_EQ(state.y_max, applied.y_max);
}

// [SECTION] Legend and target labels (issue 12, defect 10)

// A 300×200 area, text 15 px high.
LegendLayoutInput area_300_by_200() {
  LegendLayoutInput input;
  input.area = {ImVec2(50, 40), ImVec2(350, 240)};
  input.line_height = 15.0f;
  return input;
}

void expect_apart_and_inside(const LegendLayoutInput& input, const LegendLayout& layout,
                             const std::string& what) {
  EXPECT_TRUE(layout.legend.empty() || contains(input.area, layout.legend)) << what;
  for (const PlotRect& e : layout.entries) {
    EXPECT_TRUE(contains(layout.legend, e)) << what;
  }
  for (std::size_t k = 0; k < layout.target_labels.size(); ++k) {
    const PlotRect& label = layout.target_labels[k];
    if (label.empty()) continue;
    EXPECT_TRUE(contains(input.area, label)) << what << ": label " << k;
    EXPECT_FALSE(overlaps(label, layout.legend)) << what << ": label " << k;
    for (std::size_t j = 0; j < k; ++j) {
      EXPECT_FALSE(overlaps(label, layout.target_labels[j])) << what << ": labels " << j << k;
    }
  }
}

TEST(LegendLayout, TheLegendKeepsItsCornerWhenNothingIsInTheWay) {
  LegendLayoutInput input = area_300_by_200();
  input.entry_widths = {20.0f, 30.0f};
  input.target_lines = {200.0f};
  input.target_label_sizes = {ImVec2(60, 15)};
  const LegendLayout layout = legend_and_target_label_rects(input);
  // Where the legend always was: 3 px in from the top left; the label at the line's right end.
  EXPECT_EQ(layout.legend.min.x, 53.0f);
  EXPECT_EQ(layout.legend.min.y, 43.0f);
  EXPECT_EQ(layout.legend.max.x, 56.0f + 50.0f + 60.0f);
  ASSERT_EQ(layout.entries.size(), 2u);
  EXPECT_EQ(layout.entries[1].min.x, 56.0f + 50.0f);
  ASSERT_EQ(layout.target_labels.size(), 1u);
  EXPECT_EQ(layout.target_labels[0].max.x, 346.0f);
  EXPECT_EQ(layout.target_labels[0].max.y, 199.0f);  // above its line
  expect_apart_and_inside(input, layout, "plain");
}

TEST(LegendLayout, ALabelUnderTheLegendOrCutByTheTopMovesAndTheLegendMakesWay) {
  LegendLayoutInput input = area_300_by_200();
  // A legend as wide as the area, a label on a line 6 px under the top (no room above it) and
  // another near the bottom: neither corner row is free.
  input.entry_widths = {60.0f, 60.0f, 60.0f};
  input.target_lines = {46.0f, 228.0f};
  input.target_label_sizes = {ImVec2(70, 15), ImVec2(90, 15)};
  const LegendLayout layout = legend_and_target_label_rects(input);
  expect_apart_and_inside(input, layout, "wide legend");
  ASSERT_EQ(layout.target_labels.size(), 2u);
  EXPECT_GT(layout.target_labels[0].min.y, 46.0f);  // below the line at the top
  EXPECT_LT(layout.target_labels[1].max.y, 228.0f);
  // Data in the middle band keeps the legend off it where a free band exists.
  input.data = {{ImVec2(50.0f, 140.0f), ImVec2(350.0f, 140.0f)}};  // one segment, no sample inside
  const LegendLayout avoiding = legend_and_target_label_rects(input);
  expect_apart_and_inside(input, avoiding, "wide legend, data in the middle");
  EXPECT_FALSE(avoiding.legend.min.y <= 140.0f && avoiding.legend.max.y > 140.0f);
}

TEST(LegendLayout, EntriesWrapIntoRowsNoWiderThanTheArea) {
  LegendLayoutInput input = area_300_by_200();
  input.entry_widths = {100.0f, 100.0f, 100.0f};  // 130 px each with line and gap: two rows
  const LegendLayout layout = legend_and_target_label_rects(input);
  ASSERT_EQ(layout.entries.size(), 3u);
  EXPECT_EQ(layout.entries[1].min.y, layout.entries[0].min.y);
  EXPECT_EQ(layout.entries[2].min.y, layout.entries[0].min.y + 17.0f);
  EXPECT_EQ(layout.entries[2].min.x, layout.entries[0].min.x);
  expect_apart_and_inside(input, layout, "wrapped");
  // A line out of view has no label; no entries, no legend.
  input.entry_widths.clear();
  input.target_lines = {10.0f};
  input.target_label_sizes = {ImVec2(40, 15)};
  const LegendLayout none = legend_and_target_label_rects(input);
  EXPECT_TRUE(none.legend.empty());
  ASSERT_EQ(none.target_labels.size(), 1u);
  EXPECT_TRUE(none.target_labels[0].empty());
}

// The paper's Figs. 3, 4 and 5 through draw_plot at the sizes the dashboard and the workbench give
// them (a 1280×800 dashboard's cells are about 345×350, an 800×600 one's 215×260): the legend and
// the target labels the plot drew are apart and inside its area.
TEST_F(PlotMenu, ThePapersFiguresKeepLegendAndTargetLabelsApart) {
  const ViewModel view = paper_view();
  for (const AngleUnit unit : {AngleUnit::kRadians, AngleUnit::kDegrees}) {
    const PlotSpec figures[3] = {angle_figure(view, unit), euler_figure(view, unit),
                                 rate_figure(view, unit)};
    for (const PlotSpec& figure : figures) {
      for (const ImVec2 cell : {ImVec2(215, 260), ImVec2(260, 300), ImVec2(345, 350),
                                ImVec2(420, 260), ImVec2(600, 390)}) {
        spec = figure;
        state = PlotState{};
        Image image;
        for (int k = 0; k < 2; ++k) {
          renderer_.new_frame();
          ImGui::SetNextWindowPos(ImVec2(0, 0));
          ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
          ImGui::Begin("plot", nullptr, ImGuiWindowFlags_NoDecoration);
          draw_plot("figure", spec, state, cell);
          ImGui::End();
          renderer_.render();
          image = renderer_.read_pixels();
          renderer_.end_frame();
        }
        const std::string what = spec.title + (unit == AngleUnit::kDegrees ? " deg " : " rad ") +
                                 std::to_string(static_cast<int>(cell.x)) + "x" +
                                 std::to_string(static_cast<int>(cell.y));
        LegendLayoutInput area;
        area.area = {state.area_min, state.area_max};
        ASSERT_EQ(state.layout.target_labels.size(), spec.targets.size()) << what;
        for (const PlotRect& label : state.layout.target_labels) {
          EXPECT_FALSE(label.empty()) << what;  // every target is in view after a fit
        }
        EXPECT_EQ(state.layout.entries.size(), 3u) << what;
        expect_apart_and_inside(area, state.layout, what);
        if (cell.x == 215.0f && unit == AngleUnit::kRadians) {
          test::keep(image, "layout_" + std::to_string(spec.title[5] - '0') + ".png");
        }
      }
    }
  }
}

}  // namespace
}  // namespace felis::ui
