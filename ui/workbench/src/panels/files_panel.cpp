// The toolbar (New, Open, Save, Save as, Undo, Redo, the file's name, the status line) and the
// file dialogs: Open / Save as, "Replace file?", "Unsaved changes" and "Recovered changes".
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <iterator>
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
    ask_path(false);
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
    ask_path(true);
  }
  ImGui::SameLine();
  if (wb.button("Export ▾")) ImGui::OpenPopup("export_menu");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Write the trajectory, a picture or the animation");
  if (ImGui::BeginPopup("export_menu")) {
    const struct {
      const char* label;
      ExportKind kind;
      ui::View view;
    } items[] = {
        {"Trajectory and torques (CSV)…", ExportKind::kTrajectoryCsv, ui::View::kDashboard},
        {"Dashboard picture (PNG)…", ExportKind::kDashboardPng, ui::View::kDashboard},
        {"3D view picture (PNG)…", ExportKind::kViewPng, ui::View::kRobot},
        {"Animation (GIF, MP4 or PNG frames)…", ExportKind::kAnimation, ui::View::kDashboard}};
    for (const auto& item : items) {
      if (ImGui::Selectable(item.label)) {
        wb.set_export_view(item.view);
        ask_export(item.kind, wb.export_suggestion(item.kind, item.view));
      }
      wb.name_item(std::string("export:") + item.label);
    }
    ImGui::EndPopup();
  }
  ImGui::SameLine();
  if (wb.button("Compare ▾")) ImGui::OpenPopup("compare_menu");
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("Draw another result beside this one: ghost curves, a faded robot, ΔJ");
  }
  if (ImGui::BeginPopup("compare_menu")) {
    if (ImGui::Selectable("Pin the result shown now")) wb.pin_reference();
    wb.name_item("compare:pin");
    if (ImGui::Selectable("Load a session as the reference…")) ask_reference();
    wb.name_item("compare:load");
    if (wb.reference() != nullptr) {
      if (ImGui::Selectable(("Clear the reference (" + wb.reference_name() + ")").c_str())) {
        wb.clear_reference();
      }
      wb.name_item("compare:clear");
    }
    ImGui::EndPopup();
  }
  ImGui::SameLine();
  if (wb.button("View ▾")) ImGui::OpenPopup("view_menu");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Angles, UI scale, camera, layout");
  if (ImGui::BeginPopup("view_menu")) {
    ViewSettings& view = wb.view();
    if (ImGui::MenuItem("Angles in radians", nullptr, view.angle_unit == ui::AngleUnit::kRadians)) {
      view.angle_unit = ui::AngleUnit::kRadians;
    }
    wb.name_item("view:radians");
    if (ImGui::MenuItem("Angles in degrees", nullptr, view.angle_unit == ui::AngleUnit::kDegrees)) {
      view.angle_unit = ui::AngleUnit::kDegrees;
    }
    wb.name_item("view:degrees");
    ImGui::Separator();
    if (ImGui::MenuItem("Larger", "Ctrl+=")) wb.set_scale(step_scale(view.scale, +1));
    if (ImGui::MenuItem("Smaller", "Ctrl+-")) wb.set_scale(step_scale(view.scale, -1));
    if (ImGui::MenuItem("Actual size", "Ctrl+0")) wb.set_scale(1.0);
    ImGui::Separator();
    ImGui::MenuItem("Follow the robot (the view turns with it)", nullptr, &view.follow);
    wb.name_item("view:follow");
    if (ImGui::MenuItem("Reset the camera")) view.camera = ui::Camera{};
    if (ImGui::MenuItem("Reset the panels' sizes")) view.layout = ViewSettings::Layout{};
    if (ImGui::MenuItem("Screenshot of the 3D view…")) {
      wb.set_export_view(ui::View::kRobot);
      ask_export(ExportKind::kViewPng,
                 wb.export_suggestion(ExportKind::kViewPng, ui::View::kRobot));
    }
    ImGui::EndPopup();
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
  // The file's name, the unsaved marker and the status share what is left of the row: the name
  // first (shortened if it must be), the marker as "●" alone when its words do not fit, the status
  // in the rest (in full when hovered), or not at all in a sliver.
  const std::string file = wb.document().path().empty() ? std::string("unsaved session")
                                                        : wb.document().path().filename().string();
  const char* marker = "● unsaved changes";
  const float spacing = ImGui::GetStyle().ItemSpacing.x;
  const float marker_w = wb.modified() ? ImGui::CalcTextSize(marker).x + spacing : 0.0f;
  ImGui::PushFont(wb.renderer().fonts().heading);
  const float name_room =
      ImGui::GetContentRegionAvail().x - std::min(marker_w, ImGui::CalcTextSize("●").x + spacing);
  const std::string name = ui::fit_text(file, name_room);
  ImGui::TextUnformatted(name.c_str());
  ImGui::PopFont();
  if (name != file && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", file.c_str());
  if (wb.modified()) {
    ImGui::SameLine();
    const bool words = ImGui::GetContentRegionAvail().x >= marker_w;
    ImGui::TextColored(ImVec4(0.85f, 0.45f, 0.05f, 1.0f), "%s", words ? marker : "●");
    if (!words && ImGui::IsItemHovered()) ImGui::SetTooltip("unsaved changes");
  }
  if (const std::string& status = wb.status(); !status.empty()) {
    ImGui::SameLine(0, wb.px(18));
    if (const float room = ImGui::GetContentRegionAvail().x; room >= wb.px(60)) {
      const bool failed = status.starts_with("could not");
      const std::string shown = ui::fit_text(status, room);
      ImGui::TextColored(failed ? kBad : kMuted, "%s", shown.c_str());
      if (shown != status && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", status.c_str());
    }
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
      const std::string preset_name = preset.filename().string();
      if (ImGui::Selectable(preset_name.c_str())) wb.open_preset(preset);
      wb.name_item("preset:" + preset_name);
    }
    if (ImGui::IsKeyPressed(keys::kEscape, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

void FilesPanel::draw_popups(Workbench& wb) {
  draw_path_prompt(wb);
  draw_recovery_prompt(wb);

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

void FilesPanel::draw_recovery_prompt(Workbench& wb) {
  if (open_recovery_prompt_) {
    ImGui::OpenPopup("Recovered changes");
    open_recovery_prompt_ = false;
  }
  if (!ImGui::BeginPopupModal("Recovered changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    return;
  }
  const Recovery* offer = wb.recovery_offer();
  if (offer == nullptr) {
    ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
    return;
  }
  const float width = wb.px(560);
  const bool unsaved = offer->header.of.empty();
  const std::string name = unsaved ? std::string("a session that had no file yet")
                                   : offer->header.of.filename().string();
  const std::string when = local_time_text(offer->header.saved_ms / 1000);
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + width);
  ImGui::Text("Unsaved changes from %s were recovered for %s.", when.c_str(), name.c_str());
  ImGui::TextColored(kMuted, "Felis stopped before they were saved. They are kept in:");
  const std::string file = ui::fit_text(offer->file.string(), width);
  ImGui::TextColored(kMuted, "%s", file.c_str());
  if (file != offer->file.string() && ImGui::IsItemHovered()) {
    ImGui::SetTooltip("%s", offer->file.c_str());
  }
  if (!offer->stale.empty()) ImGui::TextColored(kBad, "%s", offer->stale.c_str());
  ImGui::Spacing();
  const std::string where =
      unsaved ? std::string("Save as gives them a file") : "Save writes them to " + name;
  ImGui::Text(
      "Restore shows them as unsaved changes (%s). Discard deletes the recovery file. Later keeps "
      "it for the next time.",
      where.c_str());
  if (wb.recovery_offers() > 1) {
    ImGui::TextColored(kMuted, "The newest of %zu recovery files: the next is offered after it.",
                       wb.recovery_offers());
  }
  ImGui::PopTextWrapPos();
  ImGui::Spacing();
  if (wb.button("Restore", ImVec2(wb.px(110), 0))) {
    ImGui::CloseCurrentPopup();
    wb.restore_recovery();
  }
  ImGui::SameLine();
  if (wb.button("Discard", ImVec2(wb.px(110), 0))) {
    ImGui::CloseCurrentPopup();
    wb.discard_recovery();  // the next one, if any, asks in the next frame
  }
  ImGui::SameLine();
  if (wb.button("Later", ImVec2(wb.px(110), 0)) || ImGui::IsKeyPressed(keys::kEscape, false)) {
    ImGui::CloseCurrentPopup();
    wb.recover_later();
  }
  ImGui::EndPopup();
}

void FilesPanel::draw_path_prompt(Workbench& wb) {
  // Each prompt's title, what it asks, and the hint in its empty box: one row per Prompt.
  struct PromptText {
    const char* title;
    const char* what;
    const char* hint;
  };
  static constexpr PromptText kTexts[] = {
      {"Open session",
       "Session file to open (JSON, or a PNG Felis wrote):", "a session file (.json or .png)"},
      {"Save session as", "Write the session (settings, knots, swarm, view) to:",
       "a file name such as sessions/mine.json"},
      {"Export", "Write the export to:", "a file name"},
      {"Reference session",
       "Session to compare with (JSON, or a PNG Felis wrote):", "a session file (.json or .png)"}};
  static_assert(std::size(kTexts) == static_cast<std::size_t>(Prompt::kReference) + 1);
  const PromptText& text = kTexts[static_cast<std::size_t>(prompt_)];
  const char* title = text.title;
  if (open_path_prompt_) {
    ImGui::OpenPopup(title);
    if (prompt_ == Prompt::kReference) {
      path_buffer_.clear();
    } else if (prompt_ == Prompt::kExport) {
      path_buffer_ = export_suggestion_.string();
    } else {
      path_buffer_ = wb.document().path().empty() ? std::string() : wb.document().path().string();
    }
    // The window's per-user recovery folder (felis serve's is its root, which the list shows).
    recovered_.clear();
    if (prompt_ == Prompt::kOpen && wb.options().window) {
      recovered_ = recovery_files_in(wb.options().recovery.folder);
    }
    open_path_prompt_ = false;
  }
  if (!ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::TextUnformatted(text.what);
  char buffer[1024];
  std::snprintf(buffer, sizeof(buffer), "%s", path_buffer_.c_str());
  ImGui::SetNextItemWidth(wb.px(520));
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  // A framed box with a hint: an empty one on the popup's background was invisible.
  ImGui::PushStyleVar(ImGuiStyleVar_FrameBorderSize, 1.0f);
  const bool enter = ImGui::InputTextWithHint("##path", text.hint, buffer, sizeof(buffer),
                                              ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::PopStyleVar();
  path_buffer_ = buffer;
  wb.name_item("path");
  // Where a relative path goes, resolved.
  std::error_code ec;
  const std::filesystem::path resolved =
      path_buffer_.empty() ? std::filesystem::current_path(ec)
                           : std::filesystem::absolute(path_buffer_, ec).lexically_normal();
  const std::string resolved_text = ui::fit_text("→ " + resolved.string(), wb.px(520));
  ImGui::TextColored(kMuted, "%s", resolved_text.c_str());
  draw_browser(wb);
  if (prompt_ == Prompt::kOpen && !wb.recent_files().paths().empty()) {
    ImGui::TextColored(kMuted, "recent:");
    for (const std::string& recent : wb.recent_files().paths()) {
      if (ImGui::Selectable(ui::fit_text(recent, wb.px(520)).c_str())) path_buffer_ = recent;
    }
  }
  if (prompt_ == Prompt::kOpen && !recovered_.empty()) {
    // The newest few; opening one restores it (recovery.hpp).
    constexpr std::size_t kShown = 3;
    ImGui::TextColored(kMuted, "recovered unsaved work (opening one restores it):");
    for (std::size_t k = 0; k < std::min(kShown, recovered_.size()); ++k) {
      const std::string name = recovered_[k].filename().string();
      if (ImGui::Selectable(ui::fit_text(name, wb.px(520)).c_str())) {
        path_buffer_ = recovered_[k].string();
      }
      wb.name_item("recovered:" + name);
    }
    if (recovered_.size() > kShown) {
      const std::string more = ui::fit_text("… and " + std::to_string(recovered_.size() - kShown) +
                                                " more in " + wb.options().recovery.folder.string(),
                                            wb.px(520));
      ImGui::TextColored(kMuted, "%s", more.c_str());
    }
  }
  const bool ok = wb.button("OK", ImVec2(wb.px(100), 0)) || enter;
  ImGui::SameLine();
  if (wb.button("Cancel", ImVec2(wb.px(100), 0))) ImGui::CloseCurrentPopup();
  if (ok && !path_buffer_.empty()) {
    ImGui::CloseCurrentPopup();
    switch (prompt_) {
      case Prompt::kOpen:
        wb.open_from_prompt(path_buffer_);
        break;
      case Prompt::kSaveAs:
        wb.save_as_from_prompt(path_buffer_);
        break;
      case Prompt::kExport:
        wb.request_export(export_kind_, path_buffer_);
        break;
      case Prompt::kReference:
        wb.reference_from_prompt(path_buffer_);
        break;
    }
  }
  if (ImGui::IsKeyPressed(keys::kEscape, false)) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

void FilesPanel::draw_browser(Workbench& wb) {
  // The folder the typed path is in (or the path itself when it is a folder).
  std::error_code ec;
  std::filesystem::path folder =
      path_buffer_.empty() ? std::filesystem::current_path(ec)
                           : std::filesystem::absolute(path_buffer_, ec).lexically_normal();
  if (!std::filesystem::is_directory(folder, ec)) folder = folder.parent_path();
  if (folder != listed_) {
    // Read once per folder, and at most kMaxEntries of it (a huge folder stays responsive).
    constexpr std::size_t kMaxEntries = 2000;
    listed_ = folder;
    entries_.clear();
    unlisted_ = 0;
    for (auto it = std::filesystem::directory_iterator(folder, ec);
         !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.empty() || name[0] == '.') continue;
      const bool is_folder = it->is_directory(ec);
      const std::string ext = it->path().extension().string();
      // Open lists what opens (sessions, pictures that carry one); the others list everything.
      const bool opens = prompt_ == Prompt::kOpen || prompt_ == Prompt::kReference;
      if (!is_folder && opens && ext != ".json" && ext != ".png") continue;
      if (entries_.size() >= kMaxEntries) {
        ++unlisted_;
        continue;
      }
      entries_.emplace_back(name, is_folder);
    }
    std::sort(entries_.begin(), entries_.end(), [](const auto& a, const auto& b) {
      return a.second != b.second ? a.second : a.first < b.first;
    });
  }
  ImGui::BeginChild("browser", ImVec2(wb.px(520), wb.px(160)), true);
  if (ImGui::Selectable("..  (up)")) path_buffer_ = (folder.parent_path() / "").string();
  for (const auto& [name, is_folder] : entries_) {
    const std::string label = is_folder ? name + "/" : name;
    if (ImGui::Selectable(label.c_str())) {
      path_buffer_ = is_folder ? (folder / name / "").string() : (folder / name).string();
    }
  }
  if (unlisted_ > 0) ImGui::TextColored(kMuted, "… and %zu more", unlisted_);
  if (entries_.empty() && unlisted_ == 0) ImGui::TextColored(kMuted, "(nothing to list here)");
  ImGui::EndChild();
  wb.name_item("browser");
}

}  // namespace felis::workbench
