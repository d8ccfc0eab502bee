// The views: figure specs from a view model, the 3D view with its overlays, the summary and the
// dashboard layout.
//
// [SECTION] Names and formatting
// [SECTION] Figures
// [SECTION] 3D view
// [SECTION] Summary and terminal state
// [SECTION] Layout
#include "felis/ui/dashboard.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <stdexcept>

#include "felis/geometry.hpp"
#include "felis/ui/renderer.hpp"

namespace felis::ui {
namespace {

// [SECTION] Names and formatting

constexpr std::array<View, 7> kViews = {View::kDashboard,  View::kRobot, View::kTorques,
                                        View::kAngles,     View::kEuler, View::kRates,
                                        View::kConvergence};

std::string printf_string(const char* format, double value) {
  char text[96];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// An angle (or a rate when rate is set) in the chosen unit.
std::string angle_text(double value, AngleUnit unit, bool rate = false) {
  if (unit == AngleUnit::kDegrees) {
    return printf_string(rate ? "%.1f°/s" : "%.1f°", value * 180.0 / kPi);
  }
  return printf_string("%.3f", value);
}

std::string state_value_text(int i, double value, AngleUnit unit) {
  return angle_text(value, unit, i >= kBendRate);
}

// Same target value for several states: one marker labelled "θ1, θ2 target" (grey when shared).
void add_target(PlotSpec& spec, std::vector<std::string>& names, double value,
                const std::string& name, ImU32 colour) {
  for (std::size_t k = 0; k < spec.targets.size(); ++k) {
    PlotTarget& t = spec.targets[k];
    if (std::abs(t.value - value) < 1e-12) {
      names[k] += ", " + name;
      t.label = names[k] + " target";
      t.colour = IM_COL32(90, 90, 100, 255);
      return;
    }
  }
  names.push_back(name);
  spec.targets.push_back({value, name + " target", colour});
}

PlotSeries series(const std::string& label, const std::vector<double>& x,
                  const std::vector<double>& y, ImU32 colour) {
  PlotSeries s;
  s.label = label;
  s.x = x;
  s.y = y;
  s.colour = colour;
  return s;
}

PlotSpec state_figure(const ViewModel& view, const std::string& title, std::array<int, 3> states,
                      std::array<ImU32, 3> colours, ValueFormat format, AngleUnit unit,
                      const std::string& y_label) {
  PlotSpec spec;
  spec.title = title;
  spec.x_label = "t [s]";
  spec.y_label = y_label;
  spec.y_format = format;
  spec.angle_unit = unit;
  for (std::size_t k = 0; k < 3; ++k) {
    const int i = states[k];
    spec.series.push_back(series(kStateLabels[static_cast<std::size_t>(i)], view.time,
                                 view.states[static_cast<std::size_t>(i)], colours[k]));
  }
  std::vector<std::string> names;
  for (std::size_t k = 0; k < 3; ++k) {
    const int i = states[k];
    add_target(spec, names, view.settings.target[i], kStateLabels[static_cast<std::size_t>(i)],
               colours[k]);
  }
  return spec;
}

}  // namespace

const char* to_string(View view) {
  switch (view) {
    case View::kDashboard:
      return "dashboard";
    case View::kRobot:
      return "robot";
    case View::kTorques:
      return "torques";
    case View::kAngles:
      return "angles";
    case View::kEuler:
      return "euler";
    case View::kRates:
      return "rates";
    case View::kConvergence:
      return "convergence";
  }
  return "dashboard";
}

View parse_view(const std::string& name) {
  for (View v : kViews) {
    if (name == to_string(v)) return v;
  }
  throw std::invalid_argument(
      "view must be dashboard, robot, torques, angles, euler, rates or convergence, got '" + name +
      "'");
}

double shown_time(const ViewModel& view, const DashboardState& state) {
  return state.time < 0.0 ? view.end_time() : std::min(state.time, view.end_time());
}

// [SECTION] Figures

PlotSpec torque_figure(const ViewModel& view) {
  PlotSpec spec;
  spec.title = "Fig. 2  torques u(t)";
  spec.x_label = "t [s]";
  spec.y_label = "N·m";
  const std::array<const char*, 3> names = {"u1 (ψ)", "u2 (θ1)", "u3 (θ2)"};
  const std::array<ImU32, 3> colours = {kBendColour, kFrontColour, kRearColour};
  for (std::size_t j = 0; j < 3; ++j) {
    spec.series.push_back(series(names[j], view.time, view.torques[j], colours[j]));
  }
  for (std::size_t j = 0; j < 3; ++j) {
    if (view.knot_times.empty()) break;
    PlotSeries knots = series("", view.knot_times, view.knot_values[j], colours[j]);
    knots.line = false;
    knots.markers = true;
    knots.in_legend = false;
    knots.shown_with = names[j];  // hidden with its curve
    spec.series.push_back(std::move(knots));
  }
  return spec;
}

PlotSpec angle_figure(const ViewModel& view, AngleUnit unit) {
  return state_figure(view, "Fig. 3  bend ψ and twists θ1, θ2", {kBend, kTwistFront, kTwistRear},
                      {kBendColour, kFrontColour, kRearColour}, ValueFormat::kAngle, unit,
                      unit == AngleUnit::kDegrees ? "deg" : "rad");
}

PlotSpec euler_figure(const ViewModel& view, AngleUnit unit) {
  return state_figure(view, "Fig. 4  orientation χ1, χ2, χ3", {kEuler1, kEuler2, kEuler3},
                      {kEulerColours[0], kEulerColours[1], kEulerColours[2]}, ValueFormat::kAngle,
                      unit, unit == AngleUnit::kDegrees ? "deg" : "rad");
}

PlotSpec rate_figure(const ViewModel& view, AngleUnit unit) {
  const bool degrees = unit == AngleUnit::kDegrees;
  return state_figure(
      view, "Fig. 5  rates dψ/dt, dφ1/dt, dφ2/dt", {kBendRate, kMeanTwistRate, kDiffTwistRate},
      {kRateColours[0], kRateColours[1], kRateColours[2]},
      degrees ? ValueFormat::kAngle : ValueFormat::kNumber, unit, degrees ? "deg/s" : "rad/s");
}

struct ConvergenceFigureCache {
  const double* history = nullptr;  // what it was made from
  std::size_t size = 0;
  double last = 0.0;
  std::vector<double> polish;
  double reference = 0.0;
  double shown = 0.0;  // J of the controls shown
  PlotSpec spec;
};

namespace {

PlotSpec make_convergence_figure(const ViewModel& view) {
  PlotSpec spec;
  spec.title = "best J per iteration";
  spec.x_label = "iteration";
  spec.x_whole = true;
  spec.y_scale = AxisScale::kLog;
  spec.note = "no optimisation history in this session";
  if (!view.cost_history.empty()) {
    PlotSeries s;
    s.label = "best J";
    s.colour = kCostColour;
    s.x.resize(view.cost_history.size());
    for (std::size_t i = 0; i < s.x.size(); ++i) s.x[i] = static_cast<double>(i);
    s.y = view.cost_history;
    spec.series.push_back(std::move(s));
  }
  if (!view.polish_history.empty()) {
    // The polish goes on where the PSO ended (its start is the PSO's best, or the controls).
    PlotSeries s;
    s.label = "polish";
    s.colour = kFrontColour;
    const double first =
        view.cost_history.empty() ? 0.0 : static_cast<double>(view.cost_history.size() - 1);
    for (std::size_t r = 0; r < view.polish_history.size(); ++r) {
      s.x.push_back(first + static_cast<double>(r));
      s.y.push_back(view.polish_history[r]);
    }
    s.markers = true;
    spec.series.push_back(std::move(s));
    spec.x_label = view.cost_history.empty() ? "polish round" : "iteration, then polish round";
  }
  if (view.reference_cost > 0.0) {
    spec.targets.push_back({view.reference_cost,
                            printf_string("paper J = %.2f", view.reference_cost),
                            IM_COL32(200, 60, 40, 255)});
  }
  // The curve is the run's record; when the controls shown are not where it ended (knots or
  // settings edited after the run) their J is marked, so the plot does not end at a number the
  // headline contradicts.
  const std::vector<double>& ends =
      view.polish_history.empty() ? view.cost_history : view.polish_history;
  const double shown = view.evaluation.cost;
  if (!ends.empty() && std::isfinite(shown) && shown > 0.0 &&
      std::abs(ends.back() - shown) > 1e-9 * std::max(std::abs(shown), 1.0)) {
    spec.targets.push_back(
        {shown, printf_string("knots shown: J = %.4g", shown), IM_COL32(90, 90, 100, 255)});
  }
  return spec;
}

}  // namespace

const PlotSpec& convergence_figure(const ViewModel& view) {
  const ConvergenceFigureCache* cache = view.convergence_cache.get();
  const std::vector<double>& history = view.cost_history;
  if (cache == nullptr || cache->history != history.data() || cache->size != history.size() ||
      (!history.empty() && cache->last != history.back()) || cache->polish != view.polish_history ||
      cache->reference != view.reference_cost || cache->shown != view.evaluation.cost) {
    auto made = std::make_shared<ConvergenceFigureCache>();
    made->history = history.data();
    made->size = history.size();
    made->last = history.empty() ? 0.0 : history.back();
    made->reference = view.reference_cost;
    made->shown = view.evaluation.cost;
    made->polish = view.polish_history;
    made->spec = make_convergence_figure(view);
    view.convergence_cache = std::move(made);
  }
  return view.convergence_cache->spec;
}

// [SECTION] 3D view

void add_reference(PlotSpec& figure, const PlotSpec& reference) {
  PlotSeries entry;
  entry.label = "reference";
  entry.colour = IM_COL32(120, 120, 130, 160);
  entry.thickness = 1.5f;
  figure.series.push_back(entry);
  for (const PlotSeries& s : reference.series) {
    if (s.markers || s.x.empty()) continue;
    PlotSeries ghost = s;
    ghost.label.clear();
    ghost.in_legend = false;
    ghost.shown_with = "reference";
    ghost.colour = (s.colour & 0x00FFFFFFu) | (IM_COL32(0, 0, 0, 110) & 0xFF000000u);
    ghost.thickness = 1.5f;
    figure.series.push_back(std::move(ghost));
  }
}

PlotSpec figure(View which, const ViewModel& view, const DashboardState& state) {
  const auto make = [&](const ViewModel& v) {
    switch (which) {
      case View::kAngles:
        return angle_figure(v, state.angle_unit);
      case View::kEuler:
        return euler_figure(v, state.angle_unit);
      case View::kRates:
        return rate_figure(v, state.angle_unit);
      case View::kConvergence:
        return convergence_figure(v);
      default:
        return torque_figure(v);
    }
  };
  PlotSpec spec = make(view);
  if (state.reference != nullptr) add_reference(spec, make(*state.reference));
  return spec;
}

void draw_convergence_plot(const ViewModel& view, DashboardState& state, ImVec2 size,
                           LayerCache* cache) {
  // Without a reference the cached figure is drawn as it is (no copy of a long history).
  if (state.reference == nullptr) {
    draw_plot("convergence", convergence_figure(view), state.convergence, size, nullptr, cache);
  } else {
    draw_plot("convergence", figure(View::kConvergence, view, state), state.convergence, size,
              nullptr, cache);
  }
}

SceneSpec scene_for(const ViewModel& view, const DashboardState& state, double aspect) {
  SceneSpec spec;
  const BodyDimensions dims = dimensions_for(view.model);
  spec.half_length = dims.half_length;
  spec.radius = dims.radius;
  spec.camera = state.camera;
  if (state.ghosts >= 2) {
    // The default view frames a strip seen along the spine; a camera the user moved is kept.
    const Camera base =
        state.camera == Camera{} ? camera_preset(CameraPreset::kStrip) : state.camera;
    const int k = state.ghosts;
    const double spacing = 3.2 * dims.half_length + 2.0 * dims.radius;
    for (int i = 0; i < k; ++i) {
      ScenePose pose;
      const double t = view.end_time() * i / (k - 1);
      pose.state = state_at(view, t);
      // Camera right is −x from the default ghost camera: time runs left to right.
      pose.offset = Eigen::Vector3d(-(i - (k - 1) / 2.0) * spacing, 0.0, 0.0);
      pose.fade = 0.0f;
      spec.poses.push_back(pose);
    }
    spec.camera = frame_poses(base, spec.poses, aspect);
    spec.axes_position = Eigen::Vector2d(spec.poses.front().offset.x() + spacing * 0.5, -5.0);
  } else {
    ScenePose pose;
    pose.state = state_at(view, shown_time(view, state));
    spec.poses.push_back(pose);
    if (state.reference != nullptr) {
      // The reference at the same instant, faded, beside the robot; the camera looks between.
      ScenePose ghost;
      ghost.state = state_at(*state.reference,
                             std::clamp(shown_time(view, state), 0.0, state.reference->end_time()));
      ghost.offset = Eigen::Vector3d(0.0, 3.2 * dims.half_length + 2.0 * dims.radius, 0.0);
      ghost.fade = 0.6f;
      spec.poses.push_back(ghost);
      spec.camera.target += ghost.offset / 2.0;
    }
  }
  if (state.follow) {
    for (ScenePose& pose : spec.poses) {
      for (int i : {kEuler1, kEuler2, kEuler3}) pose.state[i] = 0.0;
    }
  }
  return spec;
}

std::string fit_number(double value, float room) {
  char shortest[64];
  const auto written = std::to_chars(shortest, shortest + sizeof shortest - 1, value);
  *written.ptr = '\0';
  if (ImGui::CalcTextSize(shortest).x <= room) return shortest;
  for (int digits = 16; digits >= 1; --digits) {
    char text[64];
    std::snprintf(text, sizeof text, "%.*g", digits, value);
    if (ImGui::CalcTextSize(text).x <= room) return text;
  }
  char text[64];
  std::snprintf(text, sizeof text, "%.0e", value);
  return text;
}

std::string fit_text(const std::string& text, float width) {
  // One line: a description's first line break ends what the heading has room for.
  const std::string line = text.substr(0, text.find('\n'));
  if (line.size() == text.size() && ImGui::CalcTextSize(text.c_str()).x <= width) return text;
  // One pass: the font stops measuring where the width (less the ellipsis) runs out, on a
  // character boundary — cutting a character at a time and measuring again was quadratic (a
  // 50 KB description took 17 s a frame).
  ImFont* font = ImGui::GetFont();
  const float room = std::max(0.0f, width - ImGui::CalcTextSize("…").x);
  const char* end = line.c_str();
  font->CalcTextSizeA(ImGui::GetFontSize(), room, 0.0f, line.c_str(), line.c_str() + line.size(),
                      &end);
  return std::string(line.c_str(), end) + "…";
}

namespace {

ImTextureID texture_id(unsigned texture) {
  return reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(texture));
}

ImVec2 to_screen(const ImVec2& origin, const Eigen::Vector2f& p) {
  return ImVec2(origin.x + p.x(), origin.y + p.y());
}

void text_with_halo(ImDrawList* draw, ImVec2 p, ImU32 colour, const char* text) {
  const ImVec2 size = ImGui::CalcTextSize(text);
  draw->AddRectFilled(ImVec2(p.x - 3, p.y - 1), ImVec2(p.x + size.x + 3, p.y + size.y + 1),
                      IM_COL32(255, 255, 255, 190), 3.0f);
  draw->AddText(p, colour, text);
}

// "feet up", "feet down" or "turning", from the legs' world direction (world z is up): the pose
// at the instant shown, not the verdict on x(T) ("landed" is landing(), felis/problem.hpp), so
// the word is not used here.
const char* posture(const State& x, double half_length) {
  const RobotPose pose = robot_pose(x, half_length);
  const double up = 0.5 * (pose.bodies[0].legs.z() + pose.bodies[1].legs.z());
  if (up > 0.7) return "upside down: feet up";
  if (up < -0.7) return "feet down";
  return "turning over";
}

// Moves the camera's target in the view plane by a mouse move of (dx, dy) pixels on a view of
// `height` pixels, so that the scene follows the mouse at the target's depth.
void pan(Camera& camera, float dx, float dy, int height) {
  const double per_pixel =
      2.0 * camera.distance * std::tan(camera.field_of_view / 2.0) / std::max(1, height);
  const Eigen::Vector3d right(-std::sin(camera.yaw), std::cos(camera.yaw), 0.0);
  const Eigen::Vector3d up(-std::sin(camera.pitch) * std::cos(camera.yaw),
                           -std::sin(camera.pitch) * std::sin(camera.yaw), std::cos(camera.pitch));
  camera.target += per_pixel * (-static_cast<double>(dx) * right + static_cast<double>(dy) * up);
}

// The 3D view into render slot `slot`. Compact: a strip of small poses inside the dashboard, with
// only the instants labelled.
void draw_robot(Renderer& renderer, const ViewModel& view, DashboardState& state, ImVec2 size,
                int slot = 0, bool compact = false) {
  const int w = std::max(16, static_cast<int>(size.x));
  const int h = std::max(16, static_cast<int>(size.y));
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  if (state.interactive && !compact) {
    ImGui::InvisibleButton("robot_view", ImVec2(static_cast<float>(w), static_cast<float>(h)),
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                               ImGuiButtonFlags_MouseButtonMiddle);
    const ImGuiIO& io = ImGui::GetIO();
    if (ImGui::IsItemActive() && ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
      state.camera.yaw -= io.MouseDelta.x * 0.01;
      state.camera.pitch = std::clamp(state.camera.pitch + io.MouseDelta.y * 0.01, -1.5, 1.5);
    }
    // The right (or middle) button pans: the point under the mouse follows it.
    if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
                                  ImGui::IsMouseDragging(ImGuiMouseButton_Middle))) {
      pan(state.camera, io.MouseDelta.x, io.MouseDelta.y, h);
    }
    if (ImGui::IsItemHovered() && io.MouseWheel != 0.0f) {
      state.camera.distance = std::clamp(
          state.camera.distance * std::pow(0.9, static_cast<double>(io.MouseWheel)), 5.0, 300.0);
    }
    ImGui::SetCursorScreenPos(origin);
  }
  SceneSpec spec = scene_for(view, state, static_cast<double>(w) / h);
  spec.axes = false;  // the gizmo below shows them
  spec.coarse = compact;
  const SceneView scene = renderer.scene().render(slot, spec, w, h);
  ImGui::Image(texture_id(scene.texture), ImVec2(static_cast<float>(w), static_cast<float>(h)),
               ImVec2(0, 1), ImVec2(1, 0));
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImU32 ink = IM_COL32(25, 28, 35, 255);
  const float line_h = ImGui::GetTextLineHeightWithSpacing();

