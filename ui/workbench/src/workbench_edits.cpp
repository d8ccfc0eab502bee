// The workbench's edits (settings, knots typed or dragged, coefficients), undo and redo, and its
// link to the optimiser runner: every change goes through the document (document.hpp's rules).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>

#include "felis/session/parameters.hpp"
#include "felis/session/session.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

namespace {

// What undo names a knot edit: "u2 knot 3 = 1.5".
std::string knot_edit_label(int input, int knot, double value) {
  std::string label = "u";
  label += std::to_string(input + 1);
  label += " knot ";
  label += std::to_string(knot);
  label += " = ";
  label += format_value(value);
  return label;
}

}  // namespace

double Workbench::torque_drag_step() const {
  const ui::PlotState& s = torque_plot_;
  const float h = s.area_max.y - s.area_min.y;
  if (!(h > 0.0f)) return 0.1;
  // The smallest 1-2-5 step not finer than a pixel (ImGui moves the mouse in whole pixels).
  const double pixel = (s.y_max - s.y_min) / h;
  const double decade = std::pow(10.0, std::floor(std::log10(std::max(pixel, 1e-9))));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * decade >= pixel) return m * decade;
  }
  return 10.0 * decade;
}

std::optional<float> Workbench::torque_plot_y(double value) const {
  const ui::PlotState& s = torque_plot_;
  const float h = s.area_max.y - s.area_min.y;
  if (!(h > 0.0f)) return std::nullopt;
  const double range = std::max(s.y_max - s.y_min, 1e-12);
  return s.area_max.y - static_cast<float>((value - s.y_min) / range) * h;
}

// [SECTION] Edits and undo

void Workbench::commit(const Session& edited, const std::string& what) {
  document_.commit(edited, current_run(), what);
  runner_->update_session(document_.session());
  view_dirty_ = true;
}

RunRecord Workbench::current_run() const {
  const RunSnapshot& run = *snapshot_;
  if (!run.has_run()) return {};
  return RunRecord{run.state, run.seconds};
}

void Workbench::end_run() {
  if (!runner_->idle()) {
    send(RunCommandKind::kStop);
    runner_->wait_idle(30.0);
  }
  // Also a run that ended since this frame took up the runner's snapshot: its outcome becomes a
  // state before undo or redo moves away from it.
  sync_now_ = true;
  sync_with_runner();
}

void Workbench::stop_run_for_knot_edit() {
  if (!snapshot_->running) return;
  end_run();
  status_ =
      "the run was stopped: a knot edit ends it (its result is kept: Undo goes back to it, "
      "Continue goes on from its swarm)";
}

void Workbench::load_run(RunCommand load) {
  runner_->send(std::move(load));
  // The knots shown stay the caller's, even where they differ from the loaded swarm's best.
  ignore_best_until_ = runner_->commands_sent();
  runner_->wait_idle(10.0);
  snapshot_ = runner_->snapshot();
  applied_best_revision_ = snapshot_->best_revision;
  was_running_ = false;
}

void Workbench::show_state(const DocumentState& state) {
  runner_->update_session(state.session);
  if (!state.run.same_as(current_run())) {
    // The state's run goes back into the runner (the swarm to continue from, its history), with
    // the state's knots shown, not the swarm's best.
    RunCommand load;
    load.kind = RunCommandKind::kLoad;
    if (state.run.state) load.state = *state.run.state;
    load.seconds = state.run.seconds;
    load_run(std::move(load));
  }
  dragging_knot_.reset();
  view_dirty_ = true;
  edit_error_.clear();
}

bool Workbench::set_parameter(const Parameter& parameter, const ParameterValue& value) {
  if (const auto problem = check_value(parameter, value)) {
    edit_error_ = parameter.key + ": " + *problem;
    return false;
  }
  if (format_value(parameter.get(document_.session())) == format_value(value)) {
    edit_error_.clear();
    return true;
  }
  Session edited = document_.session();
  try {
    parameter.set(edited, value);
    validate_session(edited);
  } catch (const SessionError& e) {
    edit_error_ = parameter.key + ": " + (e.path().empty() ? "" : e.path() + ": ") + e.message();
    return false;
  } catch (const std::exception& e) {
    edit_error_ = parameter.key + ": " + e.what();
    return false;
  }
  edit_error_.clear();
  commit(edited, parameter.key + " = " + format_value(value));
  return true;
}

bool Workbench::set_knot(int input, int knot, double value) {
  const ControlsConfig& c = document_.session().controls;
  if (c.basis != BasisKind::kSpline) {
    edit_error_ = "the controls are a Fourier series: knots exist only for splines";
    return false;
  }
  if (input < 0 || input >= kInputDim || knot < 0 || knot > c.intervals) {
    edit_error_ = "no knot " + std::to_string(knot) + " of input u" + std::to_string(input + 1);
    return false;
  }
  if (c.zero_ends && (knot == 0 || knot == c.intervals)) {
    edit_error_ = "knot " + std::to_string(knot) + " is fixed at 0 (controls.zero_ends)";
    return false;
  }
  if (!std::isfinite(value)) {
    edit_error_ = "a knot value must be a finite number";
    return false;
  }
  commit_coefficient(input, knot, value, knot_edit_label(input, knot, value));
  return true;
}

bool Workbench::set_coefficient(int input, int index, double value) {
  const ControlsConfig& c = document_.session().controls;
  if (c.basis == BasisKind::kSpline) return set_knot(input, index, value);
  if (input < 0 || input >= kInputDim || index < 0 || index >= c.values_per_input() ||
      !std::isfinite(value)) {
    edit_error_ = "no Fourier coefficient " + std::to_string(index) + " of u" +
                  std::to_string(input + 1) + ", or the value is not finite";
    return false;
  }
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "u" + std::string.
  std::string what = "u";
  what += std::to_string(input + 1);
  what += " coefficient ";
  what += std::to_string(index);
  commit_coefficient(input, index, value, std::move(what));
  return true;
}

