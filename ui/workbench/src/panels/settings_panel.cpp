// The Model & problem tab, and the text fields every settings row and knot cell uses: a value
// counts when its field is left after an edit; a refused one is shown at its field.
#include <algorithm>
#include <cfloat>
#include <cstdio>
#include <utility>

#include "felis/pi_fraction.hpp"
#include "felis/session/parameters.hpp"
#include "felis/ui/dashboard.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/panels.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

namespace {

// The text a field shows: angles that are multiples of π/12 as "7pi/12" (when that text reads
// back to exactly the same number), everything else as its shortest exact decimal.
std::string parameter_text(const Parameter& p, const ParameterValue& value) {
  if (p.type == ParameterType::kAngle && std::holds_alternative<double>(value)) {
    // As typed ("7pi/12"), when that reads back as exactly this value.
    const double v = std::get<double>(value);
    if (const auto fraction = pi_fraction(v, 1e-8, 48)) {
      const std::string text = pi_fraction_text(*fraction, "pi", "-");
      if (const auto back = parse_angle(text); back && *back == v) return text;
    }
  }
  return format_value(value);
}

}  // namespace

void ModelPanel::draw(Workbench& wb, Fields& fields) {
  note("Model (paper Sec. V.A) and problem (eq. 9, Table I)");
  fields.rows(wb, "model.");
  fields.rows(wb, "problem.", {"problem.x0.", "problem.xf."});
  note("Initial state x0 and target x_f (angles accept 7pi/12, -2pi …)");
  const ImGuiTableFlags flags = ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg;
  if (!ImGui::BeginTable("states", 3, flags)) return;
  ImGui::TableSetupColumn("state", ImGuiTableColumnFlags_WidthStretch, 0.3f);
  ImGui::TableSetupColumn("x0", ImGuiTableColumnFlags_WidthStretch, 0.35f);
  ImGui::TableSetupColumn("x_f", ImGuiTableColumnFlags_WidthStretch, 0.35f);
  ImGui::TableHeadersRow();
  for (int i = 0; i < kStateDim; ++i) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::AlignTextToFramePadding();
    ImGui::TextUnformatted(ui::kStateLabels[static_cast<std::size_t>(i)]);
    for (const char* which : {"problem.x0.", "problem.xf."}) {
      ImGui::TableNextColumn();
      if (const Parameter* p = find_parameter(which + std::to_string(i))) {
        fields.parameter(wb, *p, "##value");
      }
    }
  }
  ImGui::EndTable();
}

void Fields::parameter(Workbench& wb, const Parameter& p, const char* label) {
  ImGui::PushID(p.key.c_str());
  const ParameterValue value = p.get(wb.session());
  const std::string name = "param:" + p.key;
  switch (p.type) {
    case ParameterType::kBoolean: {
      bool on = std::get<bool>(value);
      if (ImGui::Checkbox(label, &on)) wb.set_parameter(p, on);
      wb.name_item(name);
      break;
    }
    case ParameterType::kChoice: {
      const std::string current = std::get<std::string>(value);
      for (std::size_t i = 0; i < p.choices.size(); ++i) {
        // The next choice on the same line when it fits there, else on the next.
        if (i > 0) {
          same_line_if_fits(ImGui::GetFrameHeight() + ImGui::GetStyle().ItemInnerSpacing.x +
                            ImGui::CalcTextSize(p.choices[i].c_str()).x);
        }
        if (ImGui::RadioButton(p.choices[i].c_str(), current == p.choices[i])) {
          wb.set_parameter(p, p.choices[i]);
        }
        wb.name_item(name + "=" + p.choices[i]);
      }
      break;
    }
    default: {
      const std::string text = parameter_text(p, value);
      if (const auto typed = edit(wb, label, name, text, text, 0)) {
        try {
          wb.set_parameter(p, parse_parameter_text(p, *typed));
        } catch (const SessionError& e) {
          wb.refuse_edit(p.key + ": " + e.message());
        }
        error_widget_ = wb.edit_error().empty() ? std::string() : name;
      }
      break;
    }
  }
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("%s\n%s%s%s\n%s", p.tooltip.c_str(), p.expectation().c_str(),
                      p.unit.empty() ? "" : ", in ", p.unit.c_str(),
                      p.resets_run ? "Changes the cost: the swarm's stored costs are from before."
                                   : "Applies from the next iteration.");
  }
  ImGui::PopID();
}

std::optional<std::string> Fields::edit(Workbench& wb, const char* label, const std::string& name,
                                        const std::string& shown, const std::string& full,
                                        ImGuiInputTextFlags flags) {
  // Editing starts from `full`: ImGui copies the text of the frame the field is clicked in, so
  // a click on where the field is about to be drawn gets the full text.
  const ImVec2 min = ImGui::GetCursorScreenPos();
  const ImVec2 max(min.x + ImGui::GetContentRegionAvail().x, min.y + ImGui::GetFrameHeight());
  const bool clicked_now = ImGui::IsMouseClicked(ImGuiMouseButton_Left) &&
                           ImGui::IsWindowHovered() && ImGui::IsMouseHoveringRect(min, max);
  char buffer[400];
  std::snprintf(buffer, sizeof(buffer), "%s",
                (clicked_now || typed_.first == name ? full : shown).c_str());
  // A refused value is shown at its field: a red frame, and the reason over the rows below (the
  // layout does not move, so the next click lands where it was aimed).
  const bool refused = !wb.edit_error().empty() && error_widget_ == name;
  if (refused) {
    ImGui::PushStyleColor(ImGuiCol_Border, kBad);
    ImGui::PushStyleVar(ImGuiStyleVar_FrameBorderSize, wb.px(2));
  }
  ImGui::SetNextItemWidth(-FLT_MIN);
  ImGui::InputText(label, buffer, sizeof(buffer), ImGuiInputTextFlags_AutoSelectAll | flags);
  wb.name_item(name);
  if (refused) {
    ImGui::PopStyleVar();
    ImGui::PopStyleColor();
    draw_error(wb, ImGui::GetItemRectMax());
  }
  // What is typed counts when the field is left, by Enter, Tab or a click elsewhere (a value
  // typed and left without Enter was lost); Escape gives it up. While the field is active its
  // text is kept here: the frame that sees it left draws it from the value again.
  if (ImGui::IsItemActive()) typed_ = {name, buffer};
  if (!ImGui::IsItemDeactivated() || typed_.first != name) return std::nullopt;
  std::string text = std::exchange(typed_, {}).second;
  if (!ImGui::IsItemDeactivatedAfterEdit() || ImGui::IsKeyPressed(keys::kEscape, false)) {
    return std::nullopt;
  }
  return text;
}

