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
  // The scrubber takes the room between Play and Loop.
  const float loop_w = ImGui::GetFrameHeight() + style.ItemInnerSpacing.x +
                       ImGui::CalcTextSize("Loop").x + style.ItemSpacing.x + wb.px(6);
  ImGui::SetNextItemWidth(std::max(wb.px(60), ImGui::GetContentRegionAvail().x - loop_w));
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

  // Speed is dragged or typed (a field without a handle over its text), then the camera presets,
  // or one "view" menu of them when the panel is too narrow for the buttons.
  ImGui::SetCursorPosX(wb.px(6));
  float speed = static_cast<float>(wb.view().speed);
  ImGui::SetNextItemWidth(wb.px(110));
  if (ImGui::DragFloat("##speed", &speed, 0.01f, 0.1f, 4.0f, "speed %.2f×",
                       ImGuiSliderFlags_Logarithmic | ImGuiSliderFlags_AlwaysClamp)) {
    wb.view().speed = speed;
  }
  wb.name_item("speed");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Motion seconds per second: drag, or double-click and type");
  constexpr ui::CameraPreset kPresets[] = {ui::CameraPreset::kThreeQuarter, ui::CameraPreset::kSide,
                                           ui::CameraPreset::kFront, ui::CameraPreset::kTop};
  float buttons_w = 0.0f;
  for (ui::CameraPreset preset : kPresets) {
    buttons_w += ImGui::CalcTextSize(ui::to_string(preset)).x + 2 * style.FramePadding.x +
                 style.ItemSpacing.x;
  }
  const float right_room = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x -
                           ImGui::GetItemRectMax().x - wb.px(6);
  // The screenshot button ends the row: the 3D view as a PNG (the export box, as in Export).
  const auto screenshot = [&](bool menu) {
    const bool pressed = menu ? ImGui::Selectable("screenshot (PNG)…") : wb.button("PNG");
    if (menu) wb.name_item("screenshot");
    if (!menu && ImGui::IsItemHovered()) ImGui::SetTooltip("Save the 3D view as a PNG picture");
    if (pressed) {
      wb.set_export_view(ui::View::kRobot);
      wb.ask_export(ExportKind::kViewPng,
                    wb.export_suggestion(ExportKind::kViewPng, ui::View::kRobot));
    }
  };
  buttons_w += ImGui::CalcTextSize("PNG").x + 2 * style.FramePadding.x + style.ItemSpacing.x;
  if (buttons_w <= right_room) {
    for (ui::CameraPreset preset : kPresets) {
      ImGui::SameLine();
      if (wb.button(ui::to_string(preset))) camera = ui::camera_preset(preset);
    }
    ImGui::SameLine();
    screenshot(false);
  } else {
    ImGui::SameLine();
    if (wb.button("camera ▾")) ImGui::OpenPopup("camera_presets");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("Camera presets (three-quarter resets the view)");
    if (ImGui::BeginPopup("camera_presets")) {
      for (ui::CameraPreset preset : kPresets) {
        if (ImGui::Selectable(ui::to_string(preset))) camera = ui::camera_preset(preset);
        wb.name_item(ui::to_string(preset));
      }
      screenshot(true);
      ImGui::EndPopup();
    }
  }
}

}  // namespace felis::workbench
