// The interactive workbench: one document being edited (document.hpp: the session, its undo history
// and file), the optimiser running in the background, and the tiled panels that show and edit
// everything (panels.hpp: each panel in its own file draws from the workbench and sends its edits
// through it). Every edit re-simulates at once. Each widget a script may use records its screen
// rectangle by name, so the script player drives the same widgets a person uses, through ImGui's
// input.
#pragma once

#include <imgui.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "felis/session/parameters.hpp"
#include "felis/session/session.hpp"
#include "felis/ui/dashboard.hpp"
#include "felis/ui/view_model.hpp"
#include "felis/workbench/document.hpp"
#include "felis/workbench/history.hpp"
#include "felis/workbench/out_dir.hpp"
#include "felis/workbench/panels.hpp"
#include "felis/workbench/recovery.hpp"
#include "felis/workbench/runner.hpp"
#include "felis/workbench/script_format.hpp"

namespace felis::ui {
class Renderer;
}

namespace felis::workbench {

struct WorkbenchOptions {
  std::filesystem::path presets_dir;  // the sessions/ presets offered by "New"
  std::filesystem::path recent_file;  // where recent files are remembered ("" keeps none)
  bool window = false;                // a real window: quitting asks about unsaved changes
  RecoveryOptions recovery;           // autosave and recovery (recovery.hpp): off unless enabled
};

class Workbench {
 public:
  Workbench(ui::Renderer& renderer, WorkbenchOptions options);
  ~Workbench();
  Workbench(const Workbench&) = delete;
  Workbench& operator=(const Workbench&) = delete;

  // Shows a session: its settings and knots, its swarm and history (Continue goes on from it),
  // its camera and view. path may be empty (a new, unsaved session).
  void open(Session session, std::filesystem::path path);
  // Writes the session with its run and view settings; throws SessionError.
  void save_as(const std::filesystem::path& path);
  void save();  // to the current path (throws when there is none)

  // Headless scripts: from now on every file the workbench writes (sessions, the recent list)
  // must stay inside out; a write that would leave is refused. A session whose file is outside
  // (the one given on the command line, or opened later) has out/<its file name> as its file, so
  // Save writes there and Save as starts from there.
  void confine_writes(OutDir out);
  // `felis serve --root`: writes confined as by confine_writes, and reads too: Open and Compare's
  // "Load a session…" refuse a file that resolves outside the folder.
  void confine_files(OutDir root);
  // While confined: the files written since the last call, oldest first.
  [[nodiscard]] std::vector<std::filesystem::path> take_written();
  // While confined: why the last save made through the widgets (buttons, keys, the Save as box)
  // or the last recent-list write failed or was refused since the last call; "" when none.
  [[nodiscard]] std::string take_write_error();

  // Draws one frame (ImGui frame, panels, render), with the input the renderer's queue holds for
  // it (felis/ui/input.hpp: a window, a page, a script or a test pushes there). Pixels can be read
  // from the renderer until end_frame().
  void frame();
  void end_frame();
  // [SECTION] Autosave and recovery (recovery.hpp, recovery.cpp)
  // The timed file work, called by every frame at its end with options().recovery.clock, and by
  // a loop that rests between frames when next_deadline() comes: looks for the recoveries of a
  // session just opened (then offers them), writes the recovery file when changes have waited
  // kAutosaveInterval or a run has ended, removes it when nothing is unsaved any more.
  void tick(std::chrono::steady_clock::time_point now);
  // When tick() wants to be called next: nullopt when nothing waits (nothing unsaved that the
  // recovery file lacks); a time already past when it is due now.
  [[nodiscard]] std::optional<std::chrono::steady_clock::time_point> next_deadline() const;
  // Writes the recovery file now if unsaved changes are not in it yet (`felis serve` stopping)
  // and returns it; "" when nothing is unsaved. Throws SessionError when it cannot be written.
  std::filesystem::path autosave_now();
  // The recovery file this document writes ("" while none is written).
  [[nodiscard]] const std::filesystem::path& recovery_file() const { return autosave_.slot; }
  // The recovery offered now (the "Recovered changes" prompt), nullptr when none; how many wait.
  [[nodiscard]] const Recovery* recovery_offer() const {
    return autosave_.offers.empty() ? nullptr : &autosave_.offers.front();
  }
  [[nodiscard]] std::size_t recovery_offers() const { return autosave_.offers.size(); }
  // The prompt's answers. Restore shows the recovered session as unsaved changes to its file
  // (Save writes it there); Discard deletes the recovery file (the next one is offered); Later
  // keeps them all, offered again when the session is next opened.
  void restore_recovery();
  void discard_recovery();
  void recover_later();

