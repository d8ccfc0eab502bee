// The plot widget: ticks, fitting, drawing and interaction, and its menu.
//
// [SECTION] Ticks and labels
// [SECTION] Samples to draw
// [SECTION] Series shown, values copied, axis ranges typed
// [SECTION] Fit
// [SECTION] Menu
// [SECTION] Legend and target labels
// [SECTION] Drawing
#include "felis/ui/plot.hpp"

#include "felis/pi_fraction.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string_view>
#include <type_traits>

#include "felis/model.hpp"
#include "felis/ui/dashboard.hpp"  // fit_text

namespace felis::ui {

// plot_spec.hpp's colours are ImGui's, packed the same way.
static_assert(std::is_same_v<Colour, ImU32>);
static_assert(rgba(10, 20, 30, 40) == IM_COL32(10, 20, 30, 40));

namespace {

// [SECTION] Ticks and labels

std::string format_number(double value, double step) {
  if (std::abs(value) < step * 1e-6) value = 0.0;
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  std::string s = text;
  if (s[0] == '-') s = "\xE2\x88\x92" + s.substr(1);  // U+2212 minus sign
  return s;
}

std::string format_decade(double exponent) {
  const double v = std::pow(10.0, exponent);
  char text[64];
  if (exponent >= -3 && exponent <= 5) {
    std::snprintf(text, sizeof(text), "%g", v);
  } else {
    std::snprintf(text, sizeof(text), "1e%d", static_cast<int>(std::lround(exponent)));
  }
  return text;
}

constexpr double kDegreesPerRadian = 180.0 / kPi;

// The factor of a data value to its plotted value before any log (SampleMap::y_factor).
double y_factor(ValueFormat format, AngleUnit unit) {
  return format == ValueFormat::kAngle && unit == AngleUnit::kDegrees ? kDegreesPerRadian : 1.0;
}

// Plotted value of a data value: finite exactly when display_samples calls the sample drawable.
double to_plot(double y, AxisScale scale, ValueFormat format, AngleUnit unit) {
  y *= y_factor(format, unit);
  if (scale == AxisScale::kLog)
    return y > 0.0 ? std::log10(y) : std::numeric_limits<double>::quiet_NaN();
  return y;
}

std::string format_value(double y, ValueFormat format, AngleUnit unit) {
  char text[64];
  if (format == ValueFormat::kAngle) {
    if (unit == AngleUnit::kDegrees) {
      std::snprintf(text, sizeof(text), "%.1f°", y * 180.0 / kPi);
    } else {
      std::snprintf(text, sizeof(text), "%.4f (%.3fπ)", y, y / kPi);
    }
  } else {
    std::snprintf(text, sizeof(text), "%.4g", y);
  }
  return text;
}

}  // namespace

std::string format_pi_fraction(double value) {
  if (std::abs(value / kPi) <= 1e-6) return "0";
  if (const auto fraction = pi_fraction(value, 1e-6, std::numeric_limits<long>::max() / 16)) {
    return pi_fraction_text(*fraction, "π", "\xE2\x88\x92");  // a true minus sign
  }
  return format_number(value, 0.01);
}

std::vector<Tick> make_ticks(double low, double high, int target, AxisScale scale,
                             ValueFormat format, AngleUnit unit) {
  std::vector<Tick> ticks;
  if (!(high > low) || !std::isfinite(low) || !std::isfinite(high)) return ticks;
  const double range = high - low;
  target = std::max(target, 2);
  if (scale == AxisScale::kLog) {
    const double step = std::max(1.0, std::ceil(range / target));
    for (double e = std::ceil(low / step) * step; e <= high + 1e-9; e += step) {
      ticks.push_back({e, format_decade(e)});
    }
    if (ticks.size() < 2) {  // less than a decade shown: 1-2-5 within it
      ticks.clear();
      for (double e = std::floor(low); e <= high; e += 1.0) {
        for (double m : {1.0, 2.0, 5.0}) {
          const double v = e + std::log10(m);
          if (v >= low - 1e-9 && v <= high + 1e-9) {
            char text[32];
            std::snprintf(text, sizeof(text), "%g", std::pow(10.0, v));
            ticks.push_back({v, text});
          }
        }
      }
    }
    if (ticks.size() < 2) {  // a fraction of a decade: a 1-2-5 step in the data's own units
      ticks.clear();
      const double a = std::pow(10.0, low);
      const double b = std::pow(10.0, high);
      for (const Tick& t :
           make_ticks(a, b, target, AxisScale::kLinear, ValueFormat::kNumber, unit)) {
        if (t.value > 0.0) ticks.push_back({std::log10(t.value), t.label});
      }
    }
    return ticks;
  }
  const double raw = range / target;
  double step = 0.0;
  const bool pi_steps = format == ValueFormat::kAngle && unit == AngleUnit::kRadians;
  if (pi_steps && raw >= kPi / 12 * 0.6) {
    for (double m : {1.0 / 12, 1.0 / 6, 1.0 / 4, 1.0 / 2, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0}) {
      step = m * kPi;
      if (step >= raw) break;
    }
  } else if (format == ValueFormat::kAngle && unit == AngleUnit::kDegrees && raw >= 4.0 &&
             raw <= 1440.0) {
    for (double m : {5.0, 10.0, 15.0, 30.0, 45.0, 90.0, 180.0, 360.0, 720.0, 1440.0}) {
      step = m;  // divisors of a turn, so that ±90°, ±180°, ±360° are ticks
      if (step >= raw) break;
    }
  } else {
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0}) {
      step = m * magnitude;
      if (step >= raw) break;
    }
  }
  for (double k = std::ceil(low / step - 1e-9); k * step <= high + 1e-9 * step; k += 1.0) {
    const double v = k * step;
    std::string label;
    if (pi_steps && step >= kPi / 12 * 0.99) {
      label = format_pi_fraction(v);
    } else if (format == ValueFormat::kAngle && unit == AngleUnit::kDegrees) {
      label = format_number(v, step) + "°";
    } else {
      label = format_number(v, step);
    }
    ticks.push_back({v, label});
    if (ticks.size() > 64) break;
  }
  return ticks;
}