  // The world axes as a small gizmo in the bottom right corner, turned with the camera: drawn in
  // the scene at the world origin, they stood over the robot whenever it passed there.
  if (!compact && w >= 120 && h >= 120) {
    const float arm = h < 260 ? 14.0f : 22.0f;  // smaller in a small view
    const ImVec2 centre(origin.x + static_cast<float>(w) - arm - 16.0f,
                        origin.y + static_cast<float>(h) - arm - 14.0f);
    const auto base = project(scene, spec.camera.target);
    const char* axis_names[3] = {"x", "y", "z"};
    const ImU32 axis_colours[3] = {IM_COL32(205, 45, 45, 255), IM_COL32(40, 150, 60, 255),
                                   IM_COL32(45, 70, 220, 255)};
    draw->AddCircleFilled(centre, arm + 10.0f, IM_COL32(255, 255, 255, 150), 24);
    // Each axis a metre from the camera's target, as it appears: the longest is the arm, the
    // others in proportion (an axis pointing at the eye is short).
    Eigen::Vector2f d[3];
    float longest = 0.0f;
    for (int a = 0; a < 3 && base; ++a) {
      Eigen::Vector3d tip = spec.camera.target;
      tip[a] += 1.0;
      const auto p = project(scene, tip);
      d[a] = p ? Eigen::Vector2f(*p - *base) : Eigen::Vector2f::Zero();
      longest = std::max(longest, d[a].norm());
    }
    for (int a = 0; a < 3 && longest > 0.0f; ++a) {
      const Eigen::Vector2f v = d[a] * (arm / longest);
      const ImVec2 end(centre.x + v.x(), centre.y + v.y());
      draw->AddLine(centre, end, axis_colours[a], 2.5f);
      draw->AddCircleFilled(end, 3.0f, axis_colours[a]);
      text_with_halo(draw, ImVec2(end.x + (v.x() >= 0 ? 3.0f : -10.0f), end.y - 8.0f), ink,
                     axis_names[a]);
    }
  }

