// The workbench: session state, edits and undo, the link to the optimiser runner, and the panels.
//
// [SECTION] Widget registry, tabs, view settings
// [SECTION] Construction, files
// [SECTION] Edits and undo
// [SECTION] Runner and view model
// [SECTION] Frame and layout
// [SECTION] Left panel: run, model, controls, help
// [SECTION] Right panel: 3D view, figures, results
// [SECTION] Popups
#include "felis/workbench/workbench.hpp"

#include "felis/pi_fraction.hpp"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "felis/polish_session.hpp"
#include "felis/ui/plot.hpp"
#include "felis/ui/renderer.hpp"

namespace felis::workbench {

// [SECTION] Widget registry, tabs, view settings

void WidgetRegistry::add_last_item(const std::string& name) {
  if (!ImGui::IsItemVisible()) return;
  add(name, ImGui::GetItemRectMin(), ImGui::GetItemRectMax());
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

constexpr Tab kTabs[] = {Tab::kRun, Tab::kModel, Tab::kControls, Tab::kHelp};

const char* tab_key(Tab tab) {
  switch (tab) {
    case Tab::kRun:
      return "run";
    case Tab::kModel:
      return "model";
    case Tab::kControls:
      return "controls";
    case Tab::kHelp:
      return "help";
  }
  return "run";
}

bool starts_with(const std::string& text, const std::string& prefix) {
  return text.compare(0, prefix.size(), prefix) == 0;
}

// Readable colours on the light theme.
const ImVec4 kGood(0.10f, 0.52f, 0.22f, 1.0f);
const ImVec4 kBad(0.80f, 0.15f, 0.15f, 1.0f);
const ImVec4 kMuted(0.38f, 0.40f, 0.45f, 1.0f);

constexpr std::array<ImU32, kInputDim> kInputColours = {ui::kBendColour, ui::kFrontColour,
                                                        ui::kRearColour};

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
  switch (tab) {
    case Tab::kRun:
      return "Run";
    case Tab::kModel:
      return "Model & problem";
    case Tab::kControls:
      return "Controls";
    case Tab::kHelp:
      return "Help";
  }
  return "Run";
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
  return s;
}

// [SECTION] Construction, files

Workbench::Workbench(ui::Renderer& renderer, WorkbenchOptions options)
    : renderer_(renderer),
      options_(std::move(options)),
      recent_(options_.recent_file),
      runner_(std::make_unique<OptimiserRunner>(document_.session())),
      snapshot_(runner_->snapshot()) {
  // The workbench's grey is the cleared frame itself, not a full-screen window background drawn
  // over it: on llvmpipe that blend of every pixel is a tenth of a frame.
  renderer_.set_background({238.0f / 255.0f, 240.0f / 255.0f, 244.0f / 255.0f});
  ImGuiIO& io = ImGui::GetIO();
  // Without ImGui's GLFW backend nobody maps the keys: use GLFW's codes, as that backend does.
  if (io.KeyMap[ImGuiKey_Enter] < 0) {
    const std::pair<ImGuiKey, int> map[] = {{ImGuiKey_Tab, keys::kTab},
                                            {ImGuiKey_LeftArrow, keys::kLeft},
                                            {ImGuiKey_RightArrow, keys::kRight},
                                            {ImGuiKey_UpArrow, keys::kUp},
                                            {ImGuiKey_DownArrow, keys::kDown},
                                            {ImGuiKey_PageUp, keys::kPageUp},
                                            {ImGuiKey_PageDown, keys::kPageDown},
                                            {ImGuiKey_Home, keys::kHome},
                                            {ImGuiKey_End, keys::kEnd},
                                            {ImGuiKey_Insert, keys::kInsert},
                                            {ImGuiKey_Delete, keys::kDelete},
                                            {ImGuiKey_Backspace, keys::kBackspace},
                                            {ImGuiKey_Space, keys::kSpace},
                                            {ImGuiKey_Enter, keys::kEnter},
                                            {ImGuiKey_Escape, keys::kEscape},
                                            {ImGuiKey_KeyPadEnter, keys::kKeypadEnter},
                                            {ImGuiKey_A, 'A'},
                                            {ImGuiKey_C, 'C'},
                                            {ImGuiKey_V, 'V'},
                                            {ImGuiKey_X, 'X'},
                                            {ImGuiKey_Y, 'Y'},
                                            {ImGuiKey_Z, 'Z'}};
    for (const auto& [key, index] : map) io.KeyMap[key] = index;
  }
  if (!recent_.warning().empty()) status_ = recent_.warning();
  rebuild_view();
}

Workbench::~Workbench() = default;

void Workbench::open(Session session, std::filesystem::path path) {
  RunCommand load;
  load.kind = RunCommandKind::kLoad;
  if (session.result) {
    load.state = method_state(session);  // the swarm and the polish, to continue exactly
    load.seconds = session.result->seconds;
  }
  std::optional<RunResult> result = std::move(session.result);
  session.result.reset();
  view_settings_ = view_settings_from_json(session.ui);
  select_tab_ = true;
  loaded_history_ = result ? result->history : std::vector<double>{};
  runner_->update_session(session);
  load_run(std::move(load));  // the knots shown are what the file says
  document_.reset(session, current_run(), file_for(path));
  // A file opened by any way (the command line too) is offered again by Open's recent list; a
  // script keeps a list only once its writes are confined (its --out).
  if (!path.empty() && (options_.window || out_.confined())) remember(path);
  dragging_knot_.reset();
  edit_error_.clear();
  view_dirty_ = true;
}

Session Workbench::session_with_run() const {
  Session out = document_.session();
  const RunSnapshot& run = *snapshot_;
  if (run.has_run() && run.restart_reason.empty()) {
    try {
      store_method_state(out, make_problem(out), *run.state, run.seconds);
      // The knots are the user's (they may have been dragged after the run); the result is the
      // run's.
      out.controls = document_.session().controls;
      validate_session(out);
    } catch (const std::exception&) {
      // The settings were edited after this snapshot so that the run no longer fits: it is not
      // part of the session any more (the UI asks for a restart).
      out.result.reset();
      out.controls = document_.session().controls;
    }
  }
  if (!out.ui.is_object()) out.ui = Json::object();
  out.ui["workbench"] = view_settings_to_json(view_settings_);
  return out;
}

void Workbench::save_as(const std::filesystem::path& path) {
  if (std::string why = out_.outside(path); !why.empty()) throw SessionError("", "", why);
  // Saving rewrites the recent list too: refused before anything is written.
  if (!recent_.storage().empty()) {
    if (std::string why = out_.outside(recent_.storage()); !why.empty()) {
      throw SessionError("", "", "the recent list " + why);
    }
  }
  const Session out = session_with_run();
  save_session_atomic(out, path);
  if (out_.confined()) written_.push_back(path);
  document_.mark_saved(path);
  view_dirty_ = true;  // the title names the file
  status_ = "saved " + path.string();
  remember(path);
}

void Workbench::save() {
  if (document_.path().empty()) {
    throw SessionError("", "", "the session has no file yet: use Save as");
  }
  save_as(document_.path());
}

void Workbench::save_as_from_prompt(const std::filesystem::path& path) {
  // Another file that exists is replaced only when the user says so (its own file is Save). A
  // path a script may not write is refused at once, without a question.
  if (!out_.outside(path).empty()) {
    save_from_ui(path);
    return;
  }
  std::error_code ec;
  const bool exists = std::filesystem::exists(std::filesystem::symlink_status(path, ec));
  const bool own =
      !document_.path().empty() && std::filesystem::equivalent(path, document_.path(), ec);
  if (exists && !own) {
    replace_path_ = path;
    open_replace_prompt_ = true;
    return;
  }
  save_from_ui(path);
}

bool Workbench::save_from_ui(const std::filesystem::path& path) {
  try {
    save_as(path);
    return true;
  } catch (const SessionError& e) {
    status_ = std::string("could not save: ") + e.what();
    if (out_.confined()) write_error_ = e.what();
    return false;
  }
}

void Workbench::remember(const std::filesystem::path& path) {
  const std::filesystem::path& storage = recent_.storage();
  if (out_.confined() && !storage.empty()) {
    if (std::string why = out_.outside(storage); !why.empty()) {
      write_error_ = "the recent list " + why;
      return;
    }
  }
  if (std::string warning = recent_.add(path); !warning.empty()) {
    status_ += " (" + warning + ")";
  } else if (out_.confined() && !storage.empty()) {
    written_.push_back(storage);
  }
}

std::filesystem::path Workbench::file_for(const std::filesystem::path& path) const {
  if (path.empty() || out_.outside(path).empty()) return path;
  return out_.root() / path.filename();
}

void Workbench::confine_writes(OutDir out) {
  out_ = std::move(out);
  document_.set_path(file_for(document_.path()));
  view_dirty_ = true;
}

std::vector<std::filesystem::path> Workbench::take_written() {
  return std::exchange(written_, {});
}

std::string Workbench::take_write_error() {
  return std::exchange(write_error_, {});
}

bool Workbench::modified() const {
  // A run in progress has moved on from every state (its outcome becomes one when it ends).
  return document_.modified() || (snapshot_->running && snapshot_->has_run());
}

void Workbench::open_path(const std::filesystem::path& path) {
  try {
    Session loaded = load_session(path);
    open(std::move(loaded), path);
    status_ = "opened " + path.string();
    if (!options_.window && !out_.confined()) remember(path);
  } catch (const SessionError& e) {
    status_ = std::string("could not open: ") + e.what();
  }
}

std::optional<Tab> Workbench::tab_of(const std::string& widget) {
  if (starts_with(widget, "param:optimizer.")) return Tab::kRun;
  if (starts_with(widget, "param:model.") || starts_with(widget, "param:problem.")) {
    return Tab::kModel;
  }
  if (starts_with(widget, "param:controls.") || starts_with(widget, "knot-value:")) {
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

double snap_to_step(double value, double step) {
  // n·step computed as n·m / 10^k (or n·m·10^k) so that 1.5 comes out as exactly 1.5.
  const int k = static_cast<int>(std::floor(std::log10(step) + 1e-9));
  const double m = std::round(step / std::pow(10.0, k));
  const double n = std::round(value / step);
  return k < 0 ? n * m / std::pow(10.0, -k) : n * m * std::pow(10.0, k);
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
  stop_run_for_knot_edit();
  Session edited = document_.session();
  edited.controls.coefficients[static_cast<std::size_t>(input)][static_cast<std::size_t>(knot)] =
      value;
  edit_error_.clear();
  commit(edited, "u" + std::to_string(input + 1) + " knot " + std::to_string(knot) + " = " +
                     format_value(value));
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
  stop_run_for_knot_edit();
  Session edited = document_.session();
  edited.controls.coefficients[static_cast<std::size_t>(input)][static_cast<std::size_t>(index)] =
      value;
  edit_error_.clear();
  commit(edited, "u" + std::to_string(input + 1) + " coefficient " + std::to_string(index));
  return true;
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

bool Workbench::request_quit() {
  if (!modified()) {
    quit_confirmed_ = true;
    return true;
  }
  start_pending(Pending::kQuit, {});
  return false;
}

void Workbench::start_pending(Pending pending, std::filesystem::path path) {
  pending_ = pending;
  pending_path_ = std::move(path);
  if (modified()) {
    open_unsaved_prompt_ = true;
  } else {
    finish_pending();
  }
}

void Workbench::finish_pending() {
  const Pending pending = pending_;
  pending_ = Pending::kNone;
  switch (pending) {
    case Pending::kNone:
      return;
    case Pending::kOpen:
      open_path(pending_path_);
      return;
    case Pending::kNew: {
      try {
        Session preset = load_session(pending_path_);
        open(std::move(preset), {});
        status_ = "new session from " + pending_path_.filename().string() + " (not saved yet)";
      } catch (const SessionError& e) {
        status_ = std::string("could not read the preset: ") + e.what();
      }
      return;
    }
    case Pending::kQuit:
      quit_confirmed_ = true;
      return;
  }
}

// [SECTION] Runner and view model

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
  const FlipProblem problem = make_problem(document_.session());
  std::vector<double> history =
      snapshot_ && snapshot_->swarm() ? snapshot_->swarm()->history : loaded_history_;
  std::string title =
      document_.path().empty() ? "unsaved session" : document_.path().filename().string();
  view_ = std::make_unique<ui::ViewModel>(
      ui::make_view_model(problem, decision_vector(document_.session()), std::move(history),
                          std::move(title), document_.session().description));
  view_->reference_cost = is_table_one(document_.session()) ? kPaperCost : 0.0;
  if (snapshot_ && snapshot_->state) {
    try {
      view_->polish_history = polish_cost_history(
          *snapshot_->state, method_settings(document_.session()).polish.algorithm);
    } catch (const SessionError&) {
      // settings the runner refuses too (it says why): no polish curve
    }
  }
  if (!dragging_knot_) {
    torque_plot_.fit = true;
    dashboard_.angles.fit = true;
    dashboard_.euler.fit = true;
    dashboard_.rates.fit = true;
    dashboard_.convergence.fit = true;
  }
}

void Workbench::handle_shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  const bool ctrl = io.KeyCtrl;
  if (ctrl && ImGui::IsKeyPressed('Z', false)) {
    if (io.KeyShift) {
      redo();
    } else {
      undo();
    }
  }
  if (ctrl && ImGui::IsKeyPressed('Y', false)) redo();
  if (ctrl && ImGui::IsKeyPressed('Q', false)) request_quit();  // asks about unsaved changes
  if (ctrl && ImGui::IsKeyPressed('S', false)) {
    if (document_.path().empty()) {
      open_path_prompt_ = true;
      path_prompt_saves_ = true;
    } else {
      save_from_ui(document_.path());
    }
  }
  if (ctrl && ImGui::IsKeyPressed('O', false)) {
    open_path_prompt_ = true;
    path_prompt_saves_ = false;
  }
  if (!ctrl && ImGui::IsKeyPressed(keys::kSpace, false)) {
    view_settings_.playing = !view_settings_.playing;
  }
  if (ImGui::IsKeyPressed(keys::kF5, false)) {
    send(RunCommandKind::kOptimise, document_.session().optimizer.iterations);
  }
  if (ImGui::IsKeyPressed(keys::kEscape, false)) send(RunCommandKind::kStop);
  if (ImGui::IsKeyPressed(keys::kF1, false)) {
    view_settings_.tab = Tab::kHelp;
    select_tab_ = true;
  }
}

void Workbench::advance_playback() {
  if (!view_settings_.playing) return;
  const double end = view_->end_time();
  double t = view_settings_.time < 0.0 ? 0.0 : view_settings_.time;
  t += static_cast<double>(ImGui::GetIO().DeltaTime) * view_settings_.speed;
  if (t >= end) {
    if (view_settings_.loop) {
      t = std::fmod(t, std::max(end, 1e-9));
    } else {
      t = end;
      view_settings_.playing = false;
    }
  }
  view_settings_.time = t;
}

// [SECTION] Frame and layout

bool Workbench::button(const char* label, ImVec2 size, bool enabled) {
  if (!enabled) ImGui::BeginDisabled();
  const bool pressed = ImGui::Button(label, size);
  if (!enabled) ImGui::EndDisabled();
  widgets_.add_last_item(label);
  return pressed && enabled;
}

void Workbench::frame(const std::function<void(ImGuiIO&)>& feed_input) {
  renderer_.new_frame(feed_input);
  widgets_.clear();
  if (options_.window && renderer_.backend().should_close() && !quit_confirmed_) {
    // Closing the window goes through the unsaved-changes prompt; the window stays open until the
    // answer.
    if (auto* window = static_cast<GLFWwindow*>(renderer_.backend().native_window())) {
      glfwSetWindowShouldClose(window, GLFW_FALSE);
    }
    request_quit();
  }
  sync_with_runner();
  handle_shortcuts();
  if (view_dirty_) rebuild_view();
  advance_playback();

  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->Pos);
  ImGui::SetNextWindowSize(viewport->Size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(6, 6));
  const ImGuiWindowFlags flags =
      ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
      ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoBackground;
  ImGui::Begin("workbench", nullptr, flags);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float gap = 6.0f;
  const float toolbar_h = ImGui::GetFrameHeight() + 4.0f;
  draw_toolbar(toolbar_h);
  const ImVec2 body = ImGui::GetCursorPos();
  const float body_h = avail.y - toolbar_h - gap;
  const float left_w = std::clamp(std::floor(avail.x * 0.31f), 300.0f, 440.0f);

  ImGui::SetCursorPos(body);
  draw_left_panel(ImVec2(left_w, body_h));

  const float right_x = body.x + left_w + gap;
  const float right_w = avail.x - left_w - gap;
  const float row_a = std::floor(body_h * 0.42f);
  const float row_b = std::floor(body_h * 0.27f);
  const float row_c = body_h - row_a - row_b - 2 * gap;
  const float robot_w = std::floor(right_w * 0.46f);
  auto child = [&](const char* id, ImVec2 pos, ImVec2 size, const std::function<void(ImVec2)>& f,
                   bool padded) {
    ImGui::SetCursorPos(pos);
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, padded ? ImVec2(6, 4) : ImVec2(0, 0));
    ImGui::BeginChild(id, size, padded,
                      ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
    f(ImGui::GetContentRegionAvail());
    ImGui::EndChild();
    ImGui::PopStyleVar();
  };
  child(
      "robot_panel", ImVec2(right_x, body.y), ImVec2(robot_w, row_a),
      [&](ImVec2 size) { draw_robot_panel(size); }, false);
  child(
      "torque_panel", ImVec2(right_x + robot_w + gap, body.y),
      ImVec2(right_w - robot_w - gap, row_a), [&](ImVec2 size) { draw_torque_panel(size); }, false);
  double time = ui::shown_time(*view_, dashboard_);
  const double time_before = time;
  const float cell_w = std::floor((right_w - 2 * gap) / 3);
  struct Figure {
    const char* id;
    ui::PlotSpec spec;
    ui::PlotState* state;
  };
  const Figure figures[3] = {
      {"angles", ui::angle_figure(*view_, view_settings_.angle_unit), &dashboard_.angles},
      {"euler", ui::euler_figure(*view_, view_settings_.angle_unit), &dashboard_.euler},
      {"rates", ui::rate_figure(*view_, view_settings_.angle_unit), &dashboard_.rates}};
  for (int k = 0; k < 3; ++k) {
    const Figure& f = figures[k];
    child(
        f.id, ImVec2(right_x + static_cast<float>(k) * (cell_w + gap), body.y + row_a + gap),
        ImVec2(k == 2 ? right_w - 2 * (cell_w + gap) : cell_w, row_b),
        [&](ImVec2 size) {
          ui::draw_plot(f.id, f.spec, *f.state, size, &time, &renderer_.layers());
        },
        false);
  }
  const float results_w = std::floor(right_w * 0.56f);
  const float row_c_y = body.y + row_a + row_b + 2 * gap;
  child(
      "results", ImVec2(right_x, row_c_y), ImVec2(results_w, row_c),
      [&](ImVec2 size) { draw_results_panel(size); }, true);
  child(
      "convergence", ImVec2(right_x + results_w + gap, row_c_y),
      ImVec2(right_w - results_w - gap, row_c),
      [&](ImVec2 size) {
        ui::draw_plot("convergence", ui::convergence_figure(*view_), dashboard_.convergence, size,
                      nullptr, &renderer_.layers());
      },
      false);
  if (time != time_before) {
    view_settings_.time = time;
    view_settings_.playing = false;
  }
  draw_popups();
  ImGui::End();
  ImGui::PopStyleVar();
  renderer_.render();
  ++frames_;
}

void Workbench::end_frame() {
  renderer_.end_frame();
}

void Workbench::draw_toolbar(float height) {
  ImGui::BeginGroup();
  if (button("New")) ImGui::OpenPopup("new_from_preset");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("A new session from one of the presets");
  ImGui::SameLine();
  if (button("Open")) {
    open_path_prompt_ = true;
    path_prompt_saves_ = false;
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Open a session file (Ctrl+O)");
  ImGui::SameLine();
  if (button("Save", ImVec2(0, 0), !document_.path().empty())) save_from_ui(document_.path());
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Save to the session's file (Ctrl+S)");
  }
  ImGui::SameLine();
  if (button("Save as")) {
    open_path_prompt_ = true;
    path_prompt_saves_ = true;
  }
  ImGui::SameLine(0, 18);
  if (button("Undo", ImVec2(0, 0), document_.can_undo())) undo();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Undo %s (Ctrl+Z)", document_.undo_label().c_str());
  }
  ImGui::SameLine();
  if (button("Redo", ImVec2(0, 0), document_.can_redo())) redo();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Redo %s (Ctrl+Shift+Z)", document_.redo_label().c_str());
  }
  ImGui::SameLine(0, 18);
  ImGui::AlignTextToFramePadding();
  ImGui::PushFont(renderer_.fonts().heading);
  ImGui::TextUnformatted(document_.path().empty() ? "unsaved session"
                                                  : document_.path().filename().string().c_str());
  ImGui::PopFont();
  if (modified()) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(0.85f, 0.45f, 0.05f, 1.0f), "● unsaved changes");
  }
  if (!status_.empty()) {
    ImGui::SameLine(0, 18);
    const bool failed = starts_with(status_, "could not");
    ImGui::TextColored(failed ? kBad : kMuted, "%s", status_.c_str());
  }
  ImGui::EndGroup();
  ImGui::SetCursorPosY(ImGui::GetCursorStartPos().y + height);

  if (ImGui::BeginPopup("new_from_preset")) {
    ImGui::TextColored(kMuted, "New session from a preset:");
    std::error_code ec;
    std::vector<std::filesystem::path> presets;
    for (const auto& entry : std::filesystem::directory_iterator(options_.presets_dir, ec)) {
      if (entry.path().extension() == ".json") presets.push_back(entry.path());
    }
    std::sort(presets.begin(), presets.end());
    if (presets.empty()) ImGui::TextColored(kBad, "no presets in %s", options_.presets_dir.c_str());
    for (const auto& preset : presets) {
      const std::string name = preset.filename().string();
      if (ImGui::Selectable(name.c_str())) start_pending(Pending::kNew, preset);
      widgets_.add_last_item("preset:" + name);
    }
    if (ImGui::IsKeyPressed(keys::kEscape, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

// [SECTION] Left panel: run, model, controls, help

void Workbench::draw_left_panel(ImVec2 size) {
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 6));
  ImGui::BeginChild("left_panel", size, true);
  if (ImGui::BeginTabBar("tabs")) {
    for (Tab tab : kTabs) {
      const ImGuiTabItemFlags flags =
          select_tab_ && tab == view_settings_.tab ? ImGuiTabItemFlags_SetSelected : 0;
      const bool open = ImGui::BeginTabItem(tab_label(tab), nullptr, flags);
      widgets_.add_last_item(std::string("tab:") + tab_label(tab));
      if (!open) continue;
      if (!select_tab_) view_settings_.tab = tab;
      ImGui::BeginChild("tab_body", ImVec2(0, 0), false);
      switch (tab) {
        case Tab::kRun:
          draw_run_tab();
          break;
        case Tab::kModel:
          draw_model_tab();
          break;
        case Tab::kControls:
          draw_controls_tab();
          break;
        case Tab::kHelp:
          draw_help_tab();
          break;
      }
      ImGui::EndChild();
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  select_tab_ = false;
  ImGui::EndChild();
  ImGui::PopStyleVar();
}

void Workbench::draw_run_tab() {
  const RunSnapshot& run = *snapshot_;
  const int iterations = document_.session().optimizer.iterations;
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
                                   std::to_string(document_.session().optimizer.pso.seed) +
                                   "), then " + std::to_string(iterations) + " iterations (F5)";
  if (button("Optimise", ImVec2(-FLT_MIN, ImGui::GetFrameHeight() * 1.6f))) {
    send(RunCommandKind::kOptimise, iterations);
  }
  ImGui::PopStyleColor(4);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", optimise_tip.c_str());
  const float w = (ImGui::GetContentRegionAvail().x - 3 * ImGui::GetStyle().ItemSpacing.x) / 4;
  if (button("Step 1", ImVec2(w, 0))) send(RunCommandKind::kStep, 1);
  ImGui::SameLine();
  if (button("Step 10", ImVec2(w, 0))) send(RunCommandKind::kStep, 10);
  ImGui::SameLine();
  if (button("Continue", ImVec2(w, 0))) send(RunCommandKind::kStep, iterations);
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("%d more iterations of the current swarm", iterations);
  }
  ImGui::SameLine();
  if (button("Stop", ImVec2(w, 0), run.running)) send(RunCommandKind::kStop);
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Stop after the iteration in progress (Esc)");
  }
  const float half = (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x) / 2;
  if (button("Reset swarm", ImVec2(half, 0), run.has_run())) send(RunCommandKind::kResetSwarm);
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled)) {
    ImGui::SetTooltip("Discard the swarm and its history; the knots stay");
  }
  ImGui::SameLine();
  if (button("Seed swarm from knots", ImVec2(half, 0))) send(RunCommandKind::kSeedFromKnots);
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
    if (button("Restart")) send(RunCommandKind::kOptimise, iterations);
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
  draw_parameter_rows("optimizer.");
}