// [SECTION] Samples to draw

std::vector<std::size_t> display_samples(const std::vector<double>& x, const std::vector<double>& y,
                                         const SampleMap& map) {
  const std::size_t n = std::min(x.size(), y.size());
  auto drawable = [&](std::size_t i) {
    const double v = y[i] * map.y_factor;
    return std::isfinite(x[i]) && std::isfinite(v) && (!map.y_log || v > 0.0);
  };
  std::vector<std::size_t> kept;
  // Columns beyond the plot's reach are one column each side; the count is bounded by the number
  // of columns (clamped so that a degenerate map cannot overflow it).
  const double columns =
      map.right >= map.left ? std::min(std::floor(map.right) - std::floor(map.left), 1e7) : 0.0;
  const auto budget = static_cast<std::size_t>(4.0 * (columns + 3.0));
  if (n <= budget) {
    for (std::size_t i = 0; i < n; ++i) {
      if (drawable(i)) kept.push_back(i);
    }
    return kept;
  }
  constexpr auto kBeforeLeft = std::numeric_limits<std::int64_t>::min();
  constexpr auto kAfterRight = std::numeric_limits<std::int64_t>::max();
  auto column = [&](double xi) {
    const double sx = map.x_origin + map.x_scale * xi;
    if (!(sx >= map.left)) return kBeforeLeft;
    if (sx > map.right) return kAfterRight;
    return static_cast<std::int64_t>(std::floor(sx));
  };
  // The run of consecutive samples in one column: its first, lowest, highest and last sample.
  // y_factor > 0 and log10 keep the order of y, so the raw values are compared (no log per sample).
  std::int64_t run_column = 0;
  std::size_t first = 0, lowest = 0, highest = 0, last = 0;
  bool in_run = false;
  auto keep = [&](std::size_t i) {
    if (kept.empty() || kept.back() != i) kept.push_back(i);
  };
  auto close_run = [&] {
    keep(first);
    keep(std::min(lowest, highest));
    keep(std::max(lowest, highest));
    keep(last);
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!drawable(i)) continue;
    const std::int64_t c = column(x[i]);
    if (!in_run || c != run_column) {
      if (in_run) close_run();
      in_run = true;
      run_column = c;
      first = lowest = highest = last = i;
      continue;
    }
    if (y[i] < y[lowest]) lowest = i;
    if (y[i] > y[highest]) highest = i;
    last = i;
  }
  if (in_run) close_run();
  return kept;
}

// [SECTION] Series shown, values copied, axis ranges typed

namespace {

constexpr const char* kRangeNames[AxisRangeForm::kFields] = {"x min", "x max", "y min", "y max"};
constexpr const char* kLongestRangeError = "must be > 0 on a log axis";

// A series with an entry of its own in the legend (and the menu).
bool legend_entry(const PlotSeries& s) {
  return s.in_legend && !s.label.empty();
}

// The shortest text that reads back as exactly v.
std::string shortest_text(double v) {
  char text[40];
  const auto [end, ec] = std::to_chars(text, text + sizeof(text), v);
  return ec == std::errc() ? std::string(text, end) : std::string();
}

void toggle_series(PlotState& state, const std::string& label) {
  const auto it = std::find(state.hidden.begin(), state.hidden.end(), label);
  if (it == state.hidden.end()) {
    state.hidden.push_back(label);
  } else {
    state.hidden.erase(it);
  }
}

// A typed number: blanks around it, an optional sign (ASCII or the tick labels' U+2212), and
// nothing after it; nullopt unless it is a finite number.
std::optional<double> parse_field(const char* typed) {
  std::string_view t(typed);
  while (!t.empty() && (t.front() == ' ' || t.front() == '\t')) t.remove_prefix(1);
  while (!t.empty() && (t.back() == ' ' || t.back() == '\t')) t.remove_suffix(1);
  std::string text;
  constexpr std::string_view kMinus = "\xE2\x88\x92";
  if (t.substr(0, kMinus.size()) == kMinus) {
    text = "-";
    t.remove_prefix(kMinus.size());
  } else if (!t.empty() && t.front() == '+') {  // from_chars reads no plus sign
    t.remove_prefix(1);
  }
  text += t;
  double value = 0.0;
  const char* const end = text.data() + text.size();
  const auto [stop, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || stop != end || !std::isfinite(value))
    return std::nullopt;
  return value;
}

}  // namespace

AxisScale shown_y_scale(const PlotSpec& spec, const PlotState& state) {
  return state.y_scale.value_or(spec.y_scale);
}

bool series_shown(const PlotState& state, const PlotSeries& series) {
  const std::string& entry = series.shown_with.empty() ? series.label : series.shown_with;
  if (entry.empty()) return true;
  return std::find(state.hidden.begin(), state.hidden.end(), entry) == state.hidden.end();
}

std::string plot_values_text(const PlotSpec& spec, const PlotState& state) {
  const double factor = y_factor(spec.y_format, spec.angle_unit);
  std::vector<const PlotSeries*> columns;
  for (const PlotSeries& s : spec.series) {
    if (!legend_entry(s) || !series_shown(state, s)) continue;
    const bool repeated = std::any_of(columns.begin(), columns.end(),
                                      [&](const PlotSeries* c) { return c->label == s.label; });
    if (!repeated) columns.push_back(&s);
  }
  std::string out = spec.x_label.empty() ? "x" : spec.x_label;
  std::vector<double> xs;
  for (const PlotSeries* s : columns) {
    out += '\t';
    out += s->label;
    if (!spec.y_label.empty()) out += " [" + spec.y_label + "]";
    for (std::size_t i = 0; i < s->x.size() && i < s->y.size(); ++i) {
      if (std::isfinite(s->x[i])) xs.push_back(s->x[i]);
    }
  }
  out += '\n';
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  // Each series' x increases, so its samples are met in order: one pass per series.
  std::vector<std::size_t> next(columns.size(), 0);
  for (const double x : xs) {
    out += shortest_text(x);
    for (std::size_t k = 0; k < columns.size(); ++k) {
      out += '\t';
      const PlotSeries& s = *columns[k];
      const std::size_t n = std::min(s.x.size(), s.y.size());
      while (next[k] < n && !(s.x[next[k]] >= x)) ++next[k];
      if (next[k] < n && s.x[next[k]] == x) out += shortest_text(s.y[next[k]++] * factor);
    }
    out += '\n';
  }
  return out;
}

