// The workbench's right side: the 3D view beside the torques, the figures, the results beside the
// convergence plot, with splitters between them, tabs where a window is too narrow, and a
// maximised plot over all of it.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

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

std::vector<Workbench::PlotPanel> Workbench::plot_panels() {
  return {{&torque_plot_, ui::View::kTorques,
           [this](ImVec2 area) { ControlsPanel::draw_plot(*this, area); }},
          {&dashboard_.angles, ui::View::kAngles,
           [this](ImVec2 area) { ResultsPanel::draw_figure(*this, 0, area); }},
          {&dashboard_.euler, ui::View::kEuler,
           [this](ImVec2 area) { ResultsPanel::draw_figure(*this, 1, area); }},
          {&dashboard_.rates, ui::View::kRates,
           [this](ImVec2 area) { ResultsPanel::draw_figure(*this, 2, area); }},
          {&dashboard_.convergence, ui::View::kConvergence,
           [this](ImVec2 area) { ResultsPanel::draw_convergence(*this, area); }}};
}

bool Workbench::draw_maximised_plot(ImVec2 origin, ImVec2 size) {
  // A plot maximised (its menu, or M over it) takes the whole right side until it is restored; the
  // last one asked for wins.
  const std::vector<PlotPanel> plots = plot_panels();
  const PlotPanel* shown = nullptr;
  for (const PlotPanel& plot : plots) {  // one asked for since the last frame
    if (plot.state->maximised && plot.state != maximised_) shown = &plot;
  }
  for (const PlotPanel& plot : plots) {  // else the one shown already
    if (shown == nullptr && plot.state->maximised) shown = &plot;
  }
  for (const PlotPanel& plot : plots) {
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
  for (const PlotPanel& plot : plot_panels()) {
    if (!std::exchange(plot.state->save_requested, false)) continue;
    set_export_view(plot.view);
    files_.ask_export(ExportKind::kViewPng, export_suggestion(ExportKind::kViewPng, plot.view));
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
