// The workbench: construction and opening a session, what saving writes, the frame (its right
// side's layout is in layout.cpp, the panels in panels/), keyboard shortcuts and playback. Files
// are in workbench_files.cpp, edits, undo and the runner in workbench_edits.cpp.
#include "felis/workbench/workbench.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/session/session.hpp"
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
  request_frames();
  // A recovery file opened shows as unsaved changes to the session it recovers (recovery.cpp).
  const std::optional<std::filesystem::path> recovered = opened_for_recovery(session, path);
  if (recovered) path = *recovered;
  RunCommand load;
  load.kind = RunCommandKind::kLoad;
  if (session.result) {
    load.state = method_state(session);  // the swarm and the polish, to continue exactly
    load.seconds = session.result->seconds;
  }
  std::optional<RunResult> result = std::move(session.result);
  session.result.reset();
  view_settings_ = view_settings_from_json(session_ui(session));
  select_tab_ = true;
  loaded_history_ = result ? result->history : std::vector<double>{};
  runner_->update_session(session);
  load_run(std::move(load));  // the knots shown are what the file says
  document_.reset(session, current_run(), file_for(path));
  if (recovered) document_.forget_saved();
  // A file opened by any way (the command line too) is offered again by Open's recent list; a
  // script keeps a list only once its writes are confined (its --out).
  if (!path.empty() && (options_.window || out_.confined())) remember(path);
  dragging_knot_.reset();
  edit_error_.clear();
  // A file whose result was not true of its controls: what is shown is recomputed; say so.
  if (result && result->stale_on_load) {
    status_ = (path.empty() ? std::string("the session") : path.filename().string()) + ": " +
              stale_result_text(*result->stale_on_load, *result);
  }
  view_dirty_ = true;
}

Session Workbench::session_with_run() const {
  Session out = document_.session();
  const RunSnapshot& run = *snapshot_;
  if (run.has_run() && run.restart_reason.empty()) {
    try {
      // The knots are the user's (they may have been dragged after the run): the result states
      // their evaluation, and the run's best beside it (result.run_best).
      store_method_state(out, make_problem(out), *run.state, run.seconds, StoredControls::kKeep);
      validate_session(out);
    } catch (const std::exception&) {
      // The settings were edited after this snapshot so that the run no longer fits: it is not
      // part of the session any more (the UI asks for a restart).
      out.result.reset();
      out.controls = document_.session().controls;
    }
  }
  Json ui = session_ui(out);
  if (!ui.is_object()) ui = Json::object();
  ui["workbench"] = view_settings_to_json(view_settings_);
  set_session_ui(out, ui);
  return out;
}

float Workbench::px(float size) const {
  return size * renderer_.scale();
}

void Workbench::set_scale(double scale) {
  request_frames();
  view_settings_.scale = step_scale(scale, 0);
  const ImVec2 display(static_cast<float>(renderer_.backend().width()),
                       static_cast<float>(renderer_.backend().height()));
  const double shown = fitting_scale(view_settings_.scale, display);
  char text[128];
  if (shown < view_settings_.scale) {
    std::snprintf(text, sizeof text, "UI scale %.0f %%: the window is too small, shown at %.0f %%",
                  100 * view_settings_.scale, 100 * shown);
  } else {
    std::snprintf(text, sizeof text,
                  "UI scale %.0f %% (Ctrl+= larger, Ctrl+- smaller, Ctrl+0 100 %%)",
                  100 * view_settings_.scale);
  }
  status_ = text;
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
  // The UI scale: Ctrl+= (or Ctrl++ on the keypad) larger, Ctrl+- smaller, Ctrl+0 back to 1.
  if (ctrl &&
      (ImGui::IsKeyPressed(keys::kEqual, false) || ImGui::IsKeyPressed(keys::kKeypadAdd, false))) {
    set_scale(step_scale(view_settings_.scale, +1));
  }
  if (ctrl && (ImGui::IsKeyPressed(keys::kMinus, false) ||
               ImGui::IsKeyPressed(keys::kKeypadSubtract, false))) {
    set_scale(step_scale(view_settings_.scale, -1));
  }
  if (ctrl && ImGui::IsKeyPressed('0', false)) set_scale(1.0);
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
  // Its label must fit in it (ImGui cuts a label wider than a fixed-size button).
  const float label_width =
      ImGui::CalcTextSize(label, nullptr, true).x + 2.0f * ImGui::GetStyle().FramePadding.x;
  widgets_.add_last_item(label, label_width);
  return pressed && enabled;
}

