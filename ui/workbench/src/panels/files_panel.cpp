// The toolbar (New, Open, Save, Save as, Undo, Redo, the file's name, the status line) and the
// file dialogs: Open / Save as, "Replace file?" and "Unsaved changes".
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <system_error>
#include <vector>

#include "felis/ui/dashboard.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/panels.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

void FilesPanel::draw_toolbar(Workbench& wb, float height) {
  ImGui::BeginGroup();
  if (wb.button("New")) ImGui::OpenPopup("new_from_preset");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("A new session from one of the presets");
  ImGui::SameLine();
  if (wb.button("Open")) {
    open_path_prompt_ = true;
    path_prompt_saves_ = false;
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Open a session file (Ctrl+O)");
  ImGui::SameLine();
  if (wb.button("Save", ImVec2(wb.px(0), 0), !wb.document().path().empty()))
    wb.save_from_ui(wb.document().path());
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Save to the session's file (Ctrl+S)");
  }
  ImGui::SameLine();
  if (wb.button("Save as")) {
    open_path_prompt_ = true;
    path_prompt_saves_ = true;
  }
  ImGui::SameLine(0, wb.px(18));
  if (wb.button("Undo", ImVec2(wb.px(0), 0), wb.document().can_undo())) wb.undo();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Undo %s (Ctrl+Z)", wb.document().undo_label().c_str());
  }
  ImGui::SameLine();
  if (wb.button("Redo", ImVec2(wb.px(0), 0), wb.document().can_redo())) wb.redo();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Redo %s (Ctrl+Shift+Z)", wb.document().redo_label().c_str());
  }
  ImGui::SameLine(0, wb.px(18));
  ImGui::AlignTextToFramePadding();
  ImGui::PushFont(wb.renderer().fonts().heading);
  ImGui::TextUnformatted(wb.document().path().empty()
                             ? "unsaved session"
                             : wb.document().path().filename().string().c_str());
  ImGui::PopFont();
  if (wb.modified()) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(0.85f, 0.45f, 0.05f, 1.0f), "● unsaved changes");
  }
  if (const std::string& status = wb.status(); !status.empty()) {
    ImGui::SameLine(0, wb.px(18));
    const bool failed = status.starts_with("could not");
    // As much as the toolbar has room for; all of it when hovered.
    const std::string shown = ui::fit_text(status, ImGui::GetContentRegionAvail().x);
    ImGui::TextColored(failed ? kBad : kMuted, "%s", shown.c_str());
    if (shown != status && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", status.c_str());
  }
  ImGui::EndGroup();
  ImGui::SetCursorPosY(ImGui::GetCursorStartPos().y + height);

  if (ImGui::BeginPopup("new_from_preset")) {
    ImGui::TextColored(kMuted, "New session from a preset:");
    std::error_code ec;
    std::vector<std::filesystem::path> presets;
    for (const auto& entry : std::filesystem::directory_iterator(wb.options().presets_dir, ec)) {
      if (entry.path().extension() == ".json") presets.push_back(entry.path());
    }
    std::sort(presets.begin(), presets.end());
    if (presets.empty())
      ImGui::TextColored(kBad, "no presets in %s", wb.options().presets_dir.c_str());
    for (const auto& preset : presets) {
      const std::string name = preset.filename().string();
      if (ImGui::Selectable(name.c_str())) wb.open_preset(preset);
      wb.name_item("preset:" + name);
    }
    if (ImGui::IsKeyPressed(keys::kEscape, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

// [SECTION] Left panel: run, model, controls, help

void FilesPanel::draw_popups(Workbench& wb) {
  if (open_path_prompt_) {
    ImGui::OpenPopup(path_prompt_saves_ ? "Save session as" : "Open session");
    path_buffer_ = wb.document().path().empty() ? std::string() : wb.document().path().string();
    open_path_prompt_ = false;
  }
  for (const bool saves : {false, true}) {
    const char* title = saves ? "Save session as" : "Open session";
    if (!ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) continue;
    ImGui::TextUnformatted(saves ? "Write the session (settings, knots, swarm, view) to:"
                                 : "Session file to open:");
    char buffer[1024];
    std::snprintf(buffer, sizeof(buffer), "%s", path_buffer_.c_str());
    ImGui::SetNextItemWidth(wb.px(520));
    if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
    // A framed box with a hint: an empty one on the popup's background was invisible.
    ImGui::PushStyleVar(ImGuiStyleVar_FrameBorderSize, 1.0f);
    const bool enter = ImGui::InputTextWithHint(
        "##path", saves ? "a file name such as sessions/mine.json" : "a session file (.json)",
        buffer, sizeof(buffer), ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::PopStyleVar();
    path_buffer_ = buffer;
    wb.name_item("path");
    if (!saves && !wb.recent_files().paths().empty()) {
      ImGui::TextColored(kMuted, "recent:");
      for (const std::string& recent : wb.recent_files().paths()) {
        if (ImGui::Selectable(recent.c_str())) path_buffer_ = recent;
      }
    }
    const bool ok = wb.button("OK", ImVec2(wb.px(100), 0)) || enter;
    ImGui::SameLine();
    if (wb.button("Cancel", ImVec2(wb.px(100), 0))) ImGui::CloseCurrentPopup();
    if (ok && !path_buffer_.empty()) {
      ImGui::CloseCurrentPopup();
      if (saves) {
        wb.save_as_from_prompt(path_buffer_);
      } else {
        wb.open_from_prompt(path_buffer_);
      }
    }
    if (ImGui::IsKeyPressed(keys::kEscape, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }

  if (open_replace_prompt_) {
    ImGui::OpenPopup("Replace file?");
    open_replace_prompt_ = false;
  }
  if (ImGui::BeginPopupModal("Replace file?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s already exists.", replace_path_.string().c_str());
    ImGui::TextUnformatted("Replace it with this session? What it holds now is lost.");
    if (wb.button("Replace", ImVec2(wb.px(110), 0))) {
      ImGui::CloseCurrentPopup();
      wb.save_from_ui(replace_path_);
    }
    ImGui::SameLine();
    if (wb.button("Cancel", ImVec2(wb.px(110), 0)) || ImGui::IsKeyPressed(keys::kEscape, false)) {
      ImGui::CloseCurrentPopup();
      wb.set_status("not saved: " + replace_path_.string() + " was kept");
    }
    ImGui::EndPopup();
  }

  if (open_unsaved_prompt_) {
    ImGui::OpenPopup("Unsaved changes");
    open_unsaved_prompt_ = false;
  }
  if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s has unsaved changes (edits or optimiser progress).",
                wb.document().path().empty() ? "This session"
                                             : wb.document().path().filename().string().c_str());
    ImGui::TextUnformatted(wb.quitting() ? "Save them before quitting?"
                                         : "Save them before they are replaced?");
    const bool can_save = !wb.document().path().empty();
    if (wb.button("Save", ImVec2(wb.px(110), 0), can_save) &&
        wb.save_from_ui(wb.document().path())) {
      ImGui::CloseCurrentPopup();
      wb.go_ahead();
    }
    ImGui::SameLine();
    if (wb.button("Discard", ImVec2(wb.px(110), 0))) {
      ImGui::CloseCurrentPopup();
      wb.go_ahead();
    }
    ImGui::SameLine();
    if (wb.button("Cancel", ImVec2(wb.px(110), 0))) {
      wb.cancel_pending();
      ImGui::CloseCurrentPopup();
    }
    if (ImGui::IsKeyPressed(keys::kEscape, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

}  // namespace felis::workbench
