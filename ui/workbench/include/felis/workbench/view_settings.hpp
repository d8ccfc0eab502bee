// What the workbench's panels share besides the document: the named widget rectangles a script
// clicks, the left panel's tabs, the view settings kept in a session's "ui" block, and the texts
// and steps the panels show.
#pragma once

#include <imgui.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "felis/session/format.hpp"
#include "felis/ui/dashboard.hpp"
#include "felis/workbench/runner.hpp"

namespace felis::workbench {

// Where each named widget was drawn in the last frame (visible widgets only).
class WidgetRegistry {
 public:
  struct Rect {
    ImVec2 min, max;
    // Where it could be seen: the clip rectangle it was drawn in (its panel, table cell or
    // window), whether that region scrolls vertically, and the width its label needs inside it
    // (0: no label to fit, e.g. a text field).
    ImVec2 clip_min = ImVec2(-1e30f, -1e30f), clip_max = ImVec2(1e30f, 1e30f);
    bool scrolls = false;
    float label_width = 0.0f;
    [[nodiscard]] ImVec2 centre() const { return ImVec2((min.x + max.x) / 2, (min.y + max.y) / 2); }
    // It lies inside its clip rectangle (vertically too unless its region scrolls) and its label
    // fits in it: nothing of it is cut off.
    [[nodiscard]] bool fits(float tolerance = 1.0f) const;
  };
  void clear() { rects_.clear(); }
  void add(const std::string& name, ImVec2 min, ImVec2 max) { rects_[name] = Rect{min, max}; }
  // The last item ImGui drew, when visible, with its clip rectangle; label_width as in Rect.
  void add_last_item(const std::string& name, float label_width = 0.0f);
  [[nodiscard]] const Rect* find(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> names(const std::string& prefix) const;
  // The names of the items that do not fit (Rect::fits).
  [[nodiscard]] std::vector<std::string> cut_off() const;

 private:
  std::map<std::string, Rect> rects_;
};

// The left panel's tabs.
enum class Tab { kRun, kModel, kControls, kHelp };
inline constexpr Tab kTabs[] = {Tab::kRun, Tab::kModel, Tab::kControls, Tab::kHelp};
const char* tab_label(Tab tab);  // "Run", "Model & problem", "Controls", "Help"

// The view settings kept in the session's "ui" object.
struct ViewSettings {
  Tab tab = Tab::kRun;
  double time = -1.0;  // [s] shown instant; < 0: the end of the motion
  bool playing = false;
  double speed = 1.0;  // motion seconds per wall second
  bool loop = true;
  ui::AngleUnit angle_unit = ui::AngleUnit::kRadians;
  ui::Camera camera;
  bool follow = false;  // the 3D view turns with the robot (ui::DashboardState::follow)
  // The UI scale (fonts and sizes), one of kUiScales; a window too small for it draws at the
  // largest that fits (kMinWindow per unit of scale).
  double scale = 1.0;
  // Where the splitters are. left_width: the left panel's width in unscaled pixels (0: 31 % of the
  // window, 300 to 440 px). The others are fractions: the right side's first and second rows of
  // its height, the 3D view of the first row's width, the results of the last row's width.
  struct Layout {
    double left_width = 0.0;
    double row_a = 0.42;
    double row_b = 0.27;
    double robot = 0.46;
    double results = 0.56;
    bool operator==(const Layout&) const = default;
  } layout;
  bool operator==(const ViewSettings&) const = default;
};

// The smallest window the workbench lays out at scale 1 (every text fits); at scale s it needs s
// times as much. The window cannot be made smaller (the backend's size limits).
inline constexpr float kMinWindowWidth = 800.0f;
inline constexpr float kMinWindowHeight = 600.0f;
// The scales Ctrl+= and Ctrl+- step through (Ctrl+0: 1).
inline constexpr double kUiScales[] = {0.8, 0.9, 1.0, 1.1, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0};
// The next scale up (step > 0) or down from scale, clamped to the list's ends.
double step_scale(double scale, int step);
// The scale a frame of display size [px] draws at: the wanted one, or the largest of kUiScales
// at which the window holds the minimum window (never below the list's first).
double fitting_scale(double wanted, ImVec2 display);
Json view_settings_to_json(const ViewSettings& settings);
// Unknown or malformed fields keep their defaults (the ui object is free-form).
ViewSettings view_settings_from_json(const Json& ui);

// The Run tab's progress bar text: "41 / 500, 12 s left" while it runs, "stopped at 41 of 500"
// after Stop, "done (500 / 500)", "polishing", or "idle".
std::string progress_text(const RunSnapshot& run);

// value rounded to a multiple of step (1, 2 or 5 × 10^k), as close to decimal as doubles allow.
double snap_to_step(double value, double step);

// Places the next item of this width on the same line as the last one when it fits there before
// the region's right edge (its clip rectangle), and on the next line otherwise: rows that flow.
void same_line_if_fits(float width);

// A muted note that wraps at the panel's edge (the panels' explanations under a heading).
void note(const char* text);

// The panels' text colours, readable on the light theme.
inline const ImVec4 kGood(0.10f, 0.52f, 0.22f, 1.0f);
inline const ImVec4 kBad(0.80f, 0.15f, 0.15f, 1.0f);
inline const ImVec4 kMuted(0.38f, 0.40f, 0.45f, 1.0f);

}  // namespace felis::workbench
