// The workbench's exports: the trajectory as CSV (felis simulate --csv's text), the dashboard or
// one view as PNG carrying the session (felis render's pictures), the animation (felis render
// --animate's frames, GIF or MP4), all through the safe writer.
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "felis/io/files.hpp"
#include "felis/problem.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/trajectory_csv.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/ui/snapshot.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

std::filesystem::path Workbench::export_suggestion(ExportKind kind, ui::View view) const {
  const std::filesystem::path& file = document_.path();
  const std::string stem = file.empty() ? std::string("session") : file.stem().string();
  std::string name;
  switch (kind) {
    case ExportKind::kTrajectoryCsv:
      name = stem + "-trajectory.csv";
      break;
    case ExportKind::kDashboardPng:
      name = stem + ".png";
      break;
    case ExportKind::kViewPng:
      name = stem + "-" + ui::to_string(view) + ".png";
      break;
    case ExportKind::kAnimation:
      name = stem + ".gif";
      break;
  }
  if (out_.confined()) return out_.root() / name;
  return file.empty() ? std::filesystem::path(name) : file.parent_path() / name;
}

void Workbench::export_to(ExportKind kind, const std::filesystem::path& path, ui::View view) {
  if (std::string why = out_.outside(path); !why.empty()) throw SessionError("", "", why);
  // Never over the session's own file (nor the picture it was opened from).
  io::Inputs inputs;
  if (!document_.path().empty()) {
    if (const auto id = io::file_id(document_.path())) inputs.push_back(*id);
  }
  switch (kind) {
    case ExportKind::kTrajectoryCsv:
      io::write_file(path, export_bytes(kind, view), inputs);
      break;
    case ExportKind::kDashboardPng:
    case ExportKind::kViewPng:
      io::check_output(path, inputs);  // refused before the picture is rendered
      io::write_file(path, export_bytes(kind, view), inputs);
      break;
    case ExportKind::kAnimation: {
      ui::AnimationOptions options;
      options.snapshot.view = ui::View::kDashboard;
      options.snapshot.state.camera = view_settings_.camera;
      options.snapshot.state.angle_unit = view_settings_.angle_unit;
      options.session = dump_session(session_with_run());
      ui::check_animation_output(path, inputs);
      ui::write_animation(renderer_, *view_, options, path, inputs);
      break;
    }
  }
  if (out_.confined()) written_.push_back(path);
}

std::string Workbench::export_bytes(ExportKind kind, ui::View view) {
  const Session& session = document_.session();
  switch (kind) {
    case ExportKind::kTrajectoryCsv: {
      const FlipProblem problem = make_problem(session);
      return trajectory_csv(problem.simulate(decision_vector(session)));
    }
    case ExportKind::kDashboardPng:
    case ExportKind::kViewPng: {
      ui::SnapshotOptions options;
      options.view = kind == ExportKind::kDashboardPng ? ui::View::kDashboard : view;
      options.state = dashboard_;  // the time, camera, angle unit and plot ranges shown
      options.state.torques = torque_plot_;
      options.state.time = view_settings_.time;
      options.state.camera = view_settings_.camera;
      options.state.angle_unit = view_settings_.angle_unit;
      const ui::Image image = ui::render_snapshot(renderer_, *view_, options);
      const std::vector<std::uint8_t> png = ui::encode_png(image, dump_session(session_with_run()));
      return {png.begin(), png.end()};
    }
    case ExportKind::kAnimation:
      break;
  }
  throw SessionError("", "", "an animation is written to a file, not sent as bytes");
}

void Workbench::run_pending_export() {
  if (!pending_export_) return;
  const auto [kind, path] = std::exchange(pending_export_, std::nullopt).value();
  try {
    export_to(kind, path, export_view_);
    status_ = "exported " + path.string();
  } catch (const SessionError& e) {
    status_ = std::string("could not export: ") + e.what();
    if (out_.confined()) write_error_ = e.what();
  }
}

void Workbench::pin_reference() {
  reference_ = std::make_shared<const ui::ViewModel>(*view_);
  char name[96];
  std::snprintf(name, sizeof name, "pinned J = %.5g", view_->evaluation.cost);
  reference_name_ = name;
  status_ = "reference: the result shown now (" + reference_name_ + ")";
}

void Workbench::load_reference(const std::filesystem::path& path) {
  check_read(path);
  const Session session = load_session(path);
  const FlipProblem problem = make_problem(session);
  std::vector<double> history = session.result ? session.result->history : std::vector<double>{};
  reference_ = std::make_shared<const ui::ViewModel>(
      ui::make_view_model(problem, decision_vector(session), std::move(history),
                          path.filename().string(), session.description));
  reference_name_ = path.filename().string();
  status_ = "reference: " + path.string();
}

void Workbench::reference_from_prompt(const std::filesystem::path& path) {
  try {
    load_reference(path);
  } catch (const SessionError& e) {
    status_ = std::string("could not load the reference: ") + e.what();
  }
}

void Workbench::clear_reference() {
  reference_.reset();
  reference_name_.clear();
}

}  // namespace felis::workbench
