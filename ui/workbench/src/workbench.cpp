// The workbench: construction and opening a session, what saving writes, the frame and its
// layout (the panels themselves are in panels/), keyboard shortcuts and playback. Files are in
// workbench_files.cpp, edits, undo and the runner in workbench_edits.cpp.
#include "felis/workbench/workbench.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "felis/polish_session.hpp"
#include "felis/ui/renderer.hpp"

namespace felis::workbench {

Workbench::Workbench(ui::Renderer& renderer, WorkbenchOptions options)
    : renderer_(renderer),
      options_(std::move(options)),
      recent_(options_.recent_file),
      runner_(std::make_unique<OptimiserRunner>(document_.session())),
      snapshot_(runner_->snapshot()) {
  // The workbench's grey is the cleared frame itself, not a full-screen window background drawn
  // over it: on llvmpipe that blend of every pixel is a tenth of a frame.
  renderer_.set_background({238.0f / 255.0f, 240.0f / 255.0f, 244.0f / 255.0f});
  if (!recent_.warning().empty()) status_ = recent_.warning();
  rebuild_view();
}

Workbench::~Workbench() = default;

void Workbench::open(Session session, std::filesystem::path path) {
  RunCommand load;
  load.kind = RunCommandKind::kLoad;
  if (session.result) {
    load.state = method_state(session);  // the swarm and the polish, to continue exactly
    load.seconds = session.result->seconds;
  }
  std::optional<RunResult> result = std::move(session.result);
  session.result.reset();
  view_settings_ = view_settings_from_json(session.ui);
  select_tab_ = true;
  loaded_history_ = result ? result->history : std::vector<double>{};
  runner_->update_session(session);
  load_run(std::move(load));  // the knots shown are what the file says
  document_.reset(session, current_run(), file_for(path));
  // A file opened by any way (the command line too) is offered again by Open's recent list; a
  // script keeps a list only once its writes are confined (its --out).
  if (!path.empty() && (options_.window || out_.confined())) remember(path);
  dragging_knot_.reset();
  edit_error_.clear();
  view_dirty_ = true;
}

Session Workbench::session_with_run() const {
  Session out = document_.session();
  const RunSnapshot& run = *snapshot_;
  if (run.has_run() && run.restart_reason.empty()) {
    try {
      store_method_state(out, make_problem(out), *run.state, run.seconds);
      // The knots are the user's (they may have been dragged after the run); the result is the
      // run's.
      out.controls = document_.session().controls;
      validate_session(out);
    } catch (const std::exception&) {
      // The settings were edited after this snapshot so that the run no longer fits: it is not
      // part of the session any more (the UI asks for a restart).
      out.result.reset();
      out.controls = document_.session().controls;
    }
  }
  if (!out.ui.is_object()) out.ui = Json::object();
  out.ui["workbench"] = view_settings_to_json(view_settings_);
  return out;
}

const ui::ViewModel& Workbench::fresh_view_model() {
  if (view_dirty_) rebuild_view();
  return *view_;
}

void Workbench::show_time(double time) {
  view_settings_.time = time;
  view_settings_.playing = false;
}

void Workbench::handle_shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  const bool ctrl = io.KeyCtrl;
  if (ctrl && ImGui::IsKeyPressed('Z', false)) {
    if (io.KeyShift) {
      redo();
    } else {
      undo();
    }
  }
  if (ctrl && ImGui::IsKeyPressed('Y', false)) redo();
  if (ctrl && ImGui::IsKeyPressed('Q', false)) request_quit();  // asks about unsaved changes
  if (ctrl && ImGui::IsKeyPressed('S', false)) {
    if (document_.path().empty()) {
      files_.ask_path(true);
    } else {
      save_from_ui(document_.path());
    }
  }
  if (ctrl && ImGui::IsKeyPressed('O', false)) files_.ask_path(false);
  if (!ctrl && ImGui::IsKeyPressed(keys::kSpace, false)) {
    view_settings_.playing = !view_settings_.playing;
  }
  if (ImGui::IsKeyPressed(keys::kF5, false)) {
    send(RunCommandKind::kOptimise, document_.session().optimizer.iterations);
  }
  if (ImGui::IsKeyPressed(keys::kEscape, false)) send(RunCommandKind::kStop);
  if (ImGui::IsKeyPressed(keys::kF1, false)) {
    view_settings_.tab = Tab::kHelp;
    select_tab_ = true;
  }
}

void Workbench::advance_playback() {
  if (!view_settings_.playing) return;
  const double end = view_->end_time();
  double t = view_settings_.time < 0.0 ? 0.0 : view_settings_.time;
  t += static_cast<double>(ImGui::GetIO().DeltaTime) * view_settings_.speed;
  if (t >= end) {
    if (view_settings_.loop) {
      t = std::fmod(t, std::max(end, 1e-9));
    } else {
      t = end;
      view_settings_.playing = false;
    }
  }
  view_settings_.time = t;
}

// [SECTION] Frame and layout

bool Workbench::button(const char* label, ImVec2 size, bool enabled) {
  if (!enabled) ImGui::BeginDisabled();
  const bool pressed = ImGui::Button(label, size);
  if (!enabled) ImGui::EndDisabled();
  widgets_.add_last_item(label);
  return pressed && enabled;
}

