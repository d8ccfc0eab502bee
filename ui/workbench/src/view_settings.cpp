// The panels' shared pieces: the named widget rectangles, the tabs, the view settings of a
// session's "ui" block, the progress text and the knot drag's steps.
#include "felis/workbench/view_settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <utility>

#include "felis/session/format.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

void WidgetRegistry::add_last_item(const std::string& name, float label_width) {
  if (!ImGui::IsItemVisible()) return;
  Rect r{ImGui::GetItemRectMin(), ImGui::GetItemRectMax()};
  ImDrawList* list = ImGui::GetWindowDrawList();
  r.clip_min = list->GetClipRectMin();
  r.clip_max = list->GetClipRectMax();
  r.scrolls = ImGui::GetScrollMaxY() > 0.0f;
  r.label_width = label_width;
  rects_[name] = r;
}

bool WidgetRegistry::Rect::fits(float tolerance) const {
  const bool x = min.x >= clip_min.x - tolerance && max.x <= clip_max.x + tolerance;
  const bool y = scrolls || (min.y >= clip_min.y - tolerance && max.y <= clip_max.y + tolerance);
  return x && y && label_width <= max.x - min.x + tolerance;
}

std::vector<std::string> WidgetRegistry::cut_off() const {
  std::vector<std::string> out;
  for (const auto& [name, rect] : rects_) {
    if (!rect.fits()) out.push_back(name);
  }
  return out;
}

const WidgetRegistry::Rect* WidgetRegistry::find(const std::string& name) const {
  const auto it = rects_.find(name);
  return it == rects_.end() ? nullptr : &it->second;
}

std::vector<std::string> WidgetRegistry::names(const std::string& prefix) const {
  std::vector<std::string> out;
  for (const auto& [name, rect] : rects_) {
    if (name.compare(0, prefix.size(), prefix) == 0) out.push_back(name);
  }
  return out;
}

namespace {

// Each tab's key in the session's ui block and its label on screen.
struct TabNames {
  Tab tab;
  const char* key;
  const char* label;
};
constexpr TabNames kTabNames[] = {{Tab::kRun, "run", "Run"},
                                  {Tab::kModel, "model", "Model & problem"},
                                  {Tab::kControls, "controls", "Controls"},
                                  {Tab::kHelp, "help", "Help"}};

const TabNames& names_of(Tab tab) {
  for (const TabNames& names : kTabNames) {
    if (names.tab == tab) return names;
  }
  return kTabNames[0];
}

const char* tab_key(Tab tab) {
  return names_of(tab).key;
}

}  // namespace

std::string progress_text(const RunSnapshot& run) {
  char text[96];
  if (run.running && run.goal > 0 && run.done < run.goal) {
    if (run.done > 0 && run.run_seconds > 0.0) {
      const double left = (run.goal - run.done) * run.run_seconds / run.done;
      std::snprintf(text, sizeof text, "%d / %d, %.0f s left", run.done, run.goal, std::ceil(left));
    } else {
      std::snprintf(text, sizeof text, "%d / %d", run.done, run.goal);
    }
  } else if (run.running) {
    std::snprintf(text, sizeof text, "polishing");
  } else if (run.stopped) {
    std::snprintf(text, sizeof text, "stopped at %d of %d", run.done, run.goal);
  } else if (run.goal > 0) {
    std::snprintf(text, sizeof text, "done (%d / %d)", run.done, run.goal);
  } else {
    std::snprintf(text, sizeof text, "idle");
  }
  return text;
}

const char* tab_label(Tab tab) {
  return names_of(tab).label;
}

Json view_settings_to_json(const ViewSettings& s) {
  Json j = Json::object();
  j["tab"] = tab_key(s.tab);
  j["time"] = s.time;
  j["playing"] = s.playing;
  j["speed"] = s.speed;
  j["loop"] = s.loop;
  j["angle_unit"] = s.angle_unit == ui::AngleUnit::kDegrees ? "deg" : "rad";
  Json camera = Json::object();
  camera["yaw"] = s.camera.yaw;
  camera["pitch"] = s.camera.pitch;
  camera["distance"] = s.camera.distance;
  camera["target"] = {s.camera.target.x(), s.camera.target.y(), s.camera.target.z()};
  camera["field_of_view"] = s.camera.field_of_view;
  j["camera"] = camera;
  j["scale"] = s.scale;
  j["follow"] = s.follow;
  j["layout"] = {{"left_width", s.layout.left_width},
                 {"row_a", s.layout.row_a},
                 {"row_b", s.layout.row_b},
                 {"robot", s.layout.robot},
                 {"results", s.layout.results}};
  return j;
}