void Fields::draw_error(Workbench& wb, ImVec2 field_max) {
  const std::string& error = wb.edit_error();
  // Below the field, ending where it ends, as wide as the panel allows, over everything.
  const float left = ImGui::GetWindowPos().x + wb.px(4);
  const float width = std::max(wb.px(200), field_max.x - left - wb.px(12));
  const ImVec2 padding(wb.px(6), wb.px(3));
  const ImVec2 text = ImGui::CalcTextSize(error.c_str(), nullptr, false, width);
  const ImVec2 min(std::max(left, field_max.x - text.x - 2 * padding.x), field_max.y + wb.px(2));
  const ImVec2 max(min.x + text.x + 2 * padding.x, min.y + text.y + 2 * padding.y);
  ImDrawList* draw = ImGui::GetForegroundDrawList();
  draw->AddRectFilled(min, max, IM_COL32(255, 240, 240, 245), wb.px(3));
  draw->AddRect(min, max, ImGui::GetColorU32(kBad), wb.px(3));
  draw->AddText(ImGui::GetFont(), ImGui::GetFontSize(),
                ImVec2(min.x + padding.x, min.y + padding.y), ImGui::GetColorU32(kBad),
                error.c_str(), nullptr, width);
  wb.name_rect("field-error", min, max);
}

namespace {

bool polish_setting_applies(const Session& session, const std::string& key) {
  const std::string& method = session.optimizer.method;
  if (method == "pso" || method == "mlsl") return false;
  const PolishAlgorithm algorithm = session.optimizer.polish.algorithm;
  if (key == "optimizer.polish.memory") return algorithm == PolishAlgorithm::kLbfgs;
  if (key == "optimizer.polish.constraint_tol") return algorithm == PolishAlgorithm::kConstrained;
  if (key == "optimizer.polish.candidates" || key == "optimizer.polish.distinct_distance" ||
      key.starts_with("optimizer.polish.handover_")) {
    return method == "pso+polish";
  }
  return true;
}

}  // namespace

void Fields::rows(Workbench& wb, const std::string& prefix, const std::vector<std::string>& skip) {
  // The settings shown, with their row labels ("inertia", "init_low [N·m]").
  std::vector<std::pair<const Parameter*, std::string>> shown;
  for (const Parameter& p : parameters()) {
    if (!p.key.starts_with(prefix)) continue;
    if (std::any_of(skip.begin(), skip.end(),
                    [&](const std::string& s) { return p.key.starts_with(s); })) {
      continue;
    }
    // Tolerances of dopri5 only matter with that integrator; harmonics only for Fourier, N and
    // zero ends only for splines.
    if (p.key.starts_with("problem.dopri5.") &&
        wb.session().problem.integrator != Integrator::kDopri5) {
      continue;
    }
    if (p.key == "controls.harmonics" && wb.session().controls.basis != BasisKind::kFourier)
      continue;
    // The polish's settings only with a method that polishes, each algorithm's own only with it.
    if (p.key.starts_with("optimizer.polish.") && !polish_setting_applies(wb.session(), p.key)) {
      continue;
    }
    if (p.key.starts_with("optimizer.mlsl.") && wb.session().optimizer.method != "mlsl") continue;
    if ((p.key == "controls.intervals" || p.key == "controls.zero_ends") &&
        wb.session().controls.basis != BasisKind::kSpline) {
      continue;
    }
    std::string name = p.key.substr(prefix.size());
    if (name.starts_with("pso.")) name = name.substr(4);
    if (!p.unit.empty()) name += " [" + p.unit + "]";
    shown.emplace_back(&p, std::move(name));
  }
  // The names' column is as wide as its widest name, up to 55 % of the panel (a longer name is
  // shortened, in full when hovered); the values take the rest.
  float widest = 0.0f;
  for (const auto& [p, name] : shown)
    widest = std::max(widest, ImGui::CalcTextSize(name.c_str()).x);
  const float name_w = std::min(widest + ImGui::GetStyle().CellPadding.x * 2.0f,
                                std::floor(ImGui::GetContentRegionAvail().x * 0.55f));
  const ImGuiTableFlags flags = ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_RowBg;
  if (!ImGui::BeginTable(("rows_" + prefix).c_str(), 2, flags)) return;
  ImGui::TableSetupColumn("name", ImGuiTableColumnFlags_WidthFixed, name_w);
  ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch);
  for (const auto& [p, name] : shown) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::AlignTextToFramePadding();
    const std::string fitted = ui::fit_text(name, ImGui::GetContentRegionAvail().x);
    ImGui::TextUnformatted(fitted.c_str());
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("%s\n%s", name.c_str(), p->tooltip.c_str());
    }
    ImGui::TableNextColumn();
    parameter(wb, *p, "##value");
  }
  ImGui::EndTable();
}

}  // namespace felis::workbench