void Workbench::draw_model_tab() {
  ImGui::TextColored(kMuted, "Model (paper Sec. V.A) and problem (eq. 9, Table I)");
  draw_parameter_rows("model.");
  draw_parameter_rows("problem.", {"problem.x0.", "problem.xf."});
  draw_state_table();
}

void Workbench::draw_controls_tab() {
  ImGui::TextColored(kMuted, "Control parametrisation (paper Sec. III)");
  draw_parameter_rows("controls.");
  ImGui::Separator();
  draw_knot_table();
}

void Workbench::draw_help_tab() {
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextUnformatted("First steps");
  for (const char* step :
       {"Run ▸ Optimise: the swarm searches for torques that turn the robot over.",
        "Drag a ring on the torque plot to change a knot; everything re-simulates.",
        "Play the motion under the 3D view; click a plot to move the time cursor.",
        "Settings show their range and unit when hovered; type a value, then Enter. Angles "
        "accept 7pi/12."}) {
    ImGui::Bullet();
    ImGui::TextWrapped("%s", step);
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Shortcuts");
  const char* rows[][2] = {{"Ctrl+Z", "undo"},
                           {"Ctrl+Shift+Z, Ctrl+Y", "redo"},
                           {"Ctrl+S", "save"},
                           {"Ctrl+O", "open"},
                           {"Ctrl+Q", "quit (asks about unsaved changes)"},
                           {"F5", "optimise"},
                           {"Esc", "stop the optimiser"},
                           {"Space", "play / pause"},
                           {"F1", "this help"},
                           {"mouse wheel, drag", "zoom and pan a plot; turn the 3D view"},
                           {"right drag", "move the 3D view (three-quarter resets it)"},
                           {"double click", "fit a plot to its data"}};
  if (ImGui::BeginTable("shortcuts", 2, ImGuiTableFlags_RowBg)) {
    for (const auto& row : rows) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(row[0]);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(row[1]);
    }
    ImGui::EndTable();
  }
  ImGui::Separator();
  ImGui::TextColored(kMuted, "Backend: %s", renderer_.backend_reason().c_str());
  ImGui::PopTextWrapPos();
}