  // While a run goes on, the next frame shows the optimiser's latest snapshot even if the last one
  // was taken up less than kLiveInterval ago (a script's wait is over: what it waited for shows).
  void take_up_run_now() { sync_now_ = true; }

  // [SECTION] When to draw: the window and `felis serve` draw a frame only when one may show
  // something new, and otherwise rest.
  // How long from `now` until the next frame is due: zero for input waiting in the queue (drawn
  // at once), a window exposed or resized, or asked to close; up to kFrameInterval after the last
  // frame while a key or button is held, the animation plays or the picture is still settling (the
  // last frame differed from the one before it, or took input: ImGui may need a frame more, e.g. a
  // popup appears a frame after it opened); a running optimisation's next progress (kLiveInterval
  // after the last) or the next autosave (next_deadline); nullopt when nothing changes until
  // input arrives.
  [[nodiscard]] std::optional<std::chrono::steady_clock::duration> frame_due_in(
      std::chrono::steady_clock::time_point now) const;
  // The next frames settle the picture (for changes made between frames: a file opened, an
  // upload).
  void request_frames() { settle_ = kSettleFrames; }
  static constexpr std::chrono::steady_clock::duration kFrameInterval =
      std::chrono::microseconds(16667);  // 60 frames a second at most, but for input

  // The edited session (controls follow the optimiser's best while it runs), without its run.
  [[nodiscard]] const Session& session() const { return document_.session(); }
  // What saving writes: the session, its run (swarm, history) and the view settings.
  [[nodiscard]] Session session_with_run() const;
  [[nodiscard]] const std::filesystem::path& path() const { return document_.path(); }
  [[nodiscard]] bool modified() const;
  [[nodiscard]] const ui::ViewModel& view_model() const { return *view_; }
  [[nodiscard]] const ViewSettings& view_settings() const { return view_settings_; }
  [[nodiscard]] OptimiserRunner& runner() { return *runner_; }
  // The states for undo and redo, the file and the saved marker (rules in document.hpp).
  [[nodiscard]] const Document& document() const { return document_; }
  [[nodiscard]] const RecentFiles& recent_files() const { return recent_; }
  [[nodiscard]] const WidgetRegistry& widgets() const { return widgets_; }
  // The last edit that was refused, and why ("" when the last edit was accepted).
  [[nodiscard]] const std::string& edit_error() const { return edit_error_; }
  // The tab that holds a widget ("param:optimizer.pso.inertia" → kRun), nullopt when always shown.
  [[nodiscard]] static std::optional<Tab> tab_of(const std::string& widget);
  // The labels of the optimiser's buttons (on the Run tab).
  [[nodiscard]] static const std::vector<const char*>& run_buttons();
  // Screen y of a torque value on the torque plot as last drawn (nullopt before it was drawn).
  [[nodiscard]] std::optional<float> torque_plot_y(double value) const;
  // A dragged knot moves in steps of this size [N·m]: 1, 2 or 5 × 10^k, at least one pixel.
  [[nodiscard]] double torque_drag_step() const;
  // The frame counter (frames drawn since construction).
  [[nodiscard]] std::uint64_t frames() const { return frames_; }

