// The Help tab: first steps, the shortcuts, and which backend draws.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include "felis/ui/renderer.hpp"
#include "felis/workbench/panels.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

void HelpPanel::draw(Workbench& wb) {
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextUnformatted("First steps");
  for (const char* step :
       {"Run ▸ Optimise: the swarm searches for torques that turn the robot over.",
        "Drag a ring on the torque plot to change a knot; everything re-simulates.",
        "Play the motion under the 3D view; click a plot to move the time cursor.",
        "Settings show their range and unit when hovered; type a value, then Enter. Angles "
        "accept 7pi/12."}) {
    ImGui::Bullet();
    ImGui::TextWrapped("%s", step);
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Results");
  // The engine's definitions (felis/problem.hpp: landing), in the words the README uses.
  // No line may start with a glyph that reaches left of its box (J, a bar): the words avoid them.
  ImGui::TextWrapped(
      "The cost, energy and verdict shown are those of the knots shown. LANDED means every "
      "component of x(T) − x_f (the terminal error the cost penalises, angles not wrapped) is "
      "below %g rad or rad/s: the error row is green below %g, amber below %g, red from %g on, "
      "so a red error is never LANDED. The Run tab's best is the run's best point, elsewhere once "
      "a knot is edited; a saved session states both.",
      kLandingTolerance, kOnTargetTolerance, kLandingTolerance, kLandingTolerance);
  ImGui::Separator();
  ImGui::TextUnformatted("Shortcuts");
  const char* rows[][2] = {{"Ctrl+Z", "undo"},
                           {"Ctrl+Shift+Z, Ctrl+Y", "redo"},
                           {"Ctrl+S", "save"},
                           {"Ctrl+O", "open"},
                           {"Ctrl+Q", "quit (asks about unsaved changes)"},
                           {"F5", "optimise"},
                           {"Esc", "stop the optimiser"},
                           {"Space", "play / pause"},
                           {"F1", "this help"},
                           {"mouse wheel, drag", "zoom and pan a plot; turn the 3D view"},
                           {"right drag", "move the 3D view (three-quarter resets it)"},
                           {"double click", "fit a plot to its data"}};
  if (ImGui::BeginTable("shortcuts", 2, ImGuiTableFlags_RowBg)) {
    for (const auto& row : rows) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(row[0]);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(row[1]);
    }
    ImGui::EndTable();
  }
  ImGui::Separator();
  ImGui::TextColored(kMuted, "Backend: %s", wb.renderer().backend_reason().c_str());
  ImGui::PopTextWrapPos();
}

}  // namespace felis::workbench