  ImVec2 cursor(origin.x + 8.0f, origin.y + 6.0f);
  float hint_left = origin.x + 8.0f;  // where the top line's text ends
  if (state.ghosts >= 2) {
    for (std::size_t i = 0; i < spec.poses.size(); ++i) {
      const double t =
          view.end_time() * static_cast<double>(i) / static_cast<double>(spec.poses.size() - 1);
      const Eigen::Vector3d below = spec.poses[i].offset + Eigen::Vector3d(0.0, 0.0, -5.5);
      if (const auto p = project(scene, below)) {
        const std::string label = printf_string(compact ? "%.2f s" : "t = %.2f s", t);
        const float tw = ImGui::CalcTextSize(label.c_str()).x;
        text_with_halo(draw, to_screen(origin, *p + Eigen::Vector2f(-tw / 2, 0.0f)), ink,
                       label.c_str());
      }
    }
    if (compact) return;
    const std::string strip = "the flip in " + std::to_string(spec.poses.size()) + " poses, " +
                              printf_string("0 … %.2f s, left to right", view.end_time());
    text_with_halo(draw, cursor, ink, strip.c_str());
    hint_left = cursor.x + ImGui::CalcTextSize(strip.c_str()).x + 12.0f;
    cursor.y += line_h;
  } else {
    const double t = shown_time(view, state);
    const State x = state_at(view, t);
    // Each line fits the view: the angles take two lines when one is too narrow, and the
    // time line and the hint beside it are shortened to what there is room for.
    const float room = static_cast<float>(w) - 16.0f;
    const std::string time_line =
        printf_string("t = %.2f s", t) + printf_string(" of T = %.2f s", view.duration());
    text_with_halo(draw, cursor, ink, fit_text(time_line, room).c_str());
    hint_left = cursor.x + ImGui::CalcTextSize(time_line.c_str()).x + 12.0f;
    cursor.y += line_h;
    // A small view keeps its room for the robot: the angles and the posture are in the figures.
    if (h >= 220) {
      const std::string bend = "ψ = " + angle_text(x[kBend], state.angle_unit) +
                               "   χ2 = " + angle_text(x[kEuler2], state.angle_unit);
      const std::string twists = "θ1 = " + angle_text(x[kTwistFront], state.angle_unit) +
                                 "   θ2 = " + angle_text(x[kTwistRear], state.angle_unit);
      const std::string angles = bend + "   " + twists;
      if (ImGui::CalcTextSize(angles.c_str()).x <= room) {
        text_with_halo(draw, cursor, ink, angles.c_str());
      } else {
        text_with_halo(draw, cursor, ink, fit_text(bend, room).c_str());
        cursor.y += line_h;
        text_with_halo(draw, cursor, ink, fit_text(twists, room).c_str());
      }
      cursor.y += line_h;
      text_with_halo(draw, cursor, IM_COL32(60, 60, 70, 255),
                     fit_text(posture(x, spec.half_length), room).c_str());
    }
  }
  // Legend, bottom left, where the view is tall enough for the robot to show above it.
  if (h >= 200) {
    ImVec2 legend(origin.x + 8.0f, origin.y + static_cast<float>(h) - line_h * 2.0f - 6.0f);
    const struct {
      ImU32 colour;
      const char* text;
    } items[2] = {{kFrontColour, "front body B1 (head), twist θ1"},
                  {kRearColour, "rear body B2 (tail), twist θ2"}};
    for (const auto& item : items) {
      const std::string text = fit_text(item.text, static_cast<float>(w) - 34.0f);
      const ImVec2 size_text = ImGui::CalcTextSize(text.c_str());
      draw->AddRectFilled(ImVec2(legend.x - 3, legend.y - 1),
                          ImVec2(legend.x + size_text.x + 22, legend.y + size_text.y + 1),
                          IM_COL32(255, 255, 255, 190), 3.0f);
      draw->AddRectFilled(ImVec2(legend.x, legend.y + 3), ImVec2(legend.x + 12, legend.y + 13),
                          item.colour, 2.0f);
      draw->AddText(ImVec2(legend.x + 18, legend.y), ink, text.c_str());
      legend.y += line_h;
    }
  }
  // The hint, top right, only where it does not run into the top line.
  const char* hint = "dark stripe: back · cylinders: legs";
  const ImVec2 hint_size = ImGui::CalcTextSize(hint);
  const float hint_x = origin.x + static_cast<float>(w) - hint_size.x - 10.0f;
  if (hint_x >= hint_left) {
    text_with_halo(draw, ImVec2(hint_x, origin.y + 6.0f), IM_COL32(70, 70, 80, 255), hint);
  }