  // Edits, as the widgets make them. Each is validated, recorded for undo and re-simulated; a
  // refused edit leaves the session unchanged and returns false (edit_error() says why).
  bool set_parameter(const Parameter& parameter, const ParameterValue& value);
  bool set_knot(int input, int knot, double value);  // input 0..2, knot 0..N (spline)
  bool set_coefficient(int input, int index, double value);
  // A knot dragged on the torque plot: the drag's start ends a run in progress (its next update
  // would overwrite the knot), its moves change the live session only, its end makes one state
  // (none when the knot is back where it was).
  void begin_knot_drag(int input, int knot);
  void drag_knot_to(double value);
  void end_knot_drag();
  [[nodiscard]] const std::optional<std::pair<int, int>>& dragged_knot() const {
    return dragging_knot_;
  }
  // Undo and redo restore a state's session and its run (the runner loads it); during a run they
  // first end it, recording its outcome (document.hpp).
  void undo();
  void redo();

  // Writes an export now (between frames: pictures are rendered at the window's size): the
  // trajectory CSV, the dashboard or one view as PNG (carrying the session, as every PNG Felis
  // writes), or the animation. Through the safe writer, never over the session's file, inside
  // the script's --out while confined. Throws SessionError naming the path.
  void export_to(ExportKind kind, const std::filesystem::path& path,
                 ui::View view = ui::View::kDashboard);
  // What export_to writes for the trajectory CSV or a PNG, as bytes (a download of `felis serve`).
  // Throws SessionError for the animation, which is a file or a folder of frames.
  [[nodiscard]] std::string export_bytes(ExportKind kind, ui::View view = ui::View::kDashboard);

  // Compare: a result drawn beside this one (ghost curves, a faded robot, the differences). Pin
  // takes the result shown now; a session file (JSON or a PNG carrying one) is simulated as it
  // is. load_reference throws SessionError.
  void pin_reference();
  void load_reference(const std::filesystem::path& path);
  void clear_reference();
  [[nodiscard]] const ui::ViewModel* reference() const { return reference_.get(); }
  [[nodiscard]] const std::string& reference_name() const { return reference_name_; }

  // Window close: true when the application may quit now; otherwise a prompt about unsaved
  // changes is open and the answer decides.
  bool request_quit();
  [[nodiscard]] bool quit_confirmed() const { return quit_confirmed_; }

