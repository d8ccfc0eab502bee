// The Run tab: the optimiser's buttons, its progress and statistics, and its settings.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdio>

#include "felis/polish/report.hpp"
#include "felis/session/session.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/panels.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

namespace {

// The width of each of n buttons side by side across the panel.
float button_width(int n) {
  const float spacing = ImGui::GetStyle().ItemSpacing.x;
  return std::floor((ImGui::GetContentRegionAvail().x - static_cast<float>(n - 1) * spacing) /
                    static_cast<float>(n));
}

// How many of these buttons go to a row: all, half or one, the most at which every label fits.
template <std::size_t N>
int columns_for(const char* const (&labels)[N]) {
  float widest = 0.0f;
  for (const char* label : labels) widest = std::max(widest, ImGui::CalcTextSize(label).x);
  widest += 2.0f * ImGui::GetStyle().FramePadding.x;
  for (int n = static_cast<int>(N); n > 1; n = n / 2) {
    if (button_width(n) >= widest) return n;
  }
  return 1;
}

// Before the button at index (from 0) in rows of per_row: on the same line unless a row starts.
void next_in_row(int index, int per_row) {
  if (index % per_row != 0) ImGui::SameLine();
}

}  // namespace

void RunPanel::draw(Workbench& wb, Fields& fields) {
  const RunSnapshot& run = wb.run();
  const bool mlsl = wb.session().optimizer.method == "mlsl";  // counts units, not iterations
  const int iterations =
      mlsl ? wb.session().optimizer.mlsl.units : wb.session().optimizer.iterations;
  ImGui::PushStyleColor(ImGuiCol_Button, IM_COL32(40, 130, 70, 255));
  ImGui::PushStyleColor(ImGuiCol_ButtonHovered, IM_COL32(50, 155, 85, 255));
  ImGui::PushStyleColor(ImGuiCol_ButtonActive, IM_COL32(30, 105, 55, 255));
  ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 255, 255, 255));
  const std::string optimise_tip = "A new swarm (seed " +
                                   std::to_string(wb.session().optimizer.pso.seed) + "), then " +
                                   std::to_string(iterations) + " iterations (F5)";
  if (wb.button("Optimise", ImVec2(-FLT_MIN, ImGui::GetFrameHeight() * 1.6f))) {
    wb.send(RunCommandKind::kOptimise, iterations);
  }
  ImGui::PopStyleColor(4);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", optimise_tip.c_str());
  // The buttons in rows of equal width: as many to a row as their labels fit (4, 2 or 1).
  const char* const steps[] = {"Step 1", "Step 10", "Continue", "Stop"};
  int per_row = columns_for(steps);
  float w = button_width(per_row);
  if (wb.button("Step 1", ImVec2(w, 0))) wb.send(RunCommandKind::kStep, 1);
  next_in_row(1, per_row);
  if (wb.button("Step 10", ImVec2(w, 0))) wb.send(RunCommandKind::kStep, 10);
  next_in_row(2, per_row);
  if (wb.button("Continue", ImVec2(w, 0))) wb.send(RunCommandKind::kStep, iterations);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("%d more iterations of the current swarm", iterations);
  }
  next_in_row(3, per_row);
  if (wb.button("Stop", ImVec2(w, 0), run.running)) wb.send(RunCommandKind::kStop);
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Stop after the iteration in progress (Esc)");
  }
  const char* const swarm[] = {"Reset swarm", "Seed swarm from knots"};
  per_row = columns_for(swarm);
  w = button_width(per_row);
  if (wb.button("Reset swarm", ImVec2(w, 0), run.has_run())) wb.send(RunCommandKind::kResetSwarm);
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Discard the swarm and its history; the knots stay");
  }
  next_in_row(1, per_row);
  if (wb.button("Seed swarm from knots", ImVec2(w, 0))) wb.send(RunCommandKind::kSeedFromKnots);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("A new swarm with particle 0 at the current knots (warm start)");
  }

  // Progress.
  const float fraction =
      run.goal > 0 ? static_cast<float>(run.done) / static_cast<float>(run.goal) : 0.0f;
  ImGui::ProgressBar(fraction, ImVec2(-FLT_MIN, 0), progress_text(run).c_str());
  // The statistics, or before the first run what to do: in a space of at least four lines, so
  // that the settings below stay where they are when the first run starts.
  const float status_top = ImGui::GetCursorPosY();
  ImGui::PushTextWrapPos(0.0f);  // a narrow panel wraps the statistics
  if (run.has_run()) {
    ImGui::Text("%s %d   best J = %.5g", mlsl ? "unit" : "iteration", run.iteration(),
                run.best_cost());
    std::int64_t evaluations = run.swarm() ? run.swarm()->evaluations : 0;
    for (const PolishState& p : run.state->polishes) evaluations += p.evaluations;
    evaluations += run.state->mlsl.evaluations;
    // This run's rate over its whole time (evaluations ÷ seconds of this run); the totals below
    // include earlier runs of the session.
    ImGui::TextColored(kMuted, "this run: %lld evaluations in %.3g s, %.0f/s",
                       static_cast<long long>(run.run_evaluations), run.run_seconds,
                       run.evaluations_per_second);
    ImGui::TextColored(kMuted, "in all: %lld evaluations, %.3g s",
                       static_cast<long long>(evaluations), run.seconds);
    // The polish starts as `felis optimize` reports them (felis/polish/report.hpp).
    MethodSettings settings;
    settings.method = run.state->method;
    settings.polish.algorithm = wb.session().optimizer.polish.algorithm;
    const MethodReport report = method_report(*run.state, settings);
    if (report.mlsl) {
      ImGui::TextColored(kMuted, "mlsl: %d units, %lld evaluations (%lld with the gradient), %s",
                         report.mlsl->units, static_cast<long long>(report.mlsl->evaluations),
                         static_cast<long long>(report.mlsl->gradient_evaluations),
                         report.mlsl->status.c_str());
    }
    for (std::size_t k = 0; k < report.starts.size(); ++k) {
      const MethodReport::Start& p = report.starts[k];
      ImGui::TextColored(kMuted, "polish %zu from %s: J = %.5g after %d rounds%s%s%s", k + 1,
                         p.from.c_str(), p.cost, p.rounds, p.status.empty() ? "" : ", ",
                         p.status.c_str(), p.best ? "  <- best" : "");
    }
  } else {
    ImGui::TextColored(kMuted,
                       "No run yet. Optimise runs the particle swarm (paper Sec. IV) for %d "
                       "iterations; then drag the knots on the torque plot, or change the "
                       "settings below and continue.",
                       iterations);
  }
  ImGui::PopTextWrapPos();
  const float reserved = 4.0f * ImGui::GetTextLineHeightWithSpacing();
  if (const float used = ImGui::GetCursorPosY() - status_top; used < reserved) {
    ImGui::Dummy(ImVec2(1.0f, reserved - used - ImGui::GetStyle().ItemSpacing.y));
  }
  if (!run.restart_reason.empty()) {
    ImGui::PushTextWrapPos(0.0f);
    ImGui::TextColored(kBad, "The swarm no longer fits the settings: %s.",
                       run.restart_reason.c_str());
    ImGui::PopTextWrapPos();
    if (wb.button("Restart")) wb.send(RunCommandKind::kOptimise, iterations);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("A new swarm with the new settings");
  }
  if (!run.error.empty()) {
    ImGui::PushTextWrapPos(0.0f);
    ImGui::TextColored(kBad, "Optimiser: %s", run.error.c_str());
    ImGui::PopTextWrapPos();
  }
  ImGui::Separator();
  note("Optimiser settings (edits apply from the next iteration)");
  fields.rows(wb, "optimizer.");
}

}  // namespace felis::workbench
