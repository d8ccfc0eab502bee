// The views of a result, drawn into the current ImGui frame: the 3D robot, the paper's Figs. 2–5,
// the optimiser's convergence, and a summary (J, energy, terminal error, landed or not). Plain data
// in (ViewModel + DashboardState); the interactive workbench and the headless snapshots share it.
#pragma once

#include <imgui.h>

#include <array>
#include <string>

#include "felis/ui/plot.hpp"
#include "felis/ui/scene.hpp"
#include "felis/ui/view_model.hpp"

namespace felis::ui {

class Renderer;

enum class View { kDashboard, kRobot, kTorques, kAngles, kEuler, kRates, kConvergence };

// "dashboard" / "robot" / "torques" / "angles" / "euler" / "rates" / "convergence"; parse throws
// std::invalid_argument listing the choices.
const char* to_string(View view);
View parse_view(const std::string& name);

// Series colours. A torque and the angle it drives share a colour, and the front (θ1) and rear (θ2)
// bodies have the 3D view's colours.
inline constexpr ImU32 kBendColour = IM_COL32(128, 60, 170, 255);   // ψ, u1
inline constexpr ImU32 kFrontColour = IM_COL32(226, 120, 20, 255);  // θ1, u2, front body
inline constexpr ImU32 kRearColour = IM_COL32(40, 100, 200, 255);   // θ2, u3, rear body
inline constexpr ImU32 kEulerColours[3] = {IM_COL32(205, 40, 40, 255), IM_COL32(30, 150, 60, 255),
                                           IM_COL32(20, 160, 175, 255)};  // χ1, χ2, χ3
inline constexpr ImU32 kRateColours[3] = {IM_COL32(128, 60, 170, 255), IM_COL32(150, 90, 40, 255),
                                          IM_COL32(215, 70, 160, 255)};  // ψ̇, φ̇1, φ̇2
inline constexpr ImU32 kCostColour = IM_COL32(30, 30, 36, 255);

// The state's components as the figures, tables and the workbench name them (MODEL.md's order).
inline constexpr std::array<const char*, kStateDim> kStateLabels = {
    "ψ", "θ1", "θ2", "χ1", "χ2", "χ3", "dψ/dt", "dφ1/dt", "dφ2/dt"};

struct DashboardState {
  double time =
      -1.0;        // [s] the instant shown in the 3D view and by the plots' cursor; < 0: the end
  int ghosts = 0;  // ≥ 2: the 3D view shows that many poses evenly spread over [0, T]
  AngleUnit angle_unit = AngleUnit::kRadians;
  Camera camera;
  bool interactive = false;  // camera drag/zoom and preset buttons (off in snapshots)
  PlotState torques, angles, euler, rates, convergence;
  // A result to compare with (a pinned result or another session), drawn as ghost curves in every
  // figure and a faded robot beside this one; null for none. Not owned.
  const ViewModel* reference = nullptr;
  // The view follows the robot: its orientation (χ1, χ2, χ3) is taken out of the poses shown, so
  // the 3D view turns with the robot and shows only its bending and twisting.
  bool follow = false;
};

// A figure with the reference's curves as ghosts: the same colours, faint and thin, under one
// legend entry "reference" that hides them all (knot rings are left out).
void add_reference(PlotSpec& figure, const PlotSpec& reference);
// The figure a view shows (kTorques, kAngles, kEuler, kRates, kConvergence), with the state's
// angle unit and its reference's ghosts.
PlotSpec figure(View which, const ViewModel& view, const DashboardState& state);
// The convergence plot (the cached figure when there is no reference to add).
void draw_convergence_plot(const ViewModel& view, DashboardState& state, ImVec2 size,
                           LayerCache* cache);

// The figures as plot specs (Figs. 2–5 and the convergence curve), with x_f as target markers.
PlotSpec torque_figure(const ViewModel& view);
PlotSpec angle_figure(const ViewModel& view, AngleUnit unit);
PlotSpec euler_figure(const ViewModel& view, AngleUnit unit);
PlotSpec rate_figure(const ViewModel& view, AngleUnit unit);
// The convergence figure is made once per view and history (see ViewModel::convergence_cache): the
// reference lives as long as the view and its history stay unchanged.
const PlotSpec& convergence_figure(const ViewModel& view);

// The 3D scene for the state's time (or the ghost strip), without drawing it.
SceneSpec scene_for(const ViewModel& view, const DashboardState& state, double aspect);

// Draws `which` at the cursor of the current window, filling `size`.
void draw_view(Renderer& renderer, const ViewModel& view, DashboardState& state, View which,
               ImVec2 size);

// text's first line, cut at a UTF-8 character boundary and ended with "…" where it does not fit in
// `width` pixels of the current font (whole when it fits). One pass, whatever its length.
std::string fit_text(const std::string& text, float width);
// value in as many significant digits as fit in `room` pixels of the current font (the shortest
// exact text when it fits, else fewer digits, at least one, then scientific), the way a
// spreadsheet shows a number in a narrow cell.
std::string fit_number(double value, float room);

// What the summary and the workbench's results say about a motion, in one way: its verdict
// ("LANDED: all errors < 0.150", "NOT LANDED: χ2 off by -6.166 (≥ 0.150)", "INFEASIBLE: …"),
// and x(T), x_f and the error per component, the error coloured by error_colour — both from the
// engine's one definition (felis/problem.hpp: landing, grade_terminal_error: green below
// kOnTargetTolerance, amber below kLandingTolerance, red from it on, so the verdict is LANDED
// exactly when no error is red) — as rows (the dashboard's narrow panel) or as columns (the
// workbench's wide one).
inline constexpr ImU32 kGoodColour = IM_COL32(26, 140, 56, 255);
inline constexpr ImU32 kNearColour = IM_COL32(190, 130, 20, 255);
inline constexpr ImU32 kBadColour = IM_COL32(200, 40, 40, 255);
ImU32 error_colour(double error);
void draw_verdict(const ViewModel& view, AngleUnit unit);
enum class TableLayout { kRows, kColumns };
// kColumns sizes each column to its widest cell; terminal_table_width is the width that needs.
void draw_terminal_state(const ViewModel& view, AngleUnit unit, TableLayout layout);
float terminal_table_width(const ViewModel& view, AngleUnit unit);

// The instant a state shows, clamped to the motion.
double shown_time(const ViewModel& view, const DashboardState& state);

}  // namespace felis::ui
