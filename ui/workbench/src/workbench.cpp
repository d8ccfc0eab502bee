// The workbench: construction and opening a session, what saving writes, the frame and its
// layout (the panels themselves are in panels/), keyboard shortcuts and playback. Files are in
// workbench_files.cpp, edits, undo and the runner in workbench_edits.cpp.
#include "felis/workbench/workbench.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

float Workbench::px(float size) const {
  return size * renderer_.scale();
}

void Workbench::set_scale(double scale) {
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

void Workbench::frame(const std::function<void(ImGuiIO&)>& feed_input) {
  run_pending_export();  // its pictures are frames of their own, between the workbench's
  // The scale is chosen before the frame starts (the fonts are made again when it changes).
  const ImVec2 display(static_cast<float>(renderer_.backend().width()),
                       static_cast<float>(renderer_.backend().height()));
  renderer_.set_scale(static_cast<float>(fitting_scale(view_settings_.scale, display)));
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
  ++frames_;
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

bool Workbench::splitter(const char* id, ImVec2 pos, ImVec2 size, bool vertical, double& fraction,
                         float extent, double low, double high) {
  ImGui::SetCursorPos(pos);
  ImGui::InvisibleButton(id, size);
  name_item(id);
  const bool active = ImGui::IsItemActive();
  if (ImGui::IsItemHovered() || active) {
    ImGui::SetMouseCursor(vertical ? ImGuiMouseCursor_ResizeEW : ImGuiMouseCursor_ResizeNS);
    const ImVec2 min = ImGui::GetItemRectMin(), max = ImGui::GetItemRectMax();
    const ImVec2 a =
        vertical ? ImVec2((min.x + max.x) / 2, min.y) : ImVec2(min.x, (min.y + max.y) / 2);
    const ImVec2 b = vertical ? ImVec2(a.x, max.y) : ImVec2(max.x, a.y);
    ImGui::GetWindowDrawList()->AddLine(a, b, IM_COL32(90, 120, 170, 200), px(2));
  }
  if (!active || extent <= 0.0f) return false;
  const float moved = vertical ? ImGui::GetIO().MouseDelta.x : ImGui::GetIO().MouseDelta.y;
  if (moved == 0.0f) return false;
  // Each side keeps its minimum; when both cannot, the splitter stays in the middle of the two.
  fraction = low <= high ? std::clamp(fraction + moved / extent, low, high) : (low + high) / 2;
  return true;
}

bool Workbench::draw_maximised_plot(ImVec2 origin, ImVec2 size) {
  // A plot maximised (its menu, or M over it) takes the whole right side until it is restored; the
  // last one asked for wins.
  struct Plot {
    ui::PlotState* state;
    std::function<void(ImVec2)> draw;
  };
  const Plot plots[] = {
      {&torque_plot_, [&](ImVec2 area) { ControlsPanel::draw_plot(*this, area); }},
      {&dashboard_.angles, [&](ImVec2 area) { ResultsPanel::draw_figure(*this, 0, area); }},
      {&dashboard_.euler, [&](ImVec2 area) { ResultsPanel::draw_figure(*this, 1, area); }},
      {&dashboard_.rates, [&](ImVec2 area) { ResultsPanel::draw_figure(*this, 2, area); }},
      {&dashboard_.convergence, [&](ImVec2 area) { ResultsPanel::draw_convergence(*this, area); }}};
  const Plot* shown = nullptr;
  for (const Plot& plot : plots) {  // one asked for since the last frame
    if (plot.state->maximised && plot.state != maximised_) shown = &plot;
  }
  for (const Plot& plot : plots) {  // else the one shown already
    if (shown == nullptr && plot.state->maximised) shown = &plot;
  }
  for (const Plot& plot : plots) {
    if (&plot != shown) plot.state->maximised = false;
  }
  maximised_ = shown != nullptr ? shown->state : nullptr;
  if (shown == nullptr) return false;
  ImGui::SetCursorPos(origin);
  ImGui::BeginChild("maximised", size, false,
                    ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  shown->draw(ImGui::GetContentRegionAvail());
  ImGui::EndChild();
  return true;
}

void Workbench::take_plot_requests() {
  // "Save PNG…" in a plot's menu: the export box for that view, as the plot shows it now.
  const std::pair<ui::PlotState*, ui::View> plots[] = {
      {&torque_plot_, ui::View::kTorques},
      {&dashboard_.angles, ui::View::kAngles},
      {&dashboard_.euler, ui::View::kEuler},
      {&dashboard_.rates, ui::View::kRates},
      {&dashboard_.convergence, ui::View::kConvergence}};
  for (const auto& [state, view] : plots) {
    if (!std::exchange(state->save_requested, false)) continue;
    set_export_view(view);
    files_.ask_export(ExportKind::kViewPng, export_suggestion(ExportKind::kViewPng, view));
  }
}

void Workbench::draw_right_panels(ImVec2 origin, ImVec2 size, float gap) {
  if (draw_maximised_plot(origin, size)) {
    take_plot_requests();
    return;
  }
  // Three rows: the 3D view beside the torques; the three figures; the results beside the
  // convergence plot. Splitters in the gaps move the rows' heights and the columns' widths; each
  // panel keeps the room its content needs.
  ViewSettings::Layout& layout = view_settings_.layout;
  const float min_row = px(120), min_results_row = px(150), min_cell = px(180);
  const double rows_h = std::max(1.0f, size.y - 2 * gap);
  auto clamped = [](double f, double low, double high) {
    return low <= high ? std::clamp(f, low, high) : (low + high) / 2;
  };
  const double a_f =
      clamped(layout.row_a, px(170) / rows_h, 1.0 - (min_row + min_results_row) / rows_h);
  const double b_f = clamped(layout.row_b, min_row / rows_h, 1.0 - a_f - min_results_row / rows_h);
  const float row_a = std::floor(static_cast<float>(a_f * rows_h));
  const float row_b = std::floor(static_cast<float>(b_f * rows_h));
  const float row_c = size.y - row_a - row_b - 2 * gap;
  const double robot_f = clamped(layout.robot, min_cell / size.x, 1.0 - (gap + min_cell) / size.x);
  const double results_f = clamped(layout.results, 0.1, 1.0 - (gap + min_cell) / size.x);
  const float robot_w = std::floor(static_cast<float>(robot_f * size.x));
  const float results_w = std::floor(static_cast<float>(results_f * size.x));
  auto child = [&](const char* id, ImVec2 pos, ImVec2 child_size,
                   const std::function<void(ImVec2)>& draw, bool padded) {
    ImGui::SetCursorPos(pos);
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, padded ? ImVec2(px(6), px(4)) : ImVec2(0, 0));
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
  // The figures side by side, or, when three would be too narrow for their titles and ticks,
  // one at a time under tabs.
  const float cell_w = std::floor((size.x - 2 * gap) / 3);
  const char* figure_ids[3] = {"angles", "euler", "rates"};
  const char* figure_tabs[3] = {"Fig. 3 angles", "Fig. 4 orientation", "Fig. 5 rates"};
  const float row_b_y = origin.y + row_a + gap;
  if (cell_w >= px(230)) {
    for (int k = 0; k < 3; ++k) {
      child(
          figure_ids[k], ImVec2(origin.x + static_cast<float>(k) * (cell_w + gap), row_b_y),
          ImVec2(k == 2 ? size.x - 2 * (cell_w + gap) : cell_w, row_b),
          [&](ImVec2 area) { ResultsPanel::draw_figure(*this, k, area); }, false);
    }
  } else {
    child(
        "figures", ImVec2(origin.x, row_b_y), ImVec2(size.x, row_b),
        [&](ImVec2) {
          if (!ImGui::BeginTabBar("figure_tabs")) return;
          for (int k = 0; k < 3; ++k) {
            const bool open = ImGui::BeginTabItem(figure_tabs[k]);
            name_item(std::string("tab:") + figure_tabs[k]);
            if (!open) continue;
            ResultsPanel::draw_figure(*this, k, ImGui::GetContentRegionAvail());
            ImGui::EndTabItem();
          }
          ImGui::EndTabBar();
        },
        false);
  }
  // The results beside the convergence plot, or under tabs when the terminal table would not fit
  // beside it.
  const float row_c_y = origin.y + row_a + row_b + 2 * gap;
  const float results_need = ResultsPanel::width_needed(*this);
  const bool side_by_side = results_need + gap + min_cell <= size.x;
  const float shown_results_w =
      side_by_side ? std::max(results_w, std::min(results_need, size.x - gap - min_cell)) : size.x;
  if (side_by_side) {
    child(
        "results", ImVec2(origin.x, row_c_y), ImVec2(shown_results_w, row_c),
        [&](ImVec2) { ResultsPanel::draw_summary(*this); }, true);
    child(
        "convergence", ImVec2(origin.x + shown_results_w + gap, row_c_y),
        ImVec2(size.x - shown_results_w - gap, row_c),
        [&](ImVec2 area) { ResultsPanel::draw_convergence(*this, area); }, false);
  } else {
    child(
        "results", ImVec2(origin.x, row_c_y), ImVec2(size.x, row_c),
        [&](ImVec2) {
          if (!ImGui::BeginTabBar("result_tabs")) return;
          const bool result = ImGui::BeginTabItem("Result");
          name_item("tab:Result");
          if (result) {
            ResultsPanel::draw_summary(*this);
            ImGui::EndTabItem();
          }
          const bool convergence = ImGui::BeginTabItem("Convergence");
          name_item("tab:Convergence");
          if (convergence) {
            ResultsPanel::draw_convergence(*this, ImGui::GetContentRegionAvail());
            ImGui::EndTabItem();
          }
          ImGui::EndTabBar();
        },
        true);
  }

  // The splitters, in the gaps; a double click puts one back where it started.
  const ViewSettings::Layout defaults;
  double f = a_f;
  if (splitter("splitter:row_a", ImVec2(origin.x, origin.y + row_a), ImVec2(size.x, gap), false, f,
               static_cast<float>(rows_h), px(170) / rows_h,
               1.0 - b_f - min_results_row / rows_h)) {
    layout.row_b = b_f - (f - a_f);  // the figures give or take what the first row takes or gives
    layout.row_a = f;
  }
  if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    layout.row_a = defaults.row_a;
    layout.row_b = defaults.row_b;
  }
  f = b_f;
  if (splitter("splitter:row_b", ImVec2(origin.x, origin.y + row_a + gap + row_b),
               ImVec2(size.x, gap), false, f, static_cast<float>(rows_h), min_row / rows_h,
               1.0 - a_f - min_results_row / rows_h)) {
    layout.row_b = f;
  }
  if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    layout.row_b = defaults.row_b;
  }
  f = robot_f;
  if (splitter("splitter:robot", ImVec2(origin.x + robot_w, origin.y), ImVec2(gap, row_a), true, f,
               size.x, min_cell / size.x, 1.0 - (gap + min_cell) / size.x)) {
    layout.robot = f;
  }
  if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    layout.robot = defaults.robot;
  }
  if (side_by_side) {
    f = shown_results_w / size.x;
    if (splitter("splitter:results", ImVec2(origin.x + shown_results_w, row_c_y),
                 ImVec2(gap, row_c), true, f, size.x, results_need / size.x,
                 1.0 - (gap + min_cell) / size.x)) {
      layout.results = f;
    }
    if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
      layout.results = defaults.results;
    }
  }
  take_plot_requests();
}

}  // namespace felis::workbench
