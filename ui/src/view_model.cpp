// Building a view model: one simulation, one evaluation, dense samples for the figures.
#include "felis/ui/view_model.hpp"

#include <algorithm>
#include <cmath>

namespace felis::ui {

double ViewModel::end_time() const {
  return trajectory.time.empty() ? 0.0 : trajectory.time.back();
}

ViewModel make_view_model(const FlipProblem& problem, const Eigen::VectorXd& decision,
                          std::vector<double> cost_history, std::string title, std::string subtitle,
                          int samples) {
  ViewModel view;
  view.title = std::move(title);
  view.subtitle = std::move(subtitle);
  view.model = problem.model();
  view.settings = problem.settings();
  view.basis = problem.basis_ptr();
  view.decision = decision;
  view.trajectory = problem.simulate(decision);
  view.evaluation = problem.evaluate(decision);
  view.cost_history = std::move(cost_history);
  view.derivatives.reserve(view.trajectory.states.size());
  for (std::size_t i = 0; i < view.trajectory.states.size(); ++i) {
    view.derivatives.push_back(
        tksm_rhs(view.model, view.trajectory.states[i], view.trajectory.inputs[i]));
  }

  samples = std::max(samples, 2);
  const double end = view.end_time();
  for (int k = 0; k < samples; ++k) {
    const double t = end * k / (samples - 1);
    view.time.push_back(t);
    const Input u = view.basis->evaluate(decision, t);
    for (int j = 0; j < kInputDim; ++j) view.torques[static_cast<std::size_t>(j)].push_back(u[j]);
    const State x = state_at(view, t);
    for (int i = 0; i < kStateDim; ++i) view.states[static_cast<std::size_t>(i)].push_back(x[i]);
  }
  if (const auto* spline = dynamic_cast<const CubicSplineBasis*>(view.basis.get())) {
    const int n = spline->coefficients_per_input();
    for (int k = 0; k <= spline->intervals(); ++k) view.knot_times.push_back(spline->knot_time(k));
    for (int j = 0; j < kInputDim; ++j) {
      const Eigen::VectorXd knots = spline->stored_values(decision.segment(j * n, n));
      view.knot_values[static_cast<std::size_t>(j)].assign(knots.data(),
                                                           knots.data() + knots.size());
    }
  }
  return view;
}

State state_at(const ViewModel& view, double t) {
  const std::vector<double>& times = view.trajectory.time;
  if (times.empty()) return view.settings.initial;
  if (t <= times.front()) return view.trajectory.states.front();
  if (t >= times.back()) return view.trajectory.states.back();
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t i = static_cast<std::size_t>(std::distance(times.begin(), it)) - 1;
  const double h = times[i + 1] - times[i];
  const double s = (t - times[i]) / h;
  const double s2 = s * s;
  const double s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * view.trajectory.states[i] +
         (s3 - 2 * s2 + s) * h * view.derivatives[i] +
         (-2 * s3 + 3 * s2) * view.trajectory.states[i + 1] +
         (s3 - s2) * h * view.derivatives[i + 1];
}

}  // namespace felis::ui