  // [SECTION] For the panels (panels.hpp): what they draw from, and what they ask for.
  [[nodiscard]] ui::Renderer& renderer() { return renderer_; }
  // A size in pixels at the UI scale (sizes are written for scale 1).
  [[nodiscard]] float px(float size) const;
  // The UI scale asked for (Ctrl+=, Ctrl+-, Ctrl+0, --scale): one of kUiScales, kept in the
  // session's ui block; a window too small for it shows the largest that fits and says so.
  void set_scale(double scale);
  [[nodiscard]] const WorkbenchOptions& options() const { return options_; }
  [[nodiscard]] const RunSnapshot& run() const { return *snapshot_; }
  // The view settings as the player, the camera and the plots' time cursors change them.
  [[nodiscard]] ViewSettings& view() { return view_settings_; }
  [[nodiscard]] ui::DashboardState& dashboard() { return dashboard_; }
  [[nodiscard]] ui::PlotState& torque_plot() { return torque_plot_; }
  // The view model made again now when an edit made it stale (the torque panel draws after a drag).
  const ui::ViewModel& fresh_view_model();
  [[nodiscard]] bool view_stale() const { return view_dirty_; }
  // The time cursor set from a plot: shown, and playback pauses.
  void show_time(double time);
  // Names the last item ImGui drew (or a rectangle) for scripts and tests.
  void name_item(const std::string& name) { widgets_.add_last_item(name); }
  void name_rect(const std::string& name, ImVec2 min, ImVec2 max) { widgets_.add(name, min, max); }
  // An ImGui button named by its label, disabled (and never pressed) unless enabled.
  bool button(const char* label, ImVec2 size = ImVec2(0, 0), bool enabled = true);
  void send(RunCommandKind kind, int iterations = 0);
  // An edit refused before it reached the session (text that is not a number).
  void refuse_edit(std::string why) { edit_error_ = std::move(why); }
  void set_status(std::string status) { status_ = std::move(status); }
  [[nodiscard]] const std::string& status() const { return status_; }
  // Open and Save as ask for a path (the files panel's box).
  void ask_path(bool saves) { files_.ask_path(saves); }
  void ask_export(ExportKind kind, std::filesystem::path suggestion) {
    files_.ask_export(kind, std::move(suggestion));
  }
  // New from a preset, Open: asks about unsaved changes first.
  void open_preset(const std::filesystem::path& preset) { start_pending(Pending::kNew, preset); }
  void open_from_prompt(const std::filesystem::path& path) { start_pending(Pending::kOpen, path); }
  // The Save as box's OK: a different file that exists asks first ("Replace file?").
  void save_as_from_prompt(const std::filesystem::path& path);
  // save_as for the widgets: a failure goes to the status line (and to take_write_error()).
  bool save_from_ui(const std::filesystem::path& path);
  // The unsaved-changes prompt's answers: what was asked for goes ahead, or nothing happens.
  void go_ahead() { finish_pending(); }
  void cancel_pending() { pending_ = Pending::kNone; }
  [[nodiscard]] bool quitting() const { return pending_ == Pending::kQuit; }
  // The export menu: the view a picture shows, a file name to start from ("paper-trajectory.csv"
  // beside the session, or inside --out), and the export done before the next frame (its result
  // goes to the status line).
  void set_export_view(ui::View view) { export_view_ = view; }
  [[nodiscard]] std::filesystem::path export_suggestion(ExportKind kind, ui::View view) const;
  // Compare's "Load a session…" box: loads it as the reference, a failure to the status line.
  void reference_from_prompt(const std::filesystem::path& path);
  void request_export(ExportKind kind, std::filesystem::path path) {
    pending_export_ = std::make_pair(kind, std::move(path));
  }

 private:
  enum class Pending { kNone, kOpen, kNew, kQuit };
  void commit(const Session& edited, const std::string& what);
  // A checked knot or coefficient value: a run in progress ends first, then it is an edit.
  void commit_coefficient(int input, int index, double value, std::string what);
  // The runner's run now, as a document state holds it.
  [[nodiscard]] RunRecord current_run() const;
  // Ends a run in progress and records its outcome as a state (before undo, redo, a knot edit).
  void end_run();
  // A knot edit (typed or dragged) while the optimiser runs: the run ends first and says so; its
  // next update would otherwise overwrite the edit.
  void stop_run_for_knot_edit();
  // Puts a run (a kLoad command) into the runner and waits for it, keeping the knots shown.
  void load_run(RunCommand load);
  // Shows a state: its session, and its run loaded into the runner when it is not the one there.
  void show_state(const DocumentState& state);
  void sync_with_runner();
  void rebuild_view();
  void handle_shortcuts();
  void advance_playback();
  void draw_left_panel(ImVec2 size);
  void draw_right_panels(ImVec2 origin, ImVec2 size, float gap);
  // The five plots of the right side: their state, the view a picture of one shows, and how it
  // is drawn into an area (for maximising and for saving a plot's picture).
  struct PlotPanel {
    ui::PlotState* state;
    ui::View view;
    std::function<void(ImVec2)> draw;
  };
  std::vector<PlotPanel> plot_panels();
  // The maximised plot over the whole right side, when one is (false: none).
  bool draw_maximised_plot(ImVec2 origin, ImVec2 size);
  // A plot's "Save PNG…": the export box for its view.
  void take_plot_requests();
  ui::PlotState* maximised_ = nullptr;
  // A splitter (widget `id`) at pos in the window: dragging it moves fraction by the mouse's
  // motion over extent, within [low, high]; true when it moved.
  bool splitter(const char* id, ImVec2 pos, ImVec2 size, bool vertical, double& fraction,
                float extent, double low, double high);
  void open_path(const std::filesystem::path& path);
  // Puts path first in the recent list and writes the list (inside out_ while confined).
  void remember(const std::filesystem::path& path);
  // The file a session read from path is saved to (path itself unless confined elsewhere).
  [[nodiscard]] std::filesystem::path file_for(const std::filesystem::path& path) const;
  void start_pending(Pending pending, std::filesystem::path path);
  void finish_pending();
  // Autosave (recovery.cpp): what the recovery file would need to hold now, writing it, removing
  // it (saved or discarded), the look for a session's recoveries, and a recovery file opened.
  [[nodiscard]] AutosaveState::Key autosave_key() const;
  [[nodiscard]] bool run_ended_since_tick() const;
  // Writes the recovery file; what failed ("" when it was written).
  std::string write_recovery(const AutosaveState::Key& key);
  [[nodiscard]] std::filesystem::path new_recovery_file(const Session& session) const;
  void drop_recovery_file();
  void look_for_recoveries();
  // open()'s part, before the document is reset: a session read from a recovery file shows as
  // unsaved changes to the session it recovers (returned: its file, "" for an unsaved one); any
  // other schedules the look for its recoveries (nullopt).
  std::optional<std::filesystem::path> opened_for_recovery(Session& session,
                                                           const std::filesystem::path& path);
  AutosaveState autosave_;