void Workbench::frame(const std::function<void(ImGuiIO&)>& feed_input) {
  renderer_.new_frame(feed_input);
  widgets_.clear();
  if (options_.window && renderer_.backend().should_close() && !quit_confirmed_) {
    // Closing the window goes through the unsaved-changes prompt; the window stays open until the
    // answer.
    renderer_.backend().keep_open();
    request_quit();
  }
  sync_with_runner();
  handle_shortcuts();
  if (view_dirty_) rebuild_view();
  advance_playback();

  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->Pos);
  ImGui::SetNextWindowSize(viewport->Size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(6, 6));
  const ImGuiWindowFlags flags =
      ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
      ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoBackground;
  ImGui::Begin("workbench", nullptr, flags);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float gap = 6.0f;
  const float toolbar_h = ImGui::GetFrameHeight() + 4.0f;
  files_.draw_toolbar(*this, toolbar_h);
  const ImVec2 body = ImGui::GetCursorPos();
  const float body_h = avail.y - toolbar_h - gap;
  const float left_w = std::clamp(std::floor(avail.x * 0.31f), 300.0f, 440.0f);

  ImGui::SetCursorPos(body);
  draw_left_panel(ImVec2(left_w, body_h));

  draw_right_panels(ImVec2(body.x + left_w + gap, body.y), ImVec2(avail.x - left_w - gap, body_h),
                    gap);
  files_.draw_popups(*this);
  ImGui::End();
  ImGui::PopStyleVar();
  renderer_.render();
  ++frames_;
}

void Workbench::end_frame() {
  renderer_.end_frame();
}

void Workbench::draw_left_panel(ImVec2 size) {
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 6));
  ImGui::BeginChild("left_panel", size, true);
  if (ImGui::BeginTabBar("tabs")) {
    for (Tab tab : kTabs) {
      const ImGuiTabItemFlags flags =
          select_tab_ && tab == view_settings_.tab ? ImGuiTabItemFlags_SetSelected : 0;
      const bool open = ImGui::BeginTabItem(tab_label(tab), nullptr, flags);
      name_item(std::string("tab:") + tab_label(tab));
      if (!open) continue;
      if (!select_tab_) view_settings_.tab = tab;
      ImGui::BeginChild("tab_body", ImVec2(0, 0), false);
      switch (tab) {
        case Tab::kRun:
          RunPanel::draw(*this, fields_);
          break;
        case Tab::kModel:
          ModelPanel::draw(*this, fields_);
          break;
        case Tab::kControls:
          ControlsPanel::draw_tab(*this, fields_);
          break;
        case Tab::kHelp:
          HelpPanel::draw(*this);
          break;
      }
      ImGui::EndChild();
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  select_tab_ = false;
  ImGui::EndChild();
  ImGui::PopStyleVar();
}

void Workbench::draw_right_panels(ImVec2 origin, ImVec2 size, float gap) {
  // Three rows: the 3D view beside the torques; the three figures; the results beside the
  // convergence plot.
  const float row_a = std::floor(size.y * 0.42f);
  const float row_b = std::floor(size.y * 0.27f);
  const float row_c = size.y - row_a - row_b - 2 * gap;
  const float robot_w = std::floor(size.x * 0.46f);
  auto child = [&](const char* id, ImVec2 pos, ImVec2 child_size,
                   const std::function<void(ImVec2)>& draw, bool padded) {
    ImGui::SetCursorPos(pos);
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, padded ? ImVec2(6, 4) : ImVec2(0, 0));
    ImGui::BeginChild(id, child_size, padded,
                      ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
    draw(ImGui::GetContentRegionAvail());
    ImGui::EndChild();
    ImGui::PopStyleVar();
  };
  child(
      "robot_panel", origin, ImVec2(robot_w, row_a),
      [&](ImVec2 area) { ViewPanel::draw(*this, area); }, false);
  child(
      "torque_panel", ImVec2(origin.x + robot_w + gap, origin.y),
      ImVec2(size.x - robot_w - gap, row_a),
      [&](ImVec2 area) { ControlsPanel::draw_plot(*this, area); }, false);
  const float cell_w = std::floor((size.x - 2 * gap) / 3);
  const char* figure_ids[3] = {"angles", "euler", "rates"};
  for (int k = 0; k < 3; ++k) {
    child(
        figure_ids[k],
        ImVec2(origin.x + static_cast<float>(k) * (cell_w + gap), origin.y + row_a + gap),
        ImVec2(k == 2 ? size.x - 2 * (cell_w + gap) : cell_w, row_b),
        [&](ImVec2 area) { ResultsPanel::draw_figure(*this, k, area); }, false);
  }
  const float results_w = std::floor(size.x * 0.56f);
  const float row_c_y = origin.y + row_a + row_b + 2 * gap;
  child(
      "results", ImVec2(origin.x, row_c_y), ImVec2(results_w, row_c),
      [&](ImVec2) { ResultsPanel::draw_summary(*this); }, true);
  child(
      "convergence", ImVec2(origin.x + results_w + gap, row_c_y),
      ImVec2(size.x - results_w - gap, row_c),
      [&](ImVec2 area) { ResultsPanel::draw_convergence(*this, area); }, false);
}

}  // namespace felis::workbench