  if (state.interactive && !compact) {
    const ImVec2 after = ImGui::GetCursorScreenPos();
    ImGui::SetCursorScreenPos(
        ImVec2(origin.x + static_cast<float>(w) - 250.0f, origin.y + 6.0f + line_h));
    // Reset is the default three-quarter view; drag orbits, the wheel zooms.
    for (CameraPreset preset : {CameraPreset::kThreeQuarter, CameraPreset::kSide,
                                CameraPreset::kFront, CameraPreset::kTop}) {
      const char* label = preset == CameraPreset::kThreeQuarter ? "reset" : to_string(preset);
      if (ImGui::SmallButton(label)) state.camera = camera_preset(preset);
      ImGui::SameLine();
    }
    ImGui::NewLine();
    ImGui::SetCursorScreenPos(after);
  }
}

// [SECTION] Summary and terminal state

void draw_summary(Renderer& renderer, const ViewModel& view, const DashboardState& state) {
  const Evaluation& e = view.evaluation;
  ImGui::PushFont(renderer.fonts().heading);
  ImGui::TextUnformatted(view.title.empty() ? "Felis: falling-cat robot flip" : view.title.c_str());
  ImGui::PopFont();
  if (!view.subtitle.empty()) {
    ImGui::SameLine(0, 16);
    const std::string subtitle = fit_text(view.subtitle, ImGui::GetContentRegionAvail().x);
    ImGui::TextColored(ImVec4(0.35f, 0.37f, 0.42f, 1.0f), "%s", subtitle.c_str());
  }
  const double penalty_term = view.settings.penalty * e.terminal_error.squaredNorm();
  ImGui::Text("J = %.4g", e.cost);
  ImGui::SameLine(0, 24);
  ImGui::Text("energy ∫u·u dt = %.4g", e.energy);
  ImGui::SameLine(0, 24);
  ImGui::Text("terminal ‖x(T) − x_f‖ = %.4g  (τ‖·‖² = %.4g, τ = %.5g)", e.terminal_error.norm(),
              penalty_term, view.settings.penalty);
  ImGui::SameLine(0, 24);
  draw_verdict(view, state.angle_unit);
  if (std::isfinite(view.run_best_cost)) {
    ImGui::TextColored(ImVec4(0.35f, 0.37f, 0.42f, 1.0f),
                       "J is that of these knots; the run's best, J = %.5g, is at other knots "
                       "(edited after the run)",
                       view.run_best_cost);
  }
  ImGui::TextColored(ImVec4(0.35f, 0.37f, 0.42f, 1.0f),
                     "T = %.3g s, ΔT = %.3g s (%s), I1 = %.5g, ν = %.5g, λ = %.5g; controls: %s, "
                     "%d coefficients",
                     view.settings.duration, view.settings.dt, to_string(view.settings.integrator),
                     view.model.inertia, view.model.inertia_ratio, view.model.mass_ratio,
                     view.basis->kind() == BasisKind::kSpline ? "natural cubic spline" : "Fourier",
                     view.basis->dimension());
}

