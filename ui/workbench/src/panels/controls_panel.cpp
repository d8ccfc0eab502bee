// The Controls tab (the parametrisation's settings and the knot table) and the torque plot, whose
// rings drag the knots.
#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include "felis/session/parameters.hpp"
#include "felis/ui/dashboard.hpp"
#include "felis/ui/plot.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/panels.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

namespace {

constexpr std::array<ImU32, kInputDim> kInputColours = {ui::kBendColour, ui::kFrontColour,
                                                        ui::kRearColour};

}  // namespace

void ControlsPanel::draw_tab(Workbench& wb, Fields& fields) {
  note("Control parametrisation (paper Sec. III)");
  fields.rows(wb, "controls.");
  ImGui::Separator();
  const ControlsConfig& c = wb.session().controls;
  const bool spline = c.basis == BasisKind::kSpline;
  note(spline ? "Knot values ζ [N·m] per input; drag the rings on the torque "
                "plot, or type a value (it counts when you leave the cell)."
              : "Fourier coefficients [a0, a1, b1, …] per input [N·m].");
  const ImGuiTableFlags flags =
      ImGuiTableFlags_SizingStretchSame | ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH;
  if (!ImGui::BeginTable("knots", 1 + kInputDim, flags)) return;
  ImGui::TableSetupColumn(spline ? "t [s]" : "coef.");
  for (const char* name : {"u1 (ψ)", "u2 (θ1)", "u3 (θ2)"}) ImGui::TableSetupColumn(name);
  ImGui::TableHeadersRow();
  const int n = c.values_per_input();
  for (int k = 0; k < n; ++k) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::AlignTextToFramePadding();
    if (spline) {
      ImGui::Text("%.3f", wb.session().problem.duration * k / c.intervals);
    } else {
      ImGui::Text("%s%d", k == 0 ? "a" : (k % 2 == 1 ? "a" : "b"), k == 0 ? 0 : (k + 1) / 2);
    }
    for (int j = 0; j < kInputDim; ++j) {
      ImGui::TableNextColumn();
      const double v = c.coefficients[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
      if (spline && c.zero_ends && (k == 0 || k == c.intervals)) {
        ImGui::TextDisabled("0 (fixed)");
        continue;
      }
      ImGui::PushID(j * 100000 + k);
      // The cell shows as many digits as fit; hovering shows, and editing starts from, them all.
      const std::string full = format_value(v);
      const float room = ImGui::GetContentRegionAvail().x - 2.0f * ImGui::GetStyle().FramePadding.x;
      const std::string name = "knot-value:" + std::to_string(j + 1) + ":" + std::to_string(k);
      if (const auto typed = fields.edit(wb, "##knot", name, ui::fit_number(v, room), full,
                                         ImGuiInputTextFlags_CharsScientific)) {
        char* end = nullptr;
        const double number = std::strtod(typed->c_str(), &end);
        if (end != typed->c_str() && *end == '\0') {
          wb.set_coefficient(j, k, number);
        } else {
          wb.refuse_edit(std::string("u") + std::to_string(j + 1) + ": \"" + *typed +
                         "\" is not a number");
        }
        fields.refused_at(wb.edit_error().empty() ? std::string() : name);
      }
      if (ImGui::IsItemHovered() && !ImGui::IsItemActive())
        ImGui::SetTooltip("%s N·m", full.c_str());
      ImGui::PopID();
    }
  }
  ImGui::EndTable();
}

void ControlsPanel::draw_plot(Workbench& wb, ImVec2 size) {
  const ControlsConfig& c = wb.session().controls;
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  // Knot handles go in before the plot, so that they, not the plot's pan, take the mouse: on a
  // linear axis (a log one has no place for negative torques) and for the inputs shown.
  ui::PlotSpec spec = ui::figure(ui::View::kTorques, wb.view_model(), wb.dashboard());
  const bool linear = ui::shown_y_scale(spec, wb.torque_plot()) == ui::AxisScale::kLinear;
  if (c.basis == BasisKind::kSpline && linear &&
      wb.torque_plot().area_max.x > wb.torque_plot().area_min.x) {
    const ui::PlotState& s = wb.torque_plot();
    const float w = s.area_max.x - s.area_min.x;
    const double xr = std::max(s.x_max - s.x_min, 1e-12);
    const double yr = std::max(s.y_max - s.y_min, 1e-12);
    for (int j = 0; j < kInputDim; ++j) {
      if (!ui::series_shown(wb.torque_plot(), spec.series[static_cast<std::size_t>(j)])) continue;
      for (int k = 0; k <= c.intervals; ++k) {
        if (c.zero_ends && (k == 0 || k == c.intervals)) continue;
        const double t = wb.session().problem.duration * k / c.intervals;
        const double v = c.coefficients[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
        const ImVec2 centre(s.area_min.x + static_cast<float>((t - s.x_min) / xr) * w,
                            *wb.torque_plot_y(v));
        // A knot off the plot is not drawn, unless it is the one being dragged: its button must
        // stay submitted, or its release would never end the drag.
        const bool held = wb.dragged_knot() == std::make_pair(j, k);
        if (!held && (centre.y < s.area_min.y - 4 || centre.y > s.area_max.y + 4)) continue;
        const float r = wb.px(7);
        ImGui::SetCursorScreenPos(ImVec2(centre.x - r, centre.y - r));
        ImGui::PushID(j * 100000 + k);
        ImGui::InvisibleButton("knot", ImVec2(2 * r, 2 * r));
        ImGui::PopID();
        const std::string name = "knot:" + std::to_string(j + 1) + ":" + std::to_string(k);
        wb.name_item(name);
        if (ImGui::IsItemActivated()) wb.begin_knot_drag(j, k);
        const bool dragged = wb.dragged_knot() == std::make_pair(j, k);
        if (ImGui::IsItemActive() && dragged) {
          const ImVec2 moved = ImGui::GetMouseDragDelta(ImGuiMouseButton_Left, 0.0f);
          double shown = v;
          if (moved.x != 0.0f || moved.y != 0.0f) {  // a click alone leaves the knot where it is
            const double mouse_y = ImGui::GetIO().MousePos.y;
            const double value =
                s.y_min + (s.area_max.y - mouse_y) / (s.area_max.y - s.area_min.y) * yr;
            shown = snap_to_step(value, wb.torque_drag_step());
            wb.drag_knot_to(shown);
          }
          ImGui::SetTooltip("u%d knot %d (t = %.2f s): %s N·m", j + 1, k, t,
                            format_value(shown).c_str());
        } else if (ImGui::IsItemHovered()) {
          ImGui::SetTooltip("u%d knot %d (t = %.2f s): %.3f N·m\ndrag to change", j + 1, k, t, v);
          ImGui::GetWindowDrawList()->AddCircle(
              centre, r, kInputColours[static_cast<std::size_t>(j)], 16, wb.px(3));
        }
        if (ImGui::IsItemDeactivated() && dragged) wb.end_knot_drag();
      }
    }
    ImGui::SetCursorScreenPos(origin);
  }
  // A drag moved the knots just now: the figure is made again from the new view model (once a
  // frame otherwise: it copies every curve).
  const bool stale = wb.view_stale();
  const ui::ViewModel& view = wb.fresh_view_model();
  if (stale) spec = ui::figure(ui::View::kTorques, view, wb.dashboard());
  double time = ui::shown_time(view, wb.dashboard());
  const double before = time;
  ui::draw_plot("torques", spec, wb.torque_plot(), size, &time, &wb.renderer().layers());
  if (time != before) wb.show_time(time);
}

}  // namespace felis::workbench