void fill_axis_range_form(const PlotSpec& spec, PlotState& state) {
  const bool log = shown_y_scale(spec, state) == AxisScale::kLog;
  const std::array<double, AxisRangeForm::kFields> values = {
      state.x_min, state.x_max, log ? std::pow(10.0, state.y_min) : state.y_min,
      log ? std::pow(10.0, state.y_max) : state.y_max};
  for (std::size_t k = 0; k < AxisRangeForm::kFields; ++k) {
    std::array<char, 40>& field = state.ranges.text[k];
    const std::string text = shortest_text(values[k]);
    const std::size_t n = std::min(text.size(), field.size() - 1);
    std::memcpy(field.data(), text.data(), n);
    field[n] = '\0';
    state.ranges.error[k].clear();
  }
}

bool apply_axis_range_form(const PlotSpec& spec, PlotState& state) {
  AxisRangeForm& form = state.ranges;
  const bool log = shown_y_scale(spec, state) == AxisScale::kLog;
  std::array<double, AxisRangeForm::kFields> values{};
  for (std::size_t k = 0; k < AxisRangeForm::kFields; ++k) {
    form.error[k].clear();
    const std::optional<double> value = parse_field(form.text[k].data());
    if (!value) {
      form.error[k] = "not a number";
    } else if (log && k >= 2 && !(*value > 0.0)) {
      form.error[k] = kLongestRangeError;
    } else {
      values[k] = *value;
    }
  }
  for (std::size_t lo = 0; lo < AxisRangeForm::kFields; lo += 2) {
    if (form.error[lo].empty() && form.error[lo + 1].empty() && !(values[lo] < values[lo + 1])) {
      form.error[lo + 1] = "must be above the min";
    }
  }
  for (const std::string& error : form.error) {
    if (!error.empty()) return false;
  }
  state.x_min = values[0];
  state.x_max = values[1];
  state.y_min = log ? std::log10(values[2]) : values[2];
  state.y_max = log ? std::log10(values[3]) : values[3];
  state.fit = false;
  state.user_range = true;
  return true;
}

namespace {

// [SECTION] Fit

// The ranges of the shown series and the targets, padded in y; x too unless keep_x.
void fit(const PlotSpec& spec, PlotState& state, bool keep_x = false) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  const double factor = y_factor(spec.y_format, spec.angle_unit);
  const AxisScale scale = shown_y_scale(spec, state);
  const bool log = scale == AxisScale::kLog;
  for (const PlotSeries& s : spec.series) {
    if (!series_shown(state, s)) continue;
    // The plotted value rises with the data value: the lowest and highest drawable data values
    // give the range, one log10 each instead of one per sample of a long series.
    double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double v = s.y[i] * factor;
      if (!std::isfinite(s.x[i]) || !std::isfinite(v) || (log && !(v > 0.0))) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      lowest = std::min(lowest, s.y[i]);
      highest = std::max(highest, s.y[i]);
    }
    if (lowest > highest) continue;
    y0 = std::min(y0, to_plot(lowest, scale, spec.y_format, spec.angle_unit));
    y1 = std::max(y1, to_plot(highest, scale, spec.y_format, spec.angle_unit));
  }
  for (const PlotTarget& t : spec.targets) {
    const double y = to_plot(t.value, scale, spec.y_format, spec.angle_unit);
    if (!std::isfinite(y)) continue;
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  if (!std::isfinite(x0)) {
    x0 = 0.0;
    x1 = 1.0;
    y0 = 0.0;
    y1 = 1.0;
  }
  if (x1 - x0 < 1e-12) {
    x0 -= 0.5;
    x1 += 0.5;
  }
  if (y1 - y0 < 1e-12) {
    const double pad = std::max(std::abs(y0) * 0.1, 0.5);
    y0 -= pad;
    y1 += pad;
  }
  const double pad = (y1 - y0) * 0.07;
  if (!keep_x) {
    state.x_min = x0;
    state.x_max = x1;
  }
  state.y_min = y0 - pad;
  state.y_max = y1 + pad;
  state.fit = false;
}

// [SECTION] Menu