void draw_terminal_table(const ViewModel& view, const DashboardState& state) {
  ImGui::TextUnformatted("terminal state x(T) against the target x_f");
  draw_terminal_state(view, state.angle_unit, TableLayout::kRows);
}

// [SECTION] Layout

void panel(const char* id, ImVec2 pos, ImVec2 size, const std::function<void(ImVec2)>& body,
           bool padded = true) {
  ImGui::SetCursorPos(pos);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, padded ? ImVec2(6, 4) : ImVec2(0, 0));
  ImGui::BeginChild(id, size, padded,
                    ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  body(ImGui::GetContentRegionAvail());
  ImGui::EndChild();
  ImGui::PopStyleVar();
}

}  // namespace

ImU32 error_colour(double error) {
  switch (grade_terminal_error(error)) {
    case TerminalGrade::kOnTarget:
      return kGoodColour;
    case TerminalGrade::kNear:
      return kNearColour;
    case TerminalGrade::kOff:
      break;
  }
  return kBadColour;
}

void draw_verdict(const ViewModel& view, AngleUnit unit) {
  const Evaluation& e = view.evaluation;
  const ImVec4 good = ImGui::ColorConvertU32ToFloat4(kGoodColour);
  const ImVec4 bad = ImGui::ColorConvertU32ToFloat4(kBadColour);
  if (!e.feasible()) {
    const std::string why =
        e.violation ? e.violation->message() : "the integrator's step underflowed";
    ImGui::TextColored(bad, "INFEASIBLE: %s", why.c_str());
    return;
  }
  // The engine's definition (felis/problem.hpp), so the verdict names the component the table
  // marks red, in the table's units. Short: it shares a line with J.
  const Landing landed = landing(e);
  const bool rate = landed.worst >= kBendRate;
  if (landed.landed) {
    const std::string bound = unit == AngleUnit::kRadians
                                  ? angle_text(kLandingTolerance, unit)
                                  : angle_text(kLandingTolerance, unit) + ", " +
                                        angle_text(kLandingTolerance, unit, true);
    ImGui::TextColored(good, "LANDED: all errors < %s", bound.c_str());
  } else {
    ImGui::TextColored(bad, "NOT LANDED: %s off by %s (≥ %s)",
                       kStateLabels[static_cast<std::size_t>(landed.worst)],
                       state_value_text(landed.worst, landed.worst_error, unit).c_str(),
                       angle_text(kLandingTolerance, unit, rate).c_str());
  }
}