ViewSettings view_settings_from_json(const Json& ui) {
  ViewSettings s;
  if (!ui.is_object() || !ui.contains("workbench") || !ui["workbench"].is_object()) return s;
  const Json& j = ui["workbench"];
  auto number = [&](const Json& node, const char* key, double& out) {
    if (node.contains(key) && node[key].is_number()) {
      const double v = node[key].get<double>();
      if (std::isfinite(v)) out = v;
    }
  };
  auto boolean = [&](const char* key, bool& out) {
    if (j.contains(key) && j[key].is_boolean()) out = j[key].get<bool>();
  };
  if (j.contains("tab") && j["tab"].is_string()) {
    for (Tab t : kTabs) {
      if (j["tab"].get<std::string>() == tab_key(t)) s.tab = t;
    }
  }
  number(j, "time", s.time);
  boolean("playing", s.playing);
  number(j, "speed", s.speed);
  s.speed = std::clamp(s.speed, 0.05, 10.0);
  boolean("loop", s.loop);
  if (j.contains("angle_unit") && j["angle_unit"] == "deg") s.angle_unit = ui::AngleUnit::kDegrees;
  if (j.contains("camera") && j["camera"].is_object()) {
    const Json& c = j["camera"];
    number(c, "yaw", s.camera.yaw);
    number(c, "pitch", s.camera.pitch);
    number(c, "distance", s.camera.distance);
    number(c, "field_of_view", s.camera.field_of_view);
    if (c.contains("target") && c["target"].is_array() && c["target"].size() == 3) {
      for (int i = 0; i < 3; ++i) {
        if (c["target"][i].is_number()) s.camera.target[i] = c["target"][i].get<double>();
      }
    }
  }
  boolean("follow", s.follow);
  number(j, "scale", s.scale);
  s.scale = step_scale(s.scale, 0);
  if (j.contains("layout") && j["layout"].is_object()) {
    const Json& l = j["layout"];
    ViewSettings::Layout& layout = s.layout;
    number(l, "left_width", layout.left_width);
    layout.left_width =
        layout.left_width <= 0.0 ? 0.0 : std::clamp(layout.left_width, 200.0, 4000.0);
    for (auto [key, value] :
         {std::pair{"row_a", &layout.row_a}, std::pair{"row_b", &layout.row_b},
          std::pair{"robot", &layout.robot}, std::pair{"results", &layout.results}}) {
      number(l, key, *value);
      *value = std::clamp(*value, 0.1, 0.9);
    }
    if (layout.row_a + layout.row_b > 0.9) layout = ViewSettings::Layout{};
  }
  return s;
}

std::optional<Tab> Workbench::tab_of(const std::string& widget) {
  if (widget.starts_with("param:optimizer.")) return Tab::kRun;
  if (widget.starts_with("param:model.") || widget.starts_with("param:problem.")) {
    return Tab::kModel;
  }
  if (widget.starts_with("param:controls.") || widget.starts_with("knot-value:")) {
    return Tab::kControls;
  }
  for (const char* run_button : run_buttons()) {
    if (widget == run_button) return Tab::kRun;
  }
  return std::nullopt;
}

const std::vector<const char*>& Workbench::run_buttons() {
  static const std::vector<const char*> labels = {
      "Optimise", "Step 1", "Step 10", "Continue", "Stop", "Reset swarm", "Seed swarm from knots",
      "Restart"};
  return labels;
}

void note(const char* text) {
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextColored(kMuted, "%s", text);
  ImGui::PopTextWrapPos();
}

void same_line_if_fits(float width) {
  const float right = ImGui::GetItemRectMax().x + ImGui::GetStyle().ItemSpacing.x + width;
  const float edge = std::min(ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x,
                              ImGui::GetWindowDrawList()->GetClipRectMax().x);
  if (right <= edge) ImGui::SameLine();
}

double step_scale(double scale, int step) {
  // The listed scale nearest to scale, then step places up or down.
  const int n = static_cast<int>(std::size(kUiScales));
  int nearest = 0;
  for (int k = 1; k < n; ++k) {
    if (std::abs(kUiScales[k] - scale) < std::abs(kUiScales[nearest] - scale)) nearest = k;
  }
  return kUiScales[std::clamp(nearest + step, 0, n - 1)];
}

double fitting_scale(double wanted, ImVec2 display) {
  double scale = step_scale(wanted, 0);
  while (scale > kUiScales[0] && (display.x < kMinWindowWidth * static_cast<float>(scale) ||
                                  display.y < kMinWindowHeight * static_cast<float>(scale))) {
    scale = step_scale(scale, -1);
  }
  return scale;
}

double snap_to_step(double value, double step) {
  // n·step computed as n·m / 10^k (or n·m·10^k) so that 1.5 comes out as exactly 1.5.
  const int k = static_cast<int>(std::floor(std::log10(step) + 1e-9));
  const double m = std::round(step / std::pow(10.0, k));
  const double n = std::round(value / step);
  return k < 0 ? n * m / std::pow(10.0, -k) : n * m * std::pow(10.0, k);
}

}  // namespace felis::workbench