// The right-click menu of the item just drawn (the plot), and the axis-range popup it opens.
void draw_menu(const PlotSpec& spec, PlotState& state) {
  bool open_ranges = false;
  if (ImGui::BeginPopupContextItem("menu")) {
    if (ImGui::MenuItem("Fit to data", "double-click")) {
      state.fit = true;
      state.user_range = false;
    }
    const bool log = shown_y_scale(spec, state) == AxisScale::kLog;
    if (ImGui::MenuItem(log ? "Linear scale" : "Log scale")) {
      state.y_scale = log ? AxisScale::kLinear : AxisScale::kLog;
      // A range in one scale means nothing in the other: y is fitted again, x stays.
      fit(spec, state, true);
    }
    std::vector<const std::string*> entries;
    for (const PlotSeries& s : spec.series) {
      if (!legend_entry(s)) continue;
      if (std::any_of(entries.begin(), entries.end(),
                      [&](const std::string* e) { return *e == s.label; })) {
        continue;  // one entry per label: the same label hides together
      }
      if (entries.empty()) ImGui::Separator();
      entries.push_back(&s.label);
      if (ImGui::MenuItem(s.label.c_str(), nullptr, series_shown(state, s))) {
        toggle_series(state, s.label);
      }
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Copy values")) {
      ImGui::SetClipboardText(plot_values_text(spec, state).c_str());
    }
    if (ImGui::MenuItem("Save PNG…")) state.save_requested = true;
    if (ImGui::MenuItem("Axis ranges…")) open_ranges = true;
    if (ImGui::MenuItem(state.maximised ? "Restore" : "Maximise", "M")) {
      state.maximised = !state.maximised;
    }
    ImGui::EndPopup();
  }
  // Opened here, at the plot's level, so that it stays open when the menu closes.
  if (open_ranges) {
    fill_axis_range_form(spec, state);
    ImGui::OpenPopup("Axis ranges");
  }
  if (ImGui::BeginPopup("Axis ranges")) {
    const bool log = shown_y_scale(spec, state) == AxisScale::kLog;
    ImGui::TextUnformatted("Axis ranges");
    const std::string x_unit = spec.x_label.empty() ? "x" : "x: " + spec.x_label;
    const std::string y_unit = (spec.y_label.empty() ? "y" : "y: " + spec.y_label) +
                               (log ? ", log axis (values, not powers of ten)" : "");
    ImGui::TextDisabled("%s;  %s", x_unit.c_str(), y_unit.c_str());
    bool apply = false;
    const int enter = ImGui::GetKeyIndex(ImGuiKey_Enter);
    const int keypad_enter = ImGui::GetKeyIndex(ImGuiKey_KeyPadEnter);
    const ImGuiStyle& style = ImGui::GetStyle();
    const float label_w = ImGui::CalcTextSize("y max").x + style.ItemSpacing.x;
    const float field_w = ImGui::GetFontSize() * 9.0f;
    for (std::size_t k = 0; k < AxisRangeForm::kFields; ++k) {
      ImGui::AlignTextToFramePadding();
      ImGui::TextUnformatted(kRangeNames[k]);
      ImGui::SameLine(label_w + style.WindowPadding.x);
      ImGui::SetNextItemWidth(field_w);
      const std::string field_id = std::string("##") + kRangeNames[k];
      // Not EnterReturnsTrue: with it ImGui keeps what was typed from the buffer until Enter, and
      // a click on Apply would apply the old text.
      ImGui::InputText(field_id.c_str(), state.ranges.text[k].data(), state.ranges.text[k].size(),
                       ImGuiInputTextFlags_AutoSelectAll);
      if (ImGui::IsItemDeactivated() &&
          (ImGui::IsKeyPressed(enter, false) || ImGui::IsKeyPressed(keypad_enter, false))) {
        apply = true;
      }
      if (!state.ranges.error[k].empty()) {
        ImGui::SameLine();
        ImGui::TextColored(ImVec4(0.8f, 0.15f, 0.15f, 1.0f), "%s", state.ranges.error[k].c_str());
      }
    }
    // The popup is as wide as its longest message from the start, so that a refusal neither
    // widens it nor pushes it off the screen.
    ImGui::Dummy(ImVec2(
        label_w + field_w + style.ItemSpacing.x + ImGui::CalcTextSize(kLongestRangeError).x, 0.0f));
    if (ImGui::Button("Apply")) apply = true;
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    if (apply && apply_axis_range_form(spec, state)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

}  // namespace

// [SECTION] Legend and target labels

bool overlaps(const PlotRect& a, const PlotRect& b) {
  if (a.empty() || b.empty()) return false;
  return a.min.x < b.max.x && b.min.x < a.max.x && a.min.y < b.max.y && b.min.y < a.max.y;
}

bool contains(const PlotRect& outer, const PlotRect& inner) {
  return inner.min.x >= outer.min.x && inner.max.x <= outer.max.x && inner.min.y >= outer.min.y &&
         inner.max.y <= outer.max.y;
}

namespace {

// The length of the segment a–b inside r (Liang–Barsky clipping).
float length_inside(const PlotRect& r, ImVec2 a, ImVec2 b) {
  const float dx = b.x - a.x, dy = b.y - a.y;
  const float p[4] = {-dx, dx, -dy, dy};
  const float q[4] = {a.x - r.min.x, r.max.x - a.x, a.y - r.min.y, r.max.y - a.y};
  float t0 = 0.0f, t1 = 1.0f;
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0f) {
      if (q[i] < 0.0f) return 0.0f;  // parallel to this edge and outside it
      continue;
    }
    const float t = q[i] / p[i];
    if (p[i] < 0.0f) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 >= t1) return 0.0f;
  }
  return (t1 - t0) * std::hypot(dx, dy);
}

}  // namespace