namespace {

// Ten columns across: a narrower padding than ImGui's, so the table fits a narrow panel.
ImVec2 terminal_cell_padding() {
  const ImVec2 padding = ImGui::GetStyle().CellPadding;
  return ImVec2(std::floor(padding.x * 0.6f), padding.y);
}

}  // namespace

void draw_terminal_state(const ViewModel& view, AngleUnit unit, TableLayout layout) {
  const Evaluation& e = view.evaluation;
  const auto target_text = [&](int i) {
    const double target = view.settings.target[i];
    return unit == AngleUnit::kRadians && i < kBendRate ? format_pi_fraction(target)
                                                        : state_value_text(i, target, unit);
  };
  const auto error_cell = [&](int i) {
    ImGui::PushStyleColor(ImGuiCol_Text, error_colour(e.terminal_error[i]));
    ImGui::TextUnformatted(state_value_text(i, e.terminal_error[i], unit).c_str());
    ImGui::PopStyleColor();
  };
  if (layout == TableLayout::kRows) {
    const ImGuiTableFlags flags =
        ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH | ImGuiTableFlags_SizingStretchProp;
    if (!ImGui::BeginTable("terminal", 4, flags)) return;
    for (const char* column : {"state", "x(T)", "x_f", "error"}) ImGui::TableSetupColumn(column);
    ImGui::TableHeadersRow();
    for (int i = 0; i < kStateDim; ++i) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(kStateLabels[static_cast<std::size_t>(i)]);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(state_value_text(i, e.final_state[i], unit).c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(target_text(i).c_str());
      ImGui::TableNextColumn();
      error_cell(i);
    }
    ImGui::EndTable();
    return;
  }
  const ImGuiTableFlags flags =
      ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV;
  ImGui::PushStyleVar(ImGuiStyleVar_CellPadding, terminal_cell_padding());
  const bool table = ImGui::BeginTable("terminal", 1 + kStateDim, flags);
  ImGui::PopStyleVar();
  if (!table) return;
  ImGui::TableSetupColumn("");
  for (const char* label : kStateLabels) ImGui::TableSetupColumn(label);
  ImGui::TableHeadersRow();
  const auto row = [&](const char* name, const std::function<void(int)>& cell) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(name);
    for (int i = 0; i < kStateDim; ++i) {
      ImGui::TableNextColumn();
      cell(i);
    }
  };
  row("x(T)",
      [&](int i) { ImGui::TextUnformatted(state_value_text(i, e.final_state[i], unit).c_str()); });
  row("x_f", [&](int i) { ImGui::TextUnformatted(target_text(i).c_str()); });
  row("error", error_cell);
  ImGui::EndTable();
}