  ui::Renderer& renderer_;
  WorkbenchOptions options_;
  Document document_;
  RecentFiles recent_;
  std::unique_ptr<OptimiserRunner> runner_;
  std::shared_ptr<const RunSnapshot> snapshot_;
  // A running optimisation's best is shown ten times a second (sync_with_runner).
  static constexpr std::chrono::milliseconds kLiveInterval{100};
  std::chrono::steady_clock::time_point last_sync_{};
  bool sync_now_ = false;  // take_up_run_now()
  std::uint64_t applied_best_revision_ = 0;
  std::uint64_t ignore_best_until_ = 0;  // snapshots up to this command count keep the knots
  bool was_running_ = false;
  std::vector<double> loaded_history_;  // a loaded result's history when it holds no swarm

  std::unique_ptr<ui::ViewModel> view_;
  bool view_dirty_ = true;
  std::uint64_t view_revision_ = 0;  // rebuilt views so far (the 3D view's texture changes)
  // Frames still to draw after the picture changed or input was taken (frame_due_in).
  static constexpr int kSettleFrames = 2;
  int settle_ = kSettleFrames;
  std::uint64_t last_picture_ = 0;  // what the last frame drew (Renderer::drawn_hash and more)
  std::chrono::steady_clock::time_point last_frame_at_{};
  void note_picture();
  ViewSettings view_settings_;
  ui::DashboardState dashboard_;
  ui::PlotState torque_plot_;
  std::optional<std::pair<int, int>> dragging_knot_;  // (input, knot)
  Session drag_start_;
  bool select_tab_ = true;  // apply view_settings_.tab to the tab bar on the next frame

  // The panels' own state (panels.hpp).
  Fields fields_;
  FilesPanel files_;

  WidgetRegistry widgets_;
  std::string edit_error_;
  std::string status_;           // the last file operation's result
  OutDir out_;                   // confine_writes()
  bool reads_confined_ = false;  // confine_files()
  // Throws SessionError when reads are confined and path resolves outside (Open, Compare).
  void check_read(const std::filesystem::path& path) const;
  std::vector<std::filesystem::path> written_;
  std::string write_error_;
  std::uint64_t frames_ = 0;

  std::shared_ptr<const ui::ViewModel> reference_;
  std::string reference_name_;
  ui::View export_view_ = ui::View::kDashboard;
  std::optional<std::pair<ExportKind, std::filesystem::path>> pending_export_;
  void run_pending_export();

  Pending pending_ = Pending::kNone;
  std::filesystem::path pending_path_;
  bool quit_confirmed_ = false;
};

}  // namespace felis::workbench
