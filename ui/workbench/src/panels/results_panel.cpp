// The results: J, the verdict, energy and terminal cost, the terminal state table; the three
// figures (angles, Euler angles, rates) and the convergence plot, each with the time cursor.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include "felis/ui/dashboard.hpp"
#include "felis/ui/plot.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/panels.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

void ResultsPanel::draw_summary(Workbench& wb) {
  const ui::ViewModel& view = wb.view_model();
  const Evaluation& e = view.evaluation;
  ImGui::PushFont(wb.renderer().fonts().heading);
  ImGui::Text("J = %.5g", e.cost);
  ImGui::PopFont();
  // The pieces flow: each on the line before when it fits there (a narrow panel stacks them).
  ImGui::SameLine(0, wb.px(16));
  ImGui::AlignTextToFramePadding();
  ImGui::PushTextWrapPos(0.0f);
  ui::draw_verdict(view, wb.view().angle_unit);
  ImGui::PopTextWrapPos();
  const double terminal = wb.session().problem.penalty * e.terminal_error.squaredNorm();
  char text[128];
  std::snprintf(text, sizeof text, "energy ∫u·u dt = %.5g", e.energy);
  ImGui::TextUnformatted(text);
  std::snprintf(text, sizeof text, "τ‖x(T) − x_f‖² = %.5g", terminal);
  same_line_if_fits(ImGui::CalcTextSize(text).x);
  ImGui::TextUnformatted(text);
  if (view.reference_cost > 0.0) {
    std::snprintf(text, sizeof text, "(paper: J = %.2f)", view.reference_cost);
    same_line_if_fits(ImGui::CalcTextSize(text).x);
    ImGui::TextColored(kMuted, "%s", text);
  }
  if (std::isfinite(view.run_best_cost)) {
    // The headline is the knots shown; the Run tab's "best J" is the run's, at other knots.
    std::snprintf(text, sizeof text, "(run's best: J = %.5g, other knots)", view.run_best_cost);
    same_line_if_fits(ImGui::CalcTextSize(text).x);
    ImGui::TextColored(kMuted, "%s", text);
    wb.name_item("run-best-note");
  }
  if (const ui::ViewModel* ref = wb.dashboard().reference) {
    // Against the reference: how much better or worse, and how far apart the landings are.
    const Evaluation& r = ref->evaluation;
    std::snprintf(text, sizeof text, "vs %s: ΔJ = %+.5g", wb.reference_name().c_str(),
                  e.cost - r.cost);
    ImGui::TextColored(kMuted, "%s", text);
    std::snprintf(text, sizeof text, "Δenergy = %+.5g", e.energy - r.energy);
    same_line_if_fits(ImGui::CalcTextSize(text).x);
    ImGui::TextColored(kMuted, "%s", text);
    std::snprintf(text, sizeof text, "‖x(T) − x_ref(T)‖ = %.4g",
                  (e.final_state - r.final_state).norm());
    same_line_if_fits(ImGui::CalcTextSize(text).x);
    ImGui::TextColored(kMuted, "%s", text);
  }
  ui::draw_terminal_state(view, wb.view().angle_unit, ui::TableLayout::kColumns);
  char legend[160];
  std::snprintf(legend, sizeof legend, "error = x(T) − x_f; green < %g, red ≥ %g: not landed",
                kOnTargetTolerance, kLandingTolerance);
  note(legend);
}

float ResultsPanel::width_needed(Workbench& wb) {
  return ui::terminal_table_width(wb.view_model(), wb.view().angle_unit) + 2.0f * wb.px(6) +
         2.0f;  // the panel's padding and border
}

void ResultsPanel::draw_figure(Workbench& wb, int which, ImVec2 size) {
  const ui::ViewModel& view = wb.view_model();
  ui::DashboardState& dashboard = wb.dashboard();
  double time = ui::shown_time(view, dashboard);
  const double before = time;
  const char* ids[3] = {"angles", "euler", "rates"};
  const ui::View views[3] = {ui::View::kAngles, ui::View::kEuler, ui::View::kRates};
  ui::PlotState* states[3] = {&dashboard.angles, &dashboard.euler, &dashboard.rates};
  const int k = std::clamp(which, 0, 2);
  ui::draw_plot(ids[k], ui::figure(views[k], view, dashboard), *states[k], size, &time,
                &wb.renderer().layers());
  if (time != before) wb.show_time(time);
}

void ResultsPanel::draw_convergence(Workbench& wb, ImVec2 size) {
  ui::draw_convergence_plot(wb.view_model(), wb.dashboard(), size, &wb.renderer().layers());
}

}  // namespace felis::workbench