void Workbench::draw_parameter(const Parameter& p, const char* label) {
  ImGui::PushID(p.key.c_str());
  const ParameterValue value = p.get(document_.session());
  const std::string name = "param:" + p.key;
  switch (p.type) {
    case ParameterType::kBoolean: {
      bool on = std::get<bool>(value);
      if (ImGui::Checkbox(label, &on)) set_parameter(p, on);
      widgets_.add_last_item(name);
      break;
    }
    case ParameterType::kChoice: {
      const std::string current = std::get<std::string>(value);
      for (std::size_t i = 0; i < p.choices.size(); ++i) {
        if (i > 0) ImGui::SameLine();
        if (ImGui::RadioButton(p.choices[i].c_str(), current == p.choices[i])) {
          set_parameter(p, p.choices[i]);
        }
        widgets_.add_last_item(name + "=" + p.choices[i]);
      }
      break;
    }
    default: {
      const std::string text = parameter_text(p, value);
      if (const auto typed = edit_field(label, name, text, text, 0)) {
        try {
          set_parameter(p, parse_parameter_text(p, *typed));
        } catch (const SessionError& e) {
          edit_error_ = p.key + ": " + e.message();
        }
        error_widget_ = edit_error_.empty() ? std::string() : name;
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

std::optional<std::string> Workbench::edit_field(const char* label, const std::string& name,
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
  const bool refused = !edit_error_.empty() && error_widget_ == name;
  if (refused) {
    ImGui::PushStyleColor(ImGuiCol_Border, kBad);
    ImGui::PushStyleVar(ImGuiStyleVar_FrameBorderSize, 2.0f);
  }
  ImGui::SetNextItemWidth(-FLT_MIN);
  ImGui::InputText(label, buffer, sizeof(buffer), ImGuiInputTextFlags_AutoSelectAll | flags);
  widgets_.add_last_item(name);
  if (refused) {
    ImGui::PopStyleVar();
    ImGui::PopStyleColor();
    draw_field_error(ImGui::GetItemRectMax());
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

void Workbench::draw_field_error(ImVec2 field_max) {
  // Below the field, ending where it ends, as wide as the panel allows, over everything.
  const float left = ImGui::GetWindowPos().x + 4.0f;
  const float width = std::max(200.0f, field_max.x - left - 12.0f);
  const ImVec2 padding(6.0f, 3.0f);
  const ImVec2 text = ImGui::CalcTextSize(edit_error_.c_str(), nullptr, false, width);
  const ImVec2 min(std::max(left, field_max.x - text.x - 2 * padding.x), field_max.y + 2.0f);
  const ImVec2 max(min.x + text.x + 2 * padding.x, min.y + text.y + 2 * padding.y);
  ImDrawList* draw = ImGui::GetForegroundDrawList();
  draw->AddRectFilled(min, max, IM_COL32(255, 240, 240, 245), 3.0f);
  draw->AddRect(min, max, ImGui::GetColorU32(kBad), 3.0f);
  draw->AddText(ImGui::GetFont(), ImGui::GetFontSize(),
                ImVec2(min.x + padding.x, min.y + padding.y), ImGui::GetColorU32(kBad),
                edit_error_.c_str(), nullptr, width);
  widgets_.add("field-error", min, max);
}

void Workbench::draw_parameter_rows(const std::string& prefix,
                                    const std::vector<std::string>& skip) {
  const ImGuiTableFlags flags = ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg;
  if (!ImGui::BeginTable(("rows_" + prefix).c_str(), 2, flags)) return;
  ImGui::TableSetupColumn("name", ImGuiTableColumnFlags_WidthStretch, 0.36f);
  ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch, 0.64f);
  for (const Parameter& p : parameters()) {
    if (!starts_with(p.key, prefix)) continue;
    if (std::any_of(skip.begin(), skip.end(),
                    [&](const std::string& s) { return starts_with(p.key, s); })) {
      continue;
    }
    // Tolerances of dopri5 only matter with that integrator; harmonics only for Fourier, N and
    // zero ends only for splines.
    if (starts_with(p.key, "problem.dopri5.") &&
        document_.session().problem.integrator != Integrator::kDopri5) {
      continue;
    }
    if (p.key == "controls.harmonics" && document_.session().controls.basis != BasisKind::kFourier)
      continue;
    if ((p.key == "controls.intervals" || p.key == "controls.zero_ends") &&
        document_.session().controls.basis != BasisKind::kSpline) {
      continue;
    }
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::AlignTextToFramePadding();
    std::string short_name = p.key.substr(prefix.size());
    if (starts_with(short_name, "pso.")) short_name = short_name.substr(4);
    if (p.unit.empty()) {
      ImGui::TextUnformatted(short_name.c_str());
    } else {
      ImGui::Text("%s [%s]", short_name.c_str(), p.unit.c_str());
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", p.tooltip.c_str());
    ImGui::TableNextColumn();
    draw_parameter(p, "##value");
  }
  ImGui::EndTable();
}

void Workbench::draw_state_table() {
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextColored(kMuted, "Initial state x0 and target x_f (angles accept 7pi/12, -2pi …)");
  ImGui::PopTextWrapPos();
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
        draw_parameter(*p, "##value");
      }
    }
  }
  ImGui::EndTable();
}

void Workbench::draw_knot_table() {
  const ControlsConfig& c = document_.session().controls;
  const bool spline = c.basis == BasisKind::kSpline;
  ImGui::PushTextWrapPos(0.0f);
  ImGui::TextColored(kMuted, spline ? "Knot values ζ [N·m] per input; drag the rings on the torque "
                                      "plot, or type a value (it counts when you leave the cell)."
                                    : "Fourier coefficients [a0, a1, b1, …] per input [N·m].");
  ImGui::PopTextWrapPos();
  const ImGuiTableFlags flags =
      ImGuiTableFlags_SizingStretchSame | ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH;
  if (!ImGui::BeginTable("knots", 1 + kInputDim, flags)) return;
  ImGui::TableSetupColumn(spline ? "t [s]" : "coef.");
  for (const char* name : {"u1 (ψ)", "u2 (θ1)", "u3 (θ2)"}) ImGui::TableSetupColumn(name);
  ImGui::TableHeadersRow();
  const int n = c.values_per_input();
  for (int k = 0; k < n; ++k) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::AlignTextToFramePadding();
    if (spline) {
      ImGui::Text("%.3f", document_.session().problem.duration * k / c.intervals);
    } else {
      ImGui::Text("%s%d", k == 0 ? "a" : (k % 2 == 1 ? "a" : "b"), k == 0 ? 0 : (k + 1) / 2);
    }
    for (int j = 0; j < kInputDim; ++j) {
      ImGui::TableNextColumn();
      const double v = c.coefficients[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
      if (spline && c.zero_ends && (k == 0 || k == c.intervals)) {
        ImGui::TextDisabled("0 (fixed)");
        continue;
      }
      ImGui::PushID(j * 100000 + k);
      // The cell shows as many digits as fit; hovering shows, and editing starts from, them all.
      const std::string full = format_value(v);
      const float room = ImGui::GetContentRegionAvail().x - 2.0f * ImGui::GetStyle().FramePadding.x;
      const std::string name = "knot-value:" + std::to_string(j + 1) + ":" + std::to_string(k);
      if (const auto typed = edit_field("##knot", name, ui::fit_number(v, room), full,
                                        ImGuiInputTextFlags_CharsScientific)) {
        char* end = nullptr;
        const double number = std::strtod(typed->c_str(), &end);
        if (end != typed->c_str() && *end == '\0') {
          set_coefficient(j, k, number);
        } else {
          edit_error_ =
              std::string("u") + std::to_string(j + 1) + ": \"" + *typed + "\" is not a number";
        }
        error_widget_ = edit_error_.empty() ? std::string() : name;
      }
      if (ImGui::IsItemHovered() && !ImGui::IsItemActive())
        ImGui::SetTooltip("%s N·m", full.c_str());
      ImGui::PopID();
    }
  }
  ImGui::EndTable();
}

// [SECTION] Right panel: 3D view, figures, results

void Workbench::draw_robot_panel(ImVec2 size) {
  const ImGuiStyle& style = ImGui::GetStyle();
  const float bar_h = 2 * ImGui::GetFrameHeightWithSpacing() + 6.0f;
  const ImVec2 view_size(size.x, std::max(40.0f, size.y - bar_h));
  dashboard_.time = view_settings_.time;
  dashboard_.camera = view_settings_.camera;
  dashboard_.angle_unit = view_settings_.angle_unit;
  // The camera is turned here (drag, wheel) and set by the preset buttons below the view, so the
  // view's own overlay buttons stay off.
  dashboard_.interactive = false;
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("camera", view_size);
  widgets_.add_last_item("3D view");
  ui::Camera& camera = view_settings_.camera;
  const ImGuiIO& io = ImGui::GetIO();
  if (ImGui::IsItemActive() && ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
    camera.yaw -= io.MouseDelta.x * 0.01;
    camera.pitch = std::clamp(camera.pitch + io.MouseDelta.y * 0.01, -1.5, 1.5);
  }
  if (ImGui::IsItemHovered() && io.MouseWheel != 0.0f) {
    camera.distance =
        std::clamp(camera.distance * std::pow(0.9, static_cast<double>(io.MouseWheel)), 5.0, 300.0);
  }
  ImGui::SetCursorScreenPos(origin);
  dashboard_.camera = camera;
  ui::draw_view(renderer_, *view_, dashboard_, ui::View::kRobot, view_size);

  // The player: play/pause, scrub, loop; then speed and the camera presets.
  ImGui::SetCursorPos(ImVec2(6.0f, view_size.y + 4.0f));
  const char* play_label = view_settings_.playing ? "Pause" : "Play";
  if (button(play_label, ImVec2(60, 0))) {
    if (!view_settings_.playing && view_settings_.time >= view_->end_time() - 1e-9) {
      view_settings_.time = 0.0;
    }
    if (!view_settings_.playing && view_settings_.time < 0.0) view_settings_.time = 0.0;
    view_settings_.playing = !view_settings_.playing;
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Play or pause the motion (Space)");
  ImGui::SameLine();
  float t = static_cast<float>(ui::shown_time(*view_, dashboard_));
  const float loop_w =
      ImGui::CalcTextSize("Loop").x + ImGui::GetFrameHeight() + 2 * style.ItemSpacing.x;
  ImGui::SetNextItemWidth(std::max(60.0f, size.x - 60.0f - loop_w - 12.0f));
  if (ImGui::SliderFloat("##time", &t, 0.0f, static_cast<float>(view_->end_time()), "t = %.2f s")) {
    view_settings_.time = t;
    view_settings_.playing = false;
  }
  widgets_.add_last_item("time");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Scrub the motion; the plots show the same instant");
  ImGui::SameLine();
  ImGui::Checkbox("Loop", &view_settings_.loop);
  widgets_.add_last_item("Loop");

  ImGui::SetCursorPosX(6.0f);
  float speed = static_cast<float>(view_settings_.speed);
  ImGui::SetNextItemWidth(120.0f);
  if (ImGui::SliderFloat("##speed", &speed, 0.1f, 4.0f, "speed %.2f×",
                         ImGuiSliderFlags_Logarithmic)) {
    view_settings_.speed = speed;
  }
  widgets_.add_last_item("speed");
  for (ui::CameraPreset preset : {ui::CameraPreset::kThreeQuarter, ui::CameraPreset::kSide,
                                  ui::CameraPreset::kFront, ui::CameraPreset::kTop}) {
    ImGui::SameLine();
    if (button(ui::to_string(preset))) camera = ui::camera_preset(preset);
  }
}

void Workbench::draw_torque_panel(ImVec2 size) {
  const ControlsConfig& c = document_.session().controls;
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  // Knot handles go in before the plot, so that they, not the plot's pan, take the mouse.
  if (c.basis == BasisKind::kSpline && torque_plot_.area_max.x > torque_plot_.area_min.x) {
    const ui::PlotState& s = torque_plot_;
    const float w = s.area_max.x - s.area_min.x;
    const double xr = std::max(s.x_max - s.x_min, 1e-12);
    const double yr = std::max(s.y_max - s.y_min, 1e-12);
    for (int j = 0; j < kInputDim; ++j) {
      for (int k = 0; k <= c.intervals; ++k) {
        if (c.zero_ends && (k == 0 || k == c.intervals)) continue;
        const double t = document_.session().problem.duration * k / c.intervals;
        const double v = c.coefficients[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
        const ImVec2 centre(s.area_min.x + static_cast<float>((t - s.x_min) / xr) * w,
                            *torque_plot_y(v));
        if (centre.y < s.area_min.y - 4 || centre.y > s.area_max.y + 4) continue;
        const float r = 7.0f;
        ImGui::SetCursorScreenPos(ImVec2(centre.x - r, centre.y - r));
        ImGui::PushID(j * 100000 + k);
        ImGui::InvisibleButton("knot", ImVec2(2 * r, 2 * r));
        ImGui::PopID();
        const std::string name = "knot:" + std::to_string(j + 1) + ":" + std::to_string(k);
        widgets_.add_last_item(name);
        if (ImGui::IsItemActivated()) {
          stop_run_for_knot_edit();
          dragging_knot_ = std::make_pair(j, k);
          drag_start_ = document_.session();
        }
        if (ImGui::IsItemActive() && dragging_knot_) {
          const ImVec2 moved = ImGui::GetMouseDragDelta(ImGuiMouseButton_Left, 0.0f);
          double shown = v;
          if (moved.x != 0.0f || moved.y != 0.0f) {  // a click alone leaves the knot where it is
            const double mouse_y = ImGui::GetIO().MousePos.y;
            const double value =
                s.y_min + (s.area_max.y - mouse_y) / (s.area_max.y - s.area_min.y) * yr;
            shown = snap_to_step(value, torque_drag_step());
            document_.live()
                .controls.coefficients[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)] =
                shown;
            view_dirty_ = true;
          }
          ImGui::SetTooltip("u%d knot %d (t = %.2f s): %s N·m", j + 1, k, t,
                            format_value(shown).c_str());
        } else if (ImGui::IsItemHovered()) {
          ImGui::SetTooltip("u%d knot %d (t = %.2f s): %.3f N·m\ndrag to change", j + 1, k, t, v);
          ImGui::GetWindowDrawList()->AddCircle(
              centre, r, kInputColours[static_cast<std::size_t>(j)], 16, 3.0f);
        }
        if (ImGui::IsItemDeactivated() && dragging_knot_) {
          const Session edited = document_.session();
          document_.revert_live();
          dragging_knot_.reset();
          if (edited.controls.coefficients != drag_start_.controls.coefficients) {
            const double v_new =
                edited.controls
                    .coefficients[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
            commit(edited, "u" + std::to_string(j + 1) + " knot " + std::to_string(k) + " = " +
                               format_value(v_new));
          } else {
            view_dirty_ = true;
          }
        }
      }
    }
    ImGui::SetCursorScreenPos(origin);
  }
  if (view_dirty_) rebuild_view();
  double time = ui::shown_time(*view_, dashboard_);
  const double before = time;
  ui::draw_plot("torques", ui::torque_figure(*view_), torque_plot_, size, &time,
                &renderer_.layers());
  if (time != before) {
    view_settings_.time = time;
    view_settings_.playing = false;
  }
}

void Workbench::draw_results_panel(ImVec2 /*size*/) {
  const Evaluation& e = view_->evaluation;
  ImGui::PushFont(renderer_.fonts().heading);
  ImGui::Text("J = %.5g", e.cost);
  ImGui::PopFont();
  ImGui::SameLine(0, 16);
  ImGui::AlignTextToFramePadding();
  ui::draw_verdict(*view_, view_settings_.angle_unit);
  const double terminal = document_.session().problem.penalty * e.terminal_error.squaredNorm();
  ImGui::Text("energy ∫u·u dt = %.5g   τ‖x(T) − x_f‖² = %.5g", e.energy, terminal);
  if (view_->reference_cost > 0.0) {
    ImGui::SameLine();
    ImGui::TextColored(kMuted, "  (paper: J = %.2f)", view_->reference_cost);
  }
  ui::draw_terminal_state(*view_, view_settings_.angle_unit, ui::TableLayout::kColumns);
  ImGui::TextColored(kMuted, "error = x(T) − x_f per component; green < 0.05, red ≥ 0.3");
}

// [SECTION] Popups

void Workbench::draw_popups() {
  if (open_path_prompt_) {
    ImGui::OpenPopup(path_prompt_saves_ ? "Save session as" : "Open session");
    path_buffer_ = document_.path().empty() ? std::string() : document_.path().string();
    open_path_prompt_ = false;
  }
  for (const bool saves : {false, true}) {
    const char* title = saves ? "Save session as" : "Open session";
    if (!ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) continue;
    ImGui::TextUnformatted(saves ? "Write the session (settings, knots, swarm, view) to:"
                                 : "Session file to open:");
    char buffer[1024];
    std::snprintf(buffer, sizeof(buffer), "%s", path_buffer_.c_str());
    ImGui::SetNextItemWidth(520.0f);
    if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
    const bool enter =
        ImGui::InputText("##path", buffer, sizeof(buffer), ImGuiInputTextFlags_EnterReturnsTrue);
    path_buffer_ = buffer;
    widgets_.add_last_item("path");
    if (!saves && !recent_.paths().empty()) {
      ImGui::TextColored(kMuted, "recent:");
      for (const std::string& recent : recent_.paths()) {
        if (ImGui::Selectable(recent.c_str())) path_buffer_ = recent;
      }
    }
    const bool ok = button("OK", ImVec2(100, 0)) || enter;
    ImGui::SameLine();
    if (button("Cancel", ImVec2(100, 0))) ImGui::CloseCurrentPopup();
    if (ok && !path_buffer_.empty()) {
      ImGui::CloseCurrentPopup();
      if (saves) {
        save_as_from_prompt(path_buffer_);
      } else {
        start_pending(Pending::kOpen, path_buffer_);
      }
    }
    if (ImGui::IsKeyPressed(keys::kEscape, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }

  if (open_replace_prompt_) {
    ImGui::OpenPopup("Replace file?");
    open_replace_prompt_ = false;
  }
  if (ImGui::BeginPopupModal("Replace file?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s already exists.", replace_path_.string().c_str());
    ImGui::TextUnformatted("Replace it with this session? What it holds now is lost.");
    if (button("Replace", ImVec2(110, 0))) {
      ImGui::CloseCurrentPopup();
      save_from_ui(replace_path_);
    }
    ImGui::SameLine();
    if (button("Cancel", ImVec2(110, 0)) || ImGui::IsKeyPressed(keys::kEscape, false)) {
      ImGui::CloseCurrentPopup();
      status_ = "not saved: " + replace_path_.string() + " was kept";
    }
    ImGui::EndPopup();
  }

  if (open_unsaved_prompt_) {
    ImGui::OpenPopup("Unsaved changes");
    open_unsaved_prompt_ = false;
  }
  if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text(
        "%s has unsaved changes (edits or optimiser progress).",
        document_.path().empty() ? "This session" : document_.path().filename().string().c_str());
    ImGui::TextUnformatted(pending_ == Pending::kQuit ? "Save them before quitting?"
                                                      : "Save them before they are replaced?");
    const bool can_save = !document_.path().empty();
    if (button("Save", ImVec2(110, 0), can_save) && save_from_ui(document_.path())) {
      ImGui::CloseCurrentPopup();
      finish_pending();
    }
    ImGui::SameLine();
    if (button("Discard", ImVec2(110, 0))) {
      ImGui::CloseCurrentPopup();
      finish_pending();
    }
    ImGui::SameLine();
    if (button("Cancel", ImVec2(110, 0))) {
      pending_ = Pending::kNone;
      ImGui::CloseCurrentPopup();
    }
    if (ImGui::IsKeyPressed(keys::kEscape, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

}  // namespace felis::workbench
