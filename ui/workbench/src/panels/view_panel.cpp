// The 3D view and its player: turn (drag), pan (right drag), zoom (wheel), play, scrub, loop,
// speed, and the camera presets.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include "felis/ui/dashboard.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/panels.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

void ViewPanel::draw(Workbench& wb, ImVec2 size) {
  const ImGuiStyle& style = ImGui::GetStyle();
  const float bar_h = 2 * ImGui::GetFrameHeightWithSpacing() + wb.px(6);
  const ImVec2 view_size(size.x, std::max(wb.px(40), size.y - bar_h));
  wb.dashboard().time = wb.view().time;
  wb.dashboard().camera = wb.view().camera;
  wb.dashboard().angle_unit = wb.view().angle_unit;
  // The camera is turned here (drag, wheel) and set by the preset buttons below the view, so the
  // view's own overlay buttons stay off.
  wb.dashboard().interactive = false;
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("camera", view_size);
  wb.name_item("3D view");
  ui::Camera& camera = wb.view().camera;
  const ImGuiIO& io = ImGui::GetIO();
  if (ImGui::IsItemActive() && ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
    camera.yaw -= io.MouseDelta.x * 0.01;
    camera.pitch = std::clamp(camera.pitch + io.MouseDelta.y * 0.01, -1.5, 1.5);
  }
  if (ImGui::IsItemHovered() && io.MouseWheel != 0.0f) {
    camera.distance =
        std::clamp(camera.distance * std::pow(0.9, static_cast<double>(io.MouseWheel)), 5.0, 300.0);
  }
  ImGui::SetCursorScreenPos(origin);
  wb.dashboard().camera = camera;
  ui::draw_view(wb.renderer(), wb.view_model(), wb.dashboard(), ui::View::kRobot, view_size);

  // The player: play/pause, scrub, loop; then speed and the camera presets.
  ImGui::SetCursorPos(ImVec2(wb.px(6), view_size.y + wb.px(4)));
  const char* play_label = wb.view().playing ? "Pause" : "Play";
  if (wb.button(play_label, ImVec2(wb.px(60), 0))) {
    if (!wb.view().playing && wb.view().time >= wb.view_model().end_time() - 1e-9) {
      wb.view().time = 0.0;
    }
    if (!wb.view().playing && wb.view().time < 0.0) wb.view().time = 0.0;
    wb.view().playing = !wb.view().playing;
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Play or pause the motion (Space)");
  ImGui::SameLine();
  float t = static_cast<float>(ui::shown_time(wb.view_model(), wb.dashboard()));
  const float loop_w =
      ImGui::CalcTextSize("Loop").x + ImGui::GetFrameHeight() + 2 * style.ItemSpacing.x;
  ImGui::SetNextItemWidth(std::max(wb.px(60), size.x - wb.px(60) - loop_w - wb.px(12)));
  if (ImGui::SliderFloat("##time", &t, 0.0f, static_cast<float>(wb.view_model().end_time()),
                         "t = %.2f s")) {
    wb.view().time = t;
    wb.view().playing = false;
  }
  wb.name_item("time");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Scrub the motion; the plots show the same instant");
  ImGui::SameLine();
  ImGui::Checkbox("Loop", &wb.view().loop);
  wb.name_item("Loop");

  ImGui::SetCursorPosX(wb.px(6));
  float speed = static_cast<float>(wb.view().speed);
  ImGui::SetNextItemWidth(wb.px(120));
  if (ImGui::SliderFloat("##speed", &speed, 0.1f, 4.0f, "speed %.2f×",
                         ImGuiSliderFlags_Logarithmic)) {
    wb.view().speed = speed;
  }
  wb.name_item("speed");
  for (ui::CameraPreset preset : {ui::CameraPreset::kThreeQuarter, ui::CameraPreset::kSide,
                                  ui::CameraPreset::kFront, ui::CameraPreset::kTop}) {
    ImGui::SameLine();
    if (wb.button(ui::to_string(preset))) camera = ui::camera_preset(preset);
  }
}

}  // namespace felis::workbench