void Workbench::frame() {
  run_pending_export();  // its pictures are frames of their own, between the workbench's
  // The scale is chosen before the frame starts (the fonts are made again when it changes).
  const ImVec2 display(static_cast<float>(renderer_.backend().width()),
                       static_cast<float>(renderer_.backend().height()));
  renderer_.set_scale(static_cast<float>(fitting_scale(view_settings_.scale, display)));
  renderer_.new_frame();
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
  dashboard_.reference = reference_.get();
  dashboard_.angle_unit = view_settings_.angle_unit;
  dashboard_.follow = view_settings_.follow;

  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->Pos);
  ImGui::SetNextWindowSize(viewport->Size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(px(6), px(6)));
  const ImGuiWindowFlags flags =
      ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
      ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoBackground;
  ImGui::Begin("workbench", nullptr, flags);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float gap = px(6);
  const float toolbar_h = ImGui::GetFrameHeight() + px(4);
  files_.draw_toolbar(*this, toolbar_h);
  const ImVec2 body = ImGui::GetCursorPos();
  const float body_h = avail.y - toolbar_h - gap;
  // The left panel: 31 % of the window (300 to 440 px) until its splitter is dragged; each side
  // keeps room for its content.
  ViewSettings::Layout& layout = view_settings_.layout;
  const float min_left = px(280), min_right = px(480);
  const float wanted = layout.left_width > 0.0
                           ? px(static_cast<float>(layout.left_width))
                           : std::clamp(std::floor(avail.x * 0.31f), px(300), px(440));
  const float left_w = std::floor(std::max(min_left, std::min(wanted, avail.x - gap - min_right)));

  ImGui::SetCursorPos(body);
  draw_left_panel(ImVec2(left_w, body_h));
  double left_fraction = left_w / avail.x;
  if (splitter("splitter:left", ImVec2(body.x + left_w, body.y), ImVec2(gap, body_h), true,
               left_fraction, avail.x, min_left / avail.x, 1.0 - (gap + min_right) / avail.x)) {
    layout.left_width = std::floor(left_fraction * avail.x) / renderer_.scale();
  }
  if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    layout.left_width = 0.0;  // back to the automatic width
  }

  draw_right_panels(ImVec2(body.x + left_w + gap, body.y), ImVec2(avail.x - left_w - gap, body_h),
                    gap);
  files_.draw_popups(*this);
  ImGui::End();
  ImGui::PopStyleVar();
  renderer_.render();
  note_picture();
  ++frames_;
  // After the frame's edits: a change made in it counts from now.
  tick(options_.recovery.clock ? options_.recovery.clock() : std::chrono::steady_clock::now());
}

void Workbench::note_picture() {
  // What ImGui drew, and what the 3D view's texture shows: the view model, the time and camera.
  std::uint64_t picture = renderer_.drawn_hash();
  const auto mix = [&picture](double value) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    picture = (picture ^ bits) * 0x9E3779B97F4A7C15ull;
    picture ^= picture >> 31;
  };
  const ui::Camera& camera = view_settings_.camera;
  for (const double value : {static_cast<double>(view_revision_), view_settings_.time, camera.yaw,
                             camera.pitch, camera.distance, camera.target.x(), camera.target.y(),
                             camera.target.z(), camera.field_of_view}) {
    mix(value);
  }
  // After input, two frames more (a popup opened by a click appears a frame after it opened, once
  // its size is known); after a change without input, one more, unless a run's next progress
  // comes within kLiveInterval anyway.
  const bool running = snapshot_->running || !runner_->idle();
  if (renderer_.frame_input().events > 0) {
    settle_ = kSettleFrames;
  } else if (picture != last_picture_) {
    settle_ = std::max(settle_ - 1, running ? 0 : 1);
  } else if (settle_ > 0) {
    --settle_;
  }
  last_picture_ = picture;
  last_frame_at_ = std::chrono::steady_clock::now();
}

std::optional<std::chrono::steady_clock::duration> Workbench::frame_due_in(
    std::chrono::steady_clock::time_point now) const {
  using Duration = std::chrono::steady_clock::duration;
  const ui::RenderBackend& backend = renderer_.backend();
  if (!renderer_.input().empty() || pending_export_ || sync_now_ || backend.damaged() ||
      (options_.window && backend.should_close() && !quit_confirmed_)) {
    return Duration::zero();
  }
  if (settle_ > 0 || renderer_.frame_input().holding() || view_settings_.playing ||
      dragging_knot_) {
    return std::max(Duration::zero(), last_frame_at_ + kFrameInterval - now);
  }
  std::optional<Duration> due;
  // A run's progress is taken up kLiveInterval apart (sync_with_runner), its end at once.
  if (runner_->snapshot() != snapshot_ || snapshot_->running || !runner_->idle()) {
    // kLiveInterval after the last frame too: a run that publishes nothing for a while (a long
    // iteration) is looked at ten times a second, not at every turn of the loop.
    due = std::max(Duration::zero(), std::max(last_sync_, last_frame_at_) + kLiveInterval - now);
  }
  // The autosave's time (on the recovery's clock): the frame's tick() writes it.
  if (const auto deadline = next_deadline()) {
    const auto clock_now = options_.recovery.clock ? options_.recovery.clock() : now;
    const Duration wait = std::max(Duration::zero(), *deadline - clock_now);
    due = due ? std::min(*due, wait) : wait;
  }
  return due;
}

void Workbench::end_frame() {
  renderer_.end_frame();
}

void Workbench::draw_left_panel(ImVec2 size) {
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(px(8), px(6)));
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

}  // namespace felis::workbench
