// What the views draw, as plain data: a problem's settings, the controls, the simulated motion with
// its evaluation, the optimiser's history, and the dense samples the figures plot. Built once per
// result; drawing never simulates.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "felis/controls.hpp"
#include "felis/integrate.hpp"
#include "felis/model.hpp"
#include "felis/problem.hpp"

namespace felis::ui {

struct ConvergenceFigureCache;  // dashboard.cpp

struct ViewModel {
  std::string title;     // e.g. the session's file name
  std::string subtitle;  // e.g. its description
  ModelParams model;
  ProblemSettings settings;
  std::shared_ptr<const ControlBasis> basis;
  Eigen::VectorXd decision;
  Trajectory trajectory;           // RK4 at ΔT (or the problem's integrator)
  std::vector<State> derivatives;  // ẋ at every trajectory sample, for Hermite interpolation
  Evaluation evaluation;
  std::vector<double> cost_history;  // best J after the initialisation and each iteration
  // pso+polish, polish: best J at the polish's start and after each round, drawn on the same axis
  // after the PSO's iterations (one round a step).
  std::vector<double> polish_history;
  double reference_cost = 0.0;  // a J to compare with (the paper's 64.81), 0 for none
  // The J of the stored run's best point when the controls shown are not that point (knots
  // edited after the run), said beside the headline J; NaN when they are, or without a run.
  double run_best_cost = std::numeric_limits<double>::quiet_NaN();

  // Dense samples for the plots: `time` spans [0, end of the trajectory].
  std::vector<double> time;
  std::array<std::vector<double>, kInputDim> torques;
  std::array<std::vector<double>, kStateDim> states;
  std::vector<double> knot_times;  // spline only
  std::array<std::vector<double>, kInputDim> knot_values;

  // convergence_figure() of this view, made on first use and kept while cost_history and
  // reference_cost stay as they were (a 400,000-iteration history took 45 ms a frame to copy).
  mutable std::shared_ptr<const ConvergenceFigureCache> convergence_cache;

  [[nodiscard]] double duration() const { return settings.duration; }
  // Last time the motion is known (T, or the instant it left the domain).
  [[nodiscard]] double end_time() const;
};

// Simulates and evaluates decision on problem and samples the figures (`samples` points in time).
ViewModel make_view_model(const FlipProblem& problem, const Eigen::VectorXd& decision,
                          std::vector<double> cost_history = {}, std::string title = {},
                          std::string subtitle = {}, int samples = 241);

// x(t) by cubic Hermite interpolation between the trajectory's samples (t clamped to the motion).
State state_at(const ViewModel& view, double t);

// The engine's one definition of landed (felis/problem.hpp: landing) for the motion shown.
inline bool landed(const ViewModel& view) {
  return landing(view.evaluation).landed;
}

}  // namespace felis::ui