float terminal_table_width(const ViewModel& view, AngleUnit unit) {
  const Evaluation& e = view.evaluation;
  const auto width = [](const std::string& text) { return ImGui::CalcTextSize(text.c_str()).x; };
  float total = std::max({width("x(T)"), width("x_f"), width("error")});
  for (int i = 0; i < kStateDim; ++i) {
    const double target = view.settings.target[i];
    const std::string target_text = unit == AngleUnit::kRadians && i < kBendRate
                                        ? format_pi_fraction(target)
                                        : state_value_text(i, target, unit);
    total += std::max({width(kStateLabels[static_cast<std::size_t>(i)]),
                       width(state_value_text(i, e.final_state[i], unit)), width(target_text),
                       width(state_value_text(i, e.terminal_error[i], unit))});
  }
  // Each column's padding on both sides and the borders between them.
  return total + static_cast<float>(1 + kStateDim) * (2.0f * terminal_cell_padding().x + 1.0f);
}

void draw_view(Renderer& renderer, const ViewModel& view, DashboardState& state, View which,
               ImVec2 size) {
  double cursor = shown_time(view, state);
  double* time_cursor = &cursor;
  ImGui::PushID(to_string(which));
  switch (which) {
    case View::kRobot:
      draw_robot(renderer, view, state, size);
      break;
    case View::kTorques:
      draw_plot("torques", figure(which, view, state), state.torques, size, time_cursor,
                &renderer.layers());
      break;
    case View::kAngles:
      draw_plot("angles", figure(which, view, state), state.angles, size, time_cursor,
                &renderer.layers());
      break;
    case View::kEuler:
      draw_plot("euler", figure(which, view, state), state.euler, size, time_cursor,
                &renderer.layers());
      break;
    case View::kRates:
      draw_plot("rates", figure(which, view, state), state.rates, size, time_cursor,
                &renderer.layers());
      break;
    case View::kConvergence:
      draw_convergence_plot(view, state, size, &renderer.layers());
      break;
    case View::kDashboard: {
      const ImVec2 start = ImGui::GetCursorPos();
      const float gap = 6.0f;
      const float line_h = ImGui::GetTextLineHeightWithSpacing();
      const float header = line_h * 3.0f + 10.0f;
      panel("summary", start, ImVec2(size.x, header),
            [&](ImVec2) { draw_summary(renderer, view, state); });
      const float body_y = start.y + header + gap;
      const float body_h = size.y - header - gap;
      const float left_w = std::floor(size.x * 0.44f);
      const float robot_h = std::floor(body_h * 0.60f);
      // The pose at the chosen instant, and below it the whole flip as a strip of five poses.
      const float strip_h = std::floor(robot_h * 0.30f);
      panel(
          "robot", ImVec2(start.x, body_y), ImVec2(left_w, robot_h - strip_h),
          [&](ImVec2 avail) { draw_robot(renderer, view, state, avail); }, false);
      panel(
          "strip", ImVec2(start.x, body_y + robot_h - strip_h), ImVec2(left_w, strip_h),
          [&](ImVec2 avail) {
            DashboardState strip = state;
            strip.ghosts = 5;
            // Nearly end-on along the spine, low, so the five poses stand apart in a wide panel.
            strip.camera = camera_preset(CameraPreset::kStrip);
            strip.camera.yaw = 1.42;
            strip.camera.pitch = 0.1;
            draw_robot(renderer, view, strip, avail, 1, true);
          },
          false);
      const float lower_y = body_y + robot_h + gap;
      const float lower_h = body_h - robot_h - gap;
      const float table_w = std::floor(left_w * 0.5f - gap / 2);
      panel("table", ImVec2(start.x, lower_y), ImVec2(table_w, lower_h),
            [&](ImVec2) { draw_terminal_table(view, state); });
      panel(
          "convergence", ImVec2(start.x + table_w + gap, lower_y),
          ImVec2(left_w - table_w - gap, lower_h),
          [&](ImVec2 avail) { draw_convergence_plot(view, state, avail, &renderer.layers()); },
          false);
      const float right_x = start.x + left_w + gap;
      const float right_w = size.x - left_w - gap;
      const float cell_w = std::floor((right_w - gap) / 2);
      const float cell_h = std::floor((body_h - gap) / 2);
      const std::array<View, 4> figures = {View::kTorques, View::kAngles, View::kEuler,
                                           View::kRates};
      for (std::size_t k = 0; k < 4; ++k) {
        const ImVec2 pos(right_x + static_cast<float>(k % 2) * (cell_w + gap),
                         body_y + static_cast<float>(k / 2) * (cell_h + gap));
        panel(
            to_string(figures[k]), pos, ImVec2(cell_w, cell_h),
            [&](ImVec2 avail) { draw_view(renderer, view, state, figures[k], avail); }, false);
      }
      break;
    }
  }
  ImGui::PopID();
  if (which != View::kDashboard && which != View::kRobot && cursor != shown_time(view, state)) {
    state.time = cursor;
  }
}

}  // namespace felis::ui
