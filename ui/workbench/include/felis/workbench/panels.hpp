// The workbench's panels, each a small struct drawn in its own file (src/panels/…), the way
// imgui_demo.cpp's example apps each own their state and Draw(): a panel draws from the workbench
// (its document, run and view) and sends every edit back through the workbench's methods, which
// apply the document's rules (document.hpp). A panel keeps only what belongs to its own widgets.
#pragma once

#include <imgui.h>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "felis/session/parameters.hpp"
#include "felis/workbench/view_settings.hpp"

namespace felis::workbench {

class Workbench;

// What the workbench exports (workbench_export.cpp), with the code `felis simulate --csv` and
// `felis render` use.
enum class ExportKind {
  kTrajectoryCsv,  // t, the nine states and the three torques per sample
  kDashboardPng,   // the dashboard as `felis render` draws it, at the window's size
  kViewPng,        // one view (the 3D view, or a figure) alone
  kAnimation,      // the motion: .gif, .mp4, or a folder of PNG frames
};

// Text fields for the settings and the knots (settings_panel.cpp): a value counts when its field
// is left after an edit, and a refused one is shown at its field without moving the layout.
class Fields {
 public:
  // A text field (widget `name`) showing `shown`, edited from `full`: returns what was typed when
  // the field was left after an edit (Enter, Tab, a click elsewhere), nothing on Escape.
  std::optional<std::string> edit(Workbench& wb, const char* label, const std::string& name,
                                  const std::string& shown, const std::string& full,
                                  ImGuiInputTextFlags flags);
  // One setting's widget: a checkbox, radio buttons or a text field.
  void parameter(Workbench& wb, const Parameter& parameter, const char* label);
  // The settings whose keys start with prefix (except those starting with one of skip), as rows.
  void rows(Workbench& wb, const std::string& prefix, const std::vector<std::string>& skip = {});
  // The field whose value the workbench's edit error refused ("" when none).
  void refused_at(std::string widget) { error_widget_ = std::move(widget); }

 private:
  // The edit error under the field that ends at field_max, over the rows below.
  static void draw_error(Workbench& wb, ImVec2 field_max);
  std::string error_widget_;
  std::pair<std::string, std::string> typed_;  // (widget, text) of the field being typed in
};

// The toolbar (New, Open, Save, Save as, Undo, Redo, the file's name and the status line) and the
// file dialogs: Open / Save as, "Replace file?", "Unsaved changes", "Recovered changes"
// (files_panel.cpp).
class FilesPanel {
 public:
  // What the path box is for.
  enum class Prompt { kOpen, kSaveAs, kExport, kReference };
  void draw_toolbar(Workbench& wb, float height);
  void draw_popups(Workbench& wb);
  void ask_path(bool saves) { ask(saves ? Prompt::kSaveAs : Prompt::kOpen); }
  void ask_reference() { ask(Prompt::kReference); }
  // The export box for one kind of export, starting from the suggested file name.
  void ask_export(ExportKind kind, std::filesystem::path suggestion) {
    export_kind_ = kind;
    export_suggestion_ = std::move(suggestion);
    ask(Prompt::kExport);
  }
  void ask_replace(std::filesystem::path path) {
    replace_path_ = std::move(path);
    open_replace_prompt_ = true;
  }
  void ask_unsaved() { open_unsaved_prompt_ = true; }
  // "Recovered changes": Restore, Discard or Later for the workbench's recovery_offer().
  void ask_recovery() { open_recovery_prompt_ = true; }

 private:
  void ask(Prompt prompt) {
    prompt_ = prompt;
    open_path_prompt_ = true;
  }
  void draw_path_prompt(Workbench& wb);
  void draw_recovery_prompt(Workbench& wb);
  // The folder listing under the path box: folders to go into, files to pick.
  void draw_browser(Workbench& wb);
  bool open_unsaved_prompt_ = false;
  bool open_path_prompt_ = false;
  bool open_replace_prompt_ = false;
  bool open_recovery_prompt_ = false;
  Prompt prompt_ = Prompt::kOpen;
  ExportKind export_kind_ = ExportKind::kTrajectoryCsv;
  std::filesystem::path export_suggestion_;
  std::filesystem::path replace_path_;  // what "Replace file?" asks about
  std::string path_buffer_;
  // The listed folder and its entries (folders first), read again when the folder changes.
  std::filesystem::path listed_;
  std::vector<std::pair<std::string, bool>> entries_;  // (name, is a folder)
  std::size_t unlisted_ = 0;                           // entries past the listing's cap
  // Open's list of the per-user recovery folder (the window's), read when the box opens.
  std::vector<std::filesystem::path> recovered_;
};

// The Run tab: the optimiser's buttons, its progress and statistics, its settings (run_panel.cpp).
struct RunPanel {
  static void draw(Workbench& wb, Fields& fields);
};

// The Model & problem tab: model and problem settings, x0 and x_f (settings_panel.cpp).
struct ModelPanel {
  static void draw(Workbench& wb, Fields& fields);
};

// The Controls tab (parametrisation, knot table) and the torque plot whose rings drag the knots
// (controls_panel.cpp).
struct ControlsPanel {
  static void draw_tab(Workbench& wb, Fields& fields);
  static void draw_plot(Workbench& wb, ImVec2 size);
};

// The 3D view and its player: play, scrub, loop, speed, camera presets (view_panel.cpp).
struct ViewPanel {
  static void draw(Workbench& wb, ImVec2 size);
};

// J, the verdict and the terminal state; the three figures and the convergence plot
// (results_panel.cpp).
struct ResultsPanel {
  static void draw_summary(Workbench& wb);
  [[nodiscard]] static float width_needed(Workbench& wb);          // for the terminal table
  static void draw_figure(Workbench& wb, int which, ImVec2 size);  // 0 angles, 1 Euler, 2 rates
  static void draw_convergence(Workbench& wb, ImVec2 size);
};

// First steps, shortcuts and the backend (help_panel.cpp).
struct HelpPanel {
  static void draw(Workbench& wb);
};

}  // namespace felis::workbench