LegendLayout legend_and_target_label_rects(const LegendLayoutInput& input) {
  const PlotRect& area = input.area;
  const float line_h = input.line_height;
  // Entries in rows from the first entry's origin: a 20 px line, the label, a 10 px gap.
  const float room = std::max(area.max.x - area.min.x - 12.0f, 1.0f);
  std::vector<ImVec2> offsets;
  float x = 0.0f, y = 0.0f, widest = 0.0f;
  for (const float text : input.entry_widths) {
    const float entry_w = text + 30.0f;
    if (x > 0.0f && x + entry_w > room) {
      x = 0.0f;
      y += line_h + 2.0f;
    }
    offsets.emplace_back(x, y);
    x += entry_w;
    widest = std::max(widest, x);
  }
  const float rows_h = y + line_h;
  // The box reaches 3 px left of and 1 px above the first entry, 2 px below the last row, and
  // sits 3 px from the area's edges (where the legend always sat, at the top left). Its top is at
  // `top` when given, else at the top or bottom edge.
  auto legend_at = [&](bool right, bool bottom, std::optional<float> top = std::nullopt) {
    const float ox = right ? area.max.x - 3.0f - widest : area.min.x + 6.0f;
    const float oy = top ? *top + 1.0f : (bottom ? area.max.y - 5.0f - rows_h : area.min.y + 4.0f);
    LegendLayout layout;
    if (offsets.empty()) return layout;
    layout.legend = {ImVec2(ox - 3.0f, oy - 1.0f), ImVec2(ox + widest, oy + rows_h + 2.0f)};
    for (std::size_t k = 0; k < offsets.size(); ++k) {
      const ImVec2 at(ox + offsets[k].x, oy + offsets[k].y);
      layout.entries.push_back({at, ImVec2(at.x + input.entry_widths[k] + 30.0f, at.y + line_h)});
    }
    return layout;
  };
  // Labels inside the area by a pixel; one whose line is out of view is not drawn (nor its line).
  const PlotRect inside = {ImVec2(area.min.x + 1.0f, area.min.y + 1.0f),
                           ImVec2(area.max.x - 1.0f, area.max.y - 1.0f)};
  auto place_labels = [&](LegendLayout& layout) {
    int unplaced = 0;
    for (std::size_t k = 0; k < input.target_lines.size(); ++k) {
      const float line = input.target_lines[k];
      const ImVec2 size =
          k < input.target_label_sizes.size() ? input.target_label_sizes[k] : ImVec2(0, 0);
      PlotRect chosen;
      if (size.x > 0.0f && size.y > 0.0f && line >= area.min.y && line <= area.max.y) {
        const float right_x = std::max(area.max.x - size.x - 4.0f, area.min.x + 4.0f);
        const float left_x = area.min.x + 4.0f;
        const float above = line - size.y - 1.0f, below = line + 2.0f;
        const std::array<ImVec2, 4> candidates = {ImVec2(right_x, above), ImVec2(right_x, below),
                                                  ImVec2(left_x, above), ImVec2(left_x, below)};
        bool clear = false, found_inside = false;
        for (const ImVec2& at : candidates) {
          const PlotRect r = {at, ImVec2(at.x + size.x, at.y + size.y)};
          if (!contains(inside, r)) continue;
          if (!found_inside) {
            chosen = r;  // the fallback: inside, though not clear
            found_inside = true;
          }
          const bool apart =
              !overlaps(r, layout.legend) &&
              std::none_of(layout.target_labels.begin(), layout.target_labels.end(),
                           [&](const PlotRect& other) { return overlaps(r, other); });
          if (apart) {
            chosen = r;
            clear = true;
            break;
          }
        }
        if (!found_inside) {  // a plot too short for the label: at the right end, clamped
          const float top =
              std::clamp(above, inside.min.y, std::max(inside.max.y - size.y, inside.min.y));
          chosen = {ImVec2(right_x, top), ImVec2(right_x + size.x, top + size.y)};
        }
        if (!clear) ++unplaced;
      }
      layout.target_labels.push_back(chosen);
    }
    return unplaced;
  };
  // How much of the data and the target lines the legend would hide: the length of the series'
  // lines inside its box, a marker's width per lone point, the box's width per target line (the
  // length of the points' count would miss a steep line crossing between two samples).
  auto covered = [&](const PlotRect& legend) {
    if (legend.empty()) return 0.0f;
    float length = 0.0f;
    for (const std::vector<ImVec2>& line : input.data) {
      if (line.size() == 1) {
        const ImVec2 p = line.front();
        const bool in =
            p.x >= legend.min.x && p.x < legend.max.x && p.y >= legend.min.y && p.y < legend.max.y;
        length += in ? 9.0f : 0.0f;
      }
      for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        length += length_inside(legend, line[i], line[i + 1]);
      }
    }
    for (const float line : input.target_lines) {
      if (line >= legend.min.y && line < legend.max.y) length += legend.max.x - legend.min.x;
    }
    return length;
  };
  LegendLayout best;
  int best_unplaced = 0;
  float best_covered = 0.0f;
  bool first = true;
  auto consider = [&](LegendLayout layout) {
    const int unplaced = place_labels(layout);
    const float cover = covered(layout.legend);
    if (first || unplaced < best_unplaced || (unplaced == best_unplaced && cover < best_covered)) {
      best = std::move(layout);
      best_unplaced = unplaced;
      best_covered = cover;
      first = false;
    }
  };
  for (int corner = 0; corner < (offsets.empty() ? 1 : 4); ++corner) {
    consider(legend_at(corner % 2 == 1, corner >= 2));
  }
  // When every corner hides a label or data (a legend as wide as a narrow plot, a label near
  // each end), the legend may also sit at the left or right edge at any height, a line apart.
  const float box_h = rows_h + 3.0f;
  if (!offsets.empty() && (best_unplaced > 0 || best_covered > 0.0f)) {
    for (float top = area.min.y + 3.0f + line_h; top + box_h <= area.max.y - 3.0f; top += line_h) {
      consider(legend_at(false, false, top));
      consider(legend_at(true, false, top));
    }
  }
  return best;
}

namespace {

// [SECTION] Drawing

void dashed_line(ImDrawList* draw, ImVec2 a, ImVec2 b, ImU32 colour, float thickness) {
  const float length = std::hypot(b.x - a.x, b.y - a.y);
  const float dash = 6.0f, gap = 4.0f;
  for (float s = 0.0f; s < length; s += dash + gap) {
    const float e = std::min(s + dash, length);
    draw->AddLine(ImVec2(a.x + (b.x - a.x) * s / length, a.y + (b.y - a.y) * s / length),
                  ImVec2(a.x + (b.x - a.x) * e / length, a.y + (b.y - a.y) * e / length), colour,
                  thickness);
  }
}

// Whether the line turns back at b by more than 120°: ImGui mitres every join, and the mitre of a
// join that turns back shrinks to nothing (a one-sample spike, a column's low and high, lose their
// tips) or overshoots.
bool turns_back(ImVec2 a, ImVec2 b, ImVec2 c) {
  const float ux = b.x - a.x, uy = b.y - a.y, vx = c.x - b.x, vy = c.y - b.y;
  const float dot = ux * vx + uy * vy;
  return dot < 0.0f && dot * dot > 0.25f * (ux * ux + uy * uy) * (vx * vx + vy * vy);
}

// A polyline drawn in pieces that share their end points: a piece ends where the line turns back
// (two butt ends cover the tip) and after at most kPiece points, should a series whose x does not
// increase still bring many (each piece stays far below ImGui's limits).
void draw_line(ImDrawList* draw, const std::vector<ImVec2>& points, ImU32 colour, float thickness) {
  constexpr std::size_t kPiece = 4096;
  std::size_t start = 0;
  for (std::size_t k = 1; k < points.size(); ++k) {
    const bool last = k + 1 == points.size();
    if (last || k - start + 1 == kPiece || turns_back(points[k - 1], points[k], points[k + 1])) {
      draw->AddPolyline(points.data() + start, static_cast<int>(k - start + 1), colour,
                        ImDrawFlags_None, thickness);
      start = k;
    }
  }
}

ImU32 with_alpha(ImU32 colour, int alpha) {
  return (colour & ~IM_COL32_A_MASK) | (static_cast<ImU32>(alpha) << IM_COL32_A_SHIFT);
}

}  // namespace

