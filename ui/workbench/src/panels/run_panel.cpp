// The Run tab: the optimiser's buttons, its progress and statistics, and its settings.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include "felis/polish_session.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/panels.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

void RunPanel::draw(Workbench& wb, Fields& fields) {
  const RunSnapshot& run = wb.run();
  const int iterations = wb.session().optimizer.iterations;
  if (!run.has_run()) {
    ImGui::PushTextWrapPos(0.0f);
    ImGui::TextColored(kMuted,
                       "Start here: Optimise runs the particle swarm (paper Sec. IV) for %d "
                       "iterations and shows the best motion live. Then drag the knots on the "
                       "torque plot, or change the settings below and continue.",
                       iterations);
    ImGui::PopTextWrapPos();
  }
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
  const float w = (ImGui::GetContentRegionAvail().x - 3 * ImGui::GetStyle().ItemSpacing.x) / 4;
  if (wb.button("Step 1", ImVec2(w, 0))) wb.send(RunCommandKind::kStep, 1);
  ImGui::SameLine();
  if (wb.button("Step 10", ImVec2(w, 0))) wb.send(RunCommandKind::kStep, 10);
  ImGui::SameLine();
  if (wb.button("Continue", ImVec2(w, 0))) wb.send(RunCommandKind::kStep, iterations);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("%d more iterations of the current swarm", iterations);
  }
  ImGui::SameLine();
  if (wb.button("Stop", ImVec2(w, 0), run.running)) wb.send(RunCommandKind::kStop);
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Stop after the iteration in progress (Esc)");
  }
  const float half = (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x) / 2;
  if (wb.button("Reset swarm", ImVec2(half, 0), run.has_run()))
    wb.send(RunCommandKind::kResetSwarm);
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Discard the swarm and its history; the knots stay");
  }
  ImGui::SameLine();
  if (wb.button("Seed swarm from knots", ImVec2(half, 0))) wb.send(RunCommandKind::kSeedFromKnots);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("A new swarm with particle 0 at the current knots (warm start)");
  }

  // Progress.
  const float fraction =
      run.goal > 0 ? static_cast<float>(run.done) / static_cast<float>(run.goal) : 0.0f;
  ImGui::ProgressBar(fraction, ImVec2(-FLT_MIN, 0), progress_text(run).c_str());
  if (run.has_run()) {
    ImGui::Text("iteration %d   best J = %.5g", run.iteration(), run.best_cost());
    std::int64_t evaluations = run.swarm() ? run.swarm()->evaluations : 0;
    for (const PolishState& p : run.state->polishes) evaluations += p.evaluations;
    // This run's rate over its whole time (evaluations ÷ seconds of this run); the totals below
    // include earlier runs of the session.
    ImGui::TextColored(kMuted, "this run: %lld evaluations in %.3g s, %.0f/s",
                       static_cast<long long>(run.run_evaluations), run.run_seconds,
                       run.evaluations_per_second);
    ImGui::TextColored(kMuted, "in all: %lld evaluations, %.3g s",
                       static_cast<long long>(evaluations), run.seconds);
    for (std::size_t k = 0; k < run.state->polishes.size(); ++k) {
      const PolishState& p = run.state->polishes[k];
      ImGui::TextColored(kMuted, "polish %zu: J = %.5g after %d rounds%s%s", k + 1, p.cost,
                         p.rounds, p.status.empty() ? "" : ", ", p.status.c_str());
    }
  } else {
    ImGui::TextColored(kMuted, "no run yet");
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
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextColored(kMuted, "Optimiser settings (edits apply from the next iteration)");
  ImGui::PopTextWrapPos();
  fields.rows(wb, "optimizer.");
}

}  // namespace felis::workbench