void Workbench::commit_coefficient(int input, int index, double value, std::string what) {
  stop_run_for_knot_edit();
  Session edited = document_.session();
  edited.controls.coefficients[static_cast<std::size_t>(input)][static_cast<std::size_t>(index)] =
      value;
  edit_error_.clear();
  commit(edited, what);
}

void Workbench::begin_knot_drag(int input, int knot) {
  stop_run_for_knot_edit();
  dragging_knot_ = std::make_pair(input, knot);
  drag_start_ = document_.session();
}

void Workbench::drag_knot_to(double value) {
  if (!dragging_knot_) return;
  const auto [input, knot] = *dragging_knot_;
  document_.live()
      .controls.coefficients[static_cast<std::size_t>(input)][static_cast<std::size_t>(knot)] =
      value;
  view_dirty_ = true;
}

void Workbench::end_knot_drag() {
  if (!dragging_knot_) return;
  const auto [input, knot] = *dragging_knot_;
  const Session edited = document_.session();
  document_.revert_live();
  dragging_knot_.reset();
  if (edited.controls.coefficients == drag_start_.controls.coefficients) {
    view_dirty_ = true;
    return;
  }
  const double value =
      edited.controls.coefficients[static_cast<std::size_t>(input)][static_cast<std::size_t>(knot)];
  commit(edited, knot_edit_label(input, knot, value));
}

void Workbench::undo() {
  end_run();
  if (!document_.can_undo()) return;
  show_state(document_.undo());
}

void Workbench::redo() {
  end_run();
  if (!document_.can_redo()) return;
  show_state(document_.redo());
}

void Workbench::send(RunCommandKind kind, int iterations) {
  runner_->update_session(document_.session());  // a warm start uses the knots as they are now
  RunCommand command;
  command.kind = kind;
  command.iterations = iterations;
  if (kind == RunCommandKind::kSeedFromKnots)
    command.decision = decision_vector(document_.session());
  runner_->send(std::move(command));
}

void Workbench::sync_with_runner() {
  std::shared_ptr<const RunSnapshot> next = runner_->snapshot();
  if (next == snapshot_) return;
  // While a run goes on, its progress is taken up at most kLiveInterval apart: a fast optimiser
  // publishes a snapshot for nearly every frame, and each means simulating the best again and
  // drawing the 3D view and every plot anew. Its start and its end are taken up at once.
  const auto now = std::chrono::steady_clock::now();
  if (snapshot_ && snapshot_->running && next->running && !sync_now_ &&
      now - last_sync_ < kLiveInterval) {
    return;
  }
  last_sync_ = now;
  sync_now_ = false;
  snapshot_ = std::move(next);
  const RunSnapshot& run = *snapshot_;
  if (run.best_revision != applied_best_revision_) {
    applied_best_revision_ = run.best_revision;
    if (run.commands_done > ignore_best_until_ && run.has_run() && run.restart_reason.empty() &&
        run.best_decision.size() == decision_vector(document_.session()).size() &&
        !dragging_knot_) {
      set_decision_vector(document_.live(), run.best_decision);
    }
  }
  // The run's outcome is a state of its own (document.hpp): undo goes back to before it, redo
  // brings it back.
  // A fast run can start and end between two frames: what counts is a stopped run that is not
  // the current state's (nor one just loaded from a file or a state).
  if (!run.running && run.has_run() && run.restart_reason.empty() &&
      run.commands_done > ignore_best_until_ && !current_run().same_as(document_.current().run)) {
    char what[96];
    std::snprintf(what, sizeof what, "optimisation to iteration %d, J = %.6g", run.iteration(),
                  run.best.cost);
    document_.record_run(document_.session(), current_run(), what);
  }
  if (run.has_run()) loaded_history_.clear();
  was_running_ = run.running;
  view_dirty_ = true;
}

void Workbench::rebuild_view() {
  view_dirty_ = false;
  ++view_revision_;
  const FlipProblem problem = make_problem(document_.session());
  std::vector<double> history =
      snapshot_ && snapshot_->swarm() ? snapshot_->swarm()->history
      : snapshot_ && snapshot_->state && !snapshot_->state->mlsl.empty()
          ? snapshot_->state->mlsl.history  // mlsl: the best J after each unit
          : loaded_history_;
  std::string title =
      document_.path().empty() ? "unsaved session" : document_.path().filename().string();
  view_ = std::make_unique<ui::ViewModel>(
      ui::make_view_model(problem, decision_vector(document_.session()), std::move(history),
                          std::move(title), document_.session().description));
  view_->reference_cost = is_table_one(document_.session()) ? kPaperCost : 0.0;
  if (snapshot_ && snapshot_->has_run() && snapshot_->restart_reason.empty() &&
      snapshot_->best_decision.size() == view_->decision.size()) {
    if (snapshot_->best_decision != view_->decision) view_->run_best_cost = snapshot_->best.cost;
  }
  if (snapshot_ && snapshot_->state) {
    view_->polish_history =
        polish_cost_history(*snapshot_->state, document_.session().optimizer.polish.algorithm);
  }
  if (!dragging_knot_) {
    // New data refits each plot, except one whose range the user chose (zoomed, panned, typed).
    for (ui::PlotState* plot : {&torque_plot_, &dashboard_.angles, &dashboard_.euler,
                                &dashboard_.rates, &dashboard_.convergence}) {
      if (!plot->user_range) plot->fit = true;
    }
  }
}

}  // namespace felis::workbench