void draw_plot(const char* id, const PlotSpec& spec, PlotState& state, ImVec2 size,
               double* time_cursor, LayerCache* cache) {
  ImGui::PushID(id);
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  size.x = std::max(size.x, 80.0f);
  size.y = std::max(size.y, 60.0f);
  ImGui::InvisibleButton("plot", size);
  // The plot's item state, read before the menu submits items of its own.
  const bool hovered = ImGui::IsItemHovered();
  const bool active = ImGui::IsItemActive();
  const bool released = ImGui::IsItemDeactivated();
  draw_menu(spec, state);
  const ImGuiID layer_id = ImGui::GetID("layer");
  ImDrawList* const window = ImGui::GetWindowDrawList();
  // The still layer: drawn into its own list when cached, straight into the window otherwise.
  ImDrawList layer(ImGui::GetDrawListSharedData());
  if (cache != nullptr) {
    layer._ResetForNewFrame();
    layer.PushTextureID(ImGui::GetIO().Fonts->TexID);
    layer.PushClipRect(window->GetClipRectMin(), window->GetClipRectMax());
  }
  ImDrawList* draw = cache != nullptr ? &layer : window;
  const float line_h = ImGui::GetTextLineHeight();
  const AxisScale y_scale = shown_y_scale(spec, state);

  if (state.fit) fit(spec, state);

  // Frame and plot area: room for the title above, tick labels left and below.
  const ImVec2 frame_max(origin.x + size.x, origin.y + size.y);
  // No fill: the plot shows the window's background (a full-size fill is ~6 ms a megapixel of
  // blending on llvmpipe, a quarter of a dashboard frame).
  draw->AddRect(origin, frame_max, IM_COL32(205, 208, 214, 255), 3.0f);
  const float left =
      origin.x + (spec.y_label.empty() ? 8.0f : line_h + 8.0f) + ImGui::CalcTextSize("−0.000").x;
  const float top = origin.y + line_h * 1.5f;
  const float right = frame_max.x - 16.0f;  // room for half of the last x tick label
  const float bottom = frame_max.y - line_h * (spec.x_label.empty() ? 1.4f : 2.5f);
  const ImVec2 area_min(left, top);
  const ImVec2 area_max(right, std::max(bottom, top + 10.0f));
  const float w = area_max.x - area_min.x;
  const float h = area_max.y - area_min.y;
  state.area_min = area_min;
  state.area_max = area_max;

  const ImGuiIO& io = ImGui::GetIO();
  if (hovered && !io.WantTextInput && !io.KeyCtrl && ImGui::IsKeyPressed('M', false)) {
    state.maximised = !state.maximised;  // letters are their ASCII codes (felis/ui/keys.hpp)
  }

  // Interaction: wheel zoom around the mouse, drag pan.
  {
    const double xr = std::max(state.x_max - state.x_min, 1e-12);
    const double yr = std::max(state.y_max - state.y_min, 1e-12);
    if (hovered && io.MouseWheel != 0.0f) {
      const double factor = std::pow(0.85, static_cast<double>(io.MouseWheel));
      const double mx = state.x_min + (io.MousePos.x - area_min.x) / w * xr;
      const double my = state.y_min + (area_max.y - io.MousePos.y) / h * yr;
      state.x_min = mx + (state.x_min - mx) * factor;
      state.x_max = mx + (state.x_max - mx) * factor;
      state.user_range = true;
      if (!io.KeyShift) {
        state.y_min = my + (state.y_min - my) * factor;
        state.y_max = my + (state.y_max - my) * factor;
      }
    }
    if (active && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 2.0f)) {
      state.x_min -= io.MouseDelta.x / w * xr;
      state.x_max -= io.MouseDelta.x / w * xr;
      state.y_min += io.MouseDelta.y / h * yr;
      state.y_max += io.MouseDelta.y / h * yr;
      state.user_range = true;
    }
  }
  const double xr = std::max(state.x_max - state.x_min, 1e-12);
  const double yr = std::max(state.y_max - state.y_min, 1e-12);
  auto px = [&](double x) { return area_min.x + static_cast<float>((x - state.x_min) / xr) * w; };
  auto py = [&](double y) { return area_max.y - static_cast<float>((y - state.y_min) / yr) * h; };

  // Texts cut to the room they have (whole when they fit).
  std::vector<std::string> legend_labels;
  std::vector<const PlotSeries*> legend_series;
  for (const PlotSeries& s : spec.series) {
    if (!legend_entry(s)) continue;
    legend_series.push_back(&s);
    legend_labels.push_back(fit_text(s.label, std::max(w - 42.0f, 10.0f)));
  }
  std::vector<std::string> target_labels;
  for (const PlotTarget& t : spec.targets) {
    target_labels.push_back(t.label.empty() ? std::string() : fit_text(t.label, w - 8.0f));
  }

  // The series' screen points, and the legend and target labels placed around them.
  std::vector<std::vector<ImVec2>> series_points(spec.series.size());
  SampleMap map;
  map.x_scale = static_cast<double>(w) / xr;
  map.x_origin = static_cast<double>(area_min.x) - state.x_min * map.x_scale;
  map.y_factor = y_factor(spec.y_format, spec.angle_unit);
  map.y_log = y_scale == AxisScale::kLog;
  auto lay_out = [&] {
    LegendLayoutInput input;
    input.area = {area_min, area_max};
    input.line_height = line_h;
    for (const std::string& label : legend_labels) {
      input.entry_widths.push_back(ImGui::CalcTextSize(label.c_str()).x);
    }
    for (std::size_t k = 0; k < spec.targets.size(); ++k) {
      const double y = to_plot(spec.targets[k].value, y_scale, spec.y_format, spec.angle_unit);
      // A line out of view (or not drawable) is placed beyond the area: its label is not drawn.
      input.target_lines.push_back(std::isfinite(y) ? py(y) : area_min.y - 1e6f);
      input.target_label_sizes.push_back(
          target_labels[k].empty() ? ImVec2(0, 0) : ImGui::CalcTextSize(target_labels[k].c_str()));
    }
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
      const PlotSeries& s = spec.series[k];
      std::vector<ImVec2>& points = series_points[k];
      points.clear();
      if (!series_shown(state, s)) continue;
      // A long series is drawn at a few samples per pixel column, the same picture: ImGui's
      // AddPolyline puts 3–5 normals per point on the stack (alloca; 400k points overflow it) and
      // writes a polyline's vertices under one 16-bit index base (past 32,768 points they wrap).
      const double reach = 6.0 + static_cast<double>(s.thickness);  // a line's width, a marker
      map.left = static_cast<double>(area_min.x) - reach;
      map.right = static_cast<double>(area_max.x) + reach;
      for (const std::size_t i : display_samples(s.x, s.y, map)) {
        const double y = to_plot(s.y[i], y_scale, spec.y_format, spec.angle_unit);
        if (!std::isfinite(y)) continue;
        points.emplace_back(px(s.x[i]), py(y));
      }
      if (s.line) {
        input.data.push_back(points);
      } else {
        for (const ImVec2& p : points) input.data.push_back({p});
      }
    }
    state.layout = legend_and_target_label_rects(input);
  };
  lay_out();
  auto legend_hit = [&](ImVec2 p) -> const PlotSeries* {
    for (std::size_t k = 0; k < state.layout.entries.size(); ++k) {
      const PlotRect& e = state.layout.entries[k];
      if (p.x >= e.min.x && p.x < e.max.x && p.y >= e.min.y && p.y < e.max.y) {
        return legend_series[k];
      }
    }
    return nullptr;
  };

  // Interaction: double-click fits, a click toggles a legend entry or moves the cursor.
  const PlotSeries* const under_mouse = legend_hit(io.MousePos);
  if (hovered && under_mouse == nullptr && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    state.fit = true;
    state.user_range = false;
  }
  if (released && io.MouseDragMaxDistanceSqr[0] < 16.0f) {
    if (under_mouse != nullptr) {
      toggle_series(state, under_mouse->label);
      lay_out();  // this frame shows it
    } else if (time_cursor != nullptr) {
      *time_cursor =
          std::clamp(state.x_min + (io.MousePos.x - area_min.x) / w * xr, state.x_min, state.x_max);
    }
  }

  // Title: centred on the frame, moved right and then cut where it would run into the y unit.
  {
    const float room_min =
        origin.x + 6.0f +
        (spec.y_label.empty() ? 0.0f : ImGui::CalcTextSize(spec.y_label.c_str()).x + 8.0f);
    const float room_max = frame_max.x - 6.0f;
    const std::string title = fit_text(spec.title, std::max(room_max - room_min, 10.0f));
    const ImVec2 title_size = ImGui::CalcTextSize(title.c_str());
    const float centred = origin.x + (size.x - title_size.x) * 0.5f;
    const float x = centred >= room_min ? centred : room_min;
    draw->AddText(ImVec2(x, origin.y + line_h * 0.2f), IM_COL32(30, 32, 38, 255), title.c_str());
  }

  // Grid and ticks.
  const ImU32 grid = IM_COL32(232, 234, 238, 255);
  const ImU32 tick_text = IM_COL32(90, 94, 104, 255);
  const int x_target = std::max(2, static_cast<int>(w / 70.0f));
  const int y_target = std::max(2, static_cast<int>(h / 38.0f));
  for (const Tick& t : make_ticks(state.x_min, state.x_max, x_target, AxisScale::kLinear,
                                  ValueFormat::kNumber, AngleUnit::kRadians)) {
    const float x = px(t.value);
    draw->AddLine(ImVec2(x, area_min.y), ImVec2(x, area_max.y), grid);
    const ImVec2 ts = ImGui::CalcTextSize(t.label.c_str());
    draw->AddText(ImVec2(x - ts.x * 0.5f, area_max.y + 2.0f), tick_text, t.label.c_str());
  }
  for (const Tick& t :
       make_ticks(state.y_min, state.y_max, y_target, y_scale, spec.y_format, spec.angle_unit)) {
    const float y = py(t.value);
    draw->AddLine(ImVec2(area_min.x, y), ImVec2(area_max.x, y), grid);
    const ImVec2 ts = ImGui::CalcTextSize(t.label.c_str());
    draw->AddText(ImVec2(area_min.x - ts.x - 4.0f, y - ts.y * 0.5f), tick_text, t.label.c_str());
  }
  if (state.y_min < 0.0 && state.y_max > 0.0 && y_scale == AxisScale::kLinear) {
    draw->AddLine(ImVec2(area_min.x, py(0.0)), ImVec2(area_max.x, py(0.0)),
                  IM_COL32(180, 184, 192, 255));
  }
  draw->AddRect(area_min, area_max, IM_COL32(170, 174, 182, 255));
  if (!spec.x_label.empty()) {
    const ImVec2 ts = ImGui::CalcTextSize(spec.x_label.c_str());
    draw->AddText(ImVec2(area_min.x + (w - ts.x) * 0.5f, area_max.y + line_h + 3.0f), tick_text,
                  spec.x_label.c_str());
  }
  if (!spec.y_label.empty()) {  // ImGui draws no rotated text: the unit goes above the axis
    draw->AddText(ImVec2(origin.x + 6.0f, origin.y + line_h * 0.2f), tick_text,
                  spec.y_label.c_str());
  }

  draw->PushClipRect(area_min, area_max, true);
  // Targets under the data, their labels where the layout put them.
  for (std::size_t k = 0; k < spec.targets.size(); ++k) {
    const PlotTarget& t = spec.targets[k];
    const double y = to_plot(t.value, y_scale, spec.y_format, spec.angle_unit);
    if (!std::isfinite(y)) continue;
    dashed_line(draw, ImVec2(area_min.x, py(y)), ImVec2(area_max.x, py(y)),
                with_alpha(t.colour, 200), 1.5f);
    const PlotRect& label = state.layout.target_labels[k];
    if (!target_labels[k].empty() && !label.empty()) {
      draw->AddText(label.min, with_alpha(t.colour, 230), target_labels[k].c_str());
    }
  }
  bool any_data = false;
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const PlotSeries& s = spec.series[k];
    const std::vector<ImVec2>& points = series_points[k];
    if (points.empty()) continue;
    any_data = true;
    if (s.line && points.size() > 1) draw_line(draw, points, s.colour, s.thickness);
    if (s.markers) {
      for (const ImVec2& p : points) {
        draw->AddCircleFilled(p, 4.5f, IM_COL32(255, 255, 255, 255), 16);
        draw->AddCircle(p, 4.5f, s.colour, 16, 2.0f);
      }
    }
  }
  draw->PopClipRect();
  if (!any_data && !spec.note.empty()) {  // centred, wrapped to the plot area
    const float wrap = std::max(w - 12.0f, 40.0f);
    const ImVec2 ts = ImGui::CalcTextSize(spec.note.c_str(), nullptr, false, wrap);
    draw->AddText(ImGui::GetFont(), ImGui::GetFontSize(),
                  ImVec2(area_min.x + (w - ts.x) * 0.5f, area_min.y + (h - ts.y) * 0.5f), tick_text,
                  spec.note.c_str(), nullptr, wrap);
  }

  // Legend: a hidden series' entry greyed, so that it can be switched on again.
  if (!state.layout.legend.empty()) {
    draw->AddRectFilled(state.layout.legend.min, state.layout.legend.max,
                        IM_COL32(255, 255, 255, 215), 2.0f);
    for (std::size_t k = 0; k < state.layout.entries.size(); ++k) {
      const PlotSeries& s = *legend_series[k];
      const ImVec2 at = state.layout.entries[k].min;
      const bool shown = series_shown(state, s);
      const ImU32 colour = shown ? s.colour : IM_COL32(190, 193, 200, 255);
      const float cy = at.y + line_h * 0.5f;
      draw->AddLine(ImVec2(at.x, cy), ImVec2(at.x + 16.0f, cy), colour, 3.0f);
      if (s.markers) draw->AddCircle(ImVec2(at.x + 8.0f, cy), 3.5f, colour, 12, 1.5f);
      draw->AddText(ImVec2(at.x + 20.0f, at.y),
                    shown ? IM_COL32(40, 42, 48, 255) : IM_COL32(160, 163, 170, 255),
                    legend_labels[k].c_str());
    }
  }

  // What moves from frame to frame goes over the still layer.
  if (cache != nullptr) cache->draw(*window, layer_id, layer, origin, frame_max);
  draw = window;
  if (time_cursor != nullptr) {
    const float x = px(*time_cursor);
    draw->PushClipRect(area_min, area_max, true);
    draw->AddLine(ImVec2(x, area_min.y), ImVec2(x, area_max.y), IM_COL32(60, 60, 70, 170), 1.5f);
    draw->PopClipRect();
  }

  // Hover readout: the samples nearest the mouse's x in every series shown.
  if (hovered && io.MousePos.x >= area_min.x && io.MousePos.x <= area_max.x) {
    const double mx = state.x_min + (io.MousePos.x - area_min.x) / w * xr;
    draw->AddLine(ImVec2(io.MousePos.x, area_min.y), ImVec2(io.MousePos.x, area_max.y),
                  IM_COL32(120, 120, 130, 90));
    ImGui::BeginTooltip();
    if (spec.x_whole) {
      ImGui::Text("%s  %s %.0f", spec.title.c_str(), spec.x_label.c_str(),
                  std::max(0.0, std::round(mx)));
    } else {
      ImGui::Text("%s  x = %.3f", spec.title.c_str(), mx);
    }
    for (const PlotSeries& s : spec.series) {
      const std::size_t n = std::min(s.x.size(), s.y.size());
      if (n == 0 || s.label.empty() || !series_shown(state, s)) continue;
      const auto end = s.x.begin() + static_cast<std::ptrdiff_t>(n);
      const auto it = std::lower_bound(s.x.begin(), end, mx);
      std::size_t i = static_cast<std::size_t>(std::distance(s.x.begin(), it));
      if (i == n || (i > 0 && mx - s.x[i - 1] < s.x[i] - mx)) i = i == 0 ? 0 : i - 1;
      const std::string value = format_value(s.y[i], spec.y_format, spec.angle_unit);
      ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(s.colour),
                         spec.x_whole ? "%s(%.0f) = %s" : "%s(%.3f) = %s", s.label.c_str(), s.x[i],
                         value.c_str());
      const double y = to_plot(s.y[i], y_scale, spec.y_format, spec.angle_unit);
      if (std::isfinite(y)) draw->AddCircleFilled(ImVec2(px(s.x[i]), py(y)), 3.5f, s.colour);
    }
    for (const PlotTarget& t : spec.targets) {
      const std::string value = format_value(t.value, spec.y_format, spec.angle_unit);
      ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(t.colour), "%s = %s", t.label.c_str(),
                         value.c_str());
    }
    ImGui::EndTooltip();
  }
  ImGui::PopID();
}

}  // namespace felis::ui
