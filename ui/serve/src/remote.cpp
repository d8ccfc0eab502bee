// The served workbench: input in, frames out.
#include "felis/serve/remote.hpp"

#include <algorithm>
#include <bitset>
#include <cctype>
#include <nlohmann/json.hpp>
#include <ostream>
#include <system_error>
#include <utility>

#include "felis/io/files.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/ui/dashboard.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/view_settings.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::serve {

namespace {

constexpr std::size_t kMaxQueuedEvents = 4096;

// An uploaded file's name as it is stored in --root: its last component, letters, digits and
// ". _ -" only; "" when nothing is left or it is not a .json or .png.
std::string upload_file_name(const std::string& name) {
  std::string base = std::filesystem::path(name).filename().string();
  std::string clean;
  for (const char c : base) {
    if (std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '_' || c == '-') {
      clean.push_back(c);
    }
  }
  while (!clean.empty() && clean.front() == '.') clean.erase(clean.begin());
  auto ends_with = [&](const char* suffix) {
    const std::string s = suffix;
    if (clean.size() <= s.size()) return false;
    std::string tail = clean.substr(clean.size() - s.size());
    std::transform(tail.begin(), tail.end(), tail.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return tail == s;
  };
  if (!ends_with(".json") && !ends_with(".png")) return {};
  return clean.substr(0, 128);
}

// "robot.png" → the robot's view; nullopt for any other name.
std::optional<ui::View> png_view(const std::string& name) {
  if (name.size() <= 4 || name.substr(name.size() - 4) != ".png") return std::nullopt;
  try {
    return ui::parse_view(name.substr(0, name.size() - 4));
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

HttpReply text_reply(int status, std::string body) {
  HttpReply reply;
  reply.status = status;
  reply.body = std::move(body) + "\n";
  return reply;
}

}  // namespace

RemoteWorkbench::RemoteWorkbench(workbench::Workbench& bench, ui::Renderer& renderer,
                                 RemoteOptions options, std::ostream& log)
    : bench_(bench),
      renderer_(renderer),
      options_(std::move(options)),
      log_(log),
      encoder_(options_.jpeg_quality) {}

RemoteWorkbench::~RemoteWorkbench() = default;

bool RemoteWorkbench::running() const {
  // Until the workbench shows the run's end (it takes up the runner's last snapshot in a frame),
  // not only until the runner is idle: a download in between would hold the best so far. A run
  // that went idle while a frame was drawn has a snapshot the workbench has not taken up yet:
  // without the next frame its result stayed off the screen and out of the document (and its
  // recovery file) until the next input.
  return !bench_.runner().idle() || bench_.run().running ||
         bench_.runner().snapshot().get() != &bench_.run();
}

std::optional<std::chrono::steady_clock::duration> RemoteWorkbench::frame_due(
    std::chrono::steady_clock::time_point now) const {
  if (resized_ || (last_.empty() && !clients_.empty())) {
    return std::chrono::steady_clock::duration::zero();
  }
  return bench_.frame_due_in(now);
}

bool RemoteWorkbench::step(std::chrono::milliseconds max_wait) {
  server_->poll();
  send_frames();
  const auto now = std::chrono::steady_clock::now();
  const auto due = frame_due(now);
  if (!due || *due > std::chrono::steady_clock::duration::zero()) {
    if (!due) send_acks();
    server_->run_for(due ? std::min(max_wait, std::chrono::ceil<std::chrono::milliseconds>(*due))
                         : max_wait);
    return !bench_.quit_confirmed();
  }
  // At most max_fps frames a second; nobody watching: two, enough to take up a run's progress.
  const double fps = clients_.empty() ? 2.0 : options_.max_fps;
  const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / fps));
  // Input is drawn at once (the frame rate is then the drawing's own); the rest is paced.
  const auto since = now - last_frame_;
  if (since < interval && renderer_.input().empty()) {
    server_->run_for(std::chrono::duration_cast<std::chrono::milliseconds>(interval - since) +
                     std::chrono::milliseconds(1));
    return !bench_.quit_confirmed();
  }
  draw_frame();
  send_frames();
  send_state();
  return !bench_.quit_confirmed();
}

void RemoteWorkbench::push_input(const InputEvent& e) {
  static_assert(kModCtrl == ui::kModCtrl && kModShift == ui::kModShift && kModAlt == ui::kModAlt &&
                kModSuper == ui::kModSuper);
  ui::InputQueue& input = renderer_.input();
  // Every message of the controller queues at least one event with its number, so that the frame
  // which takes it in acknowledges it.
  auto point = [&](double x, double y, bool always) {
    if (!always && x == pointer_x_ && y == pointer_y_) return;
    pointer_x_ = x;
    pointer_y_ = y;
    input.move(static_cast<float>(x), static_cast<float>(y), e.seq);
  };
  switch (e.kind) {
    case InputKind::kMove:
      point(e.x, e.y, true);
      return;
    case InputKind::kButton:
      point(e.x, e.y, false);
      input.set_modifiers(e.mods, e.seq);
      input.button(e.button, e.down, e.seq);
      return;
    case InputKind::kWheel: {
      ui::InputEvent wheel;
      wheel.kind = ui::InputKind::kWheel;
      wheel.x = static_cast<float>(e.dx);
      wheel.y = static_cast<float>(e.dy);
      wheel.tag = e.seq;
      input.push(std::move(wheel));
      return;
    }
    case InputKind::kKey:
      input.set_modifiers(e.mods, e.seq);
      input.key(e.key, e.down, e.seq);
      return;
    case InputKind::kText:
      input.text(e.text, e.seq);
      return;
    case InputKind::kPaste: {
      // The text becomes the clipboard, then Ctrl+V pastes it where the workbench has focus.
      ui::InputEvent clip;
      clip.kind = ui::InputKind::kClipboard;
      clip.text = e.text;
      clip.tag = e.seq;
      input.push(std::move(clip));
      const int mods = input.queued_modifiers();
      input.set_modifiers(ui::kModCtrl, e.seq);
      input.key('V', true, e.seq);
      input.key('V', false, e.seq);
      input.set_modifiers(mods, e.seq);
      return;
    }
    case InputKind::kLeave: {
      pointer_x_ = pointer_y_ = -1e30;
      ui::InputEvent leave;
      leave.kind = ui::InputKind::kLeave;
      leave.tag = e.seq;
      input.push(std::move(leave));
      return;
    }
    case InputKind::kHello:
    case InputKind::kSize:
    case InputKind::kTake:
      return;
  }
}

void RemoteWorkbench::draw_frame() {
  const auto now = std::chrono::steady_clock::now();
  last_frame_ = now;
  bench_.frame();
  if (const std::uint64_t tag = renderer_.frame_input().tag; tag != 0 && controller_) {
    if (const auto it = clients_.find(*controller_); it != clients_.end()) {
      it->second.shown = std::max(it->second.shown, tag);
    }
  }
  if (auto copied = renderer_.take_copied(); copied && controller_ && server_ != nullptr) {
    constexpr std::size_t kMaxClipboardBytes = std::size_t{1} << 20;
    if (copied->size() <= kMaxClipboardBytes) {
      server_->send_text(*controller_,
                         nlohmann::json{{"t", "clipboard"}, {"text", *copied}}.dump(
                             -1, ' ', false, nlohmann::json::error_handler_t::replace));
    }
  }
  ui::Image image = renderer_.read_pixels();
  bench_.end_frame();
  const auto drawn = std::chrono::steady_clock::now();
  stats_.draw_seconds += std::chrono::duration<double>(drawn - now).count();
  ++frame_number_;
  ++stats_.frames_drawn;
  Rect changed = resized_ ? Rect{0, 0, image.width, image.height} : changed_rect(last_, image);
  resized_ = false;
  if (!changed.empty()) {
    for (auto& [id, client] : clients_) client.pending = client.pending.united(changed);
  }
  last_ = std::move(image);
  stats_.encode_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - drawn).count();
  for (const auto& path : bench_.take_written())
    log_ << "felis serve: wrote " << path.string() << '\n';
  if (std::string error = bench_.take_write_error(); !error.empty()) {
    log_ << "felis serve: a write was refused: " << error << '\n';
  }
}

void RemoteWorkbench::send_frames() {
  if (last_.empty() || server_ == nullptr) return;
  const auto start = std::chrono::steady_clock::now();
  std::optional<std::pair<Rect, std::string>> encoded;  // rectangles shared by several pages
  for (auto& [id, client] : clients_) {
    if (client.pending.empty() || !server_->idle(id)) continue;
    Rect r = client.pending;
    r.x = std::clamp(r.x, 0, last_.width - 1);
    r.y = std::clamp(r.y, 0, last_.height - 1);
    r.w = std::min(r.w, last_.width - r.x);
    r.h = std::min(r.h, last_.height - r.y);
    if (!encoded || !(encoded->first == r)) encoded.emplace(r, encoder_.encode(last_, r));
    FrameHeader header;
    header.frame = static_cast<std::uint32_t>(frame_number_);
    header.ack = static_cast<std::uint32_t>(client.shown);
    header.width = static_cast<std::uint16_t>(last_.width);
    header.height = static_cast<std::uint16_t>(last_.height);
    header.x = static_cast<std::uint16_t>(r.x);
    header.y = static_cast<std::uint16_t>(r.y);
    header.w = static_cast<std::uint16_t>(r.w);
    header.h = static_cast<std::uint16_t>(r.h);
    auto bytes = std::make_shared<const std::string>(frame_message(header, encoded->second));
    stats_.bytes_sent += bytes->size();
    ++stats_.frames_sent;
    server_->send_binary(id, std::move(bytes));
    client.pending = {};
    client.told = client.shown;
  }
  stats_.encode_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void RemoteWorkbench::send_acks() {
  for (auto& [id, client] : clients_) {
    if (client.shown <= client.told || !client.pending.empty() || !server_->idle(id)) continue;
    client.told = client.shown;
    server_->send_text(id, nlohmann::json{{"t", "ack"}, {"seq", client.shown}}.dump());
  }
}

void RemoteWorkbench::send_state() {
  if (server_ == nullptr) return;
  const std::filesystem::path& file = bench_.path();
  std::string shown_file;
  if (!file.empty()) {
    std::error_code ec;
    const auto relative = std::filesystem::relative(file, options_.root, ec);
    shown_file = ec ? file.filename().string() : relative.string();
  }
  // The recovery file the "Recovered changes" prompt offers ("" when none), as file is named.
  std::string recovery;
  if (const workbench::Recovery* offer = bench_.recovery_offer(); offer != nullptr) {
    std::error_code ec;
    const auto relative = std::filesystem::relative(offer->file, options_.root, ec);
    recovery = ec ? offer->file.filename().string() : relative.string();
  }
  for (auto& [id, client] : clients_) {
    nlohmann::json state = {{"t", "state"},
                            {"you", id},
                            {"control", controller_ == id},
                            {"controller", controller_ ? *controller_ : 0},
                            {"clients", clients_.size()},
                            {"file", shown_file},
                            {"modified", bench_.modified()},
                            {"running", running()},
                            {"recovery", recovery}};
    std::string text = state.dump();
    if (text == client_state_[id]) continue;
    client_state_[id] = text;
    server_->send_text(id, std::move(text));
  }
}

void RemoteWorkbench::set_controller(std::optional<ClientId> client) {
  if (controller_ == client) return;
  controller_ = client;
  // Whatever the last controller held is let go (ImGui sees the release in the next frame).
  renderer_.input().reset();
  pointer_x_ = pointer_y_ = -1e30;
  if (client) {
    log_ << "felis serve: client " << *client << " controls the workbench\n";
    fit_to(clients_.at(*client));
  }
  send_state();
}

void RemoteWorkbench::fit_to(const Client& client) {
  if (client.width <= 0 || client.height <= 0) return;
  // The workbench needs its minimum size; a smaller page scales the picture down.
  const int w =
      std::clamp(client.width, static_cast<int>(workbench::kMinWindowWidth), kMaxFrameSide);
  const int h =
      std::clamp(client.height, static_cast<int>(workbench::kMinWindowHeight), kMaxFrameSide);
  ui::RenderBackend& backend = renderer_.backend();
  if (backend.width() == w && backend.height() == h) return;
  backend.resize(w, h);
  resized_ = true;
}

void RemoteWorkbench::connected(ClientId client) {
  Client& c = clients_[client];
  c.pending = last_.empty() ? Rect{} : Rect{0, 0, last_.width, last_.height};
  if (!controller_) {
    set_controller(client);
  } else {
    send_state();
  }
}

void RemoteWorkbench::disconnected(ClientId client) {
  clients_.erase(client);
  client_state_.erase(client);
  if (controller_ == client) {
    // The page that watched longest takes over; closing a tab stops nothing that runs.
    set_controller(clients_.empty() ? std::nullopt : std::optional(clients_.begin()->first));
  }
  send_state();
}

void RemoteWorkbench::message(ClientId client, const std::string& text) {
  ++stats_.messages;
  const auto it = clients_.find(client);
  if (it == clients_.end()) return;
  Client& c = it->second;
  InputEvent event;
  try {
    event = parse_message(text);
    c.order.check(event);
  } catch (const ProtocolError& e) {
    ++stats_.protocol_errors;
    server_->close(client, e.what());
    return;
  }
  switch (event.kind) {
    case InputKind::kHello:
    case InputKind::kSize:
      c.width = event.width;
      c.height = event.height;
      c.shown = event.seq;
      if (controller_ == client) fit_to(c);
      return;
    case InputKind::kTake:
      c.shown = event.seq;
      set_controller(client);
      return;
    default:
      break;
  }
  if (controller_ != client) {
    c.shown = event.seq;  // a watching page's input moves nothing
    return;
  }
  if (renderer_.input().size() >= kMaxQueuedEvents) {
    ++stats_.protocol_errors;
    server_->close(client, "over " + std::to_string(kMaxQueuedEvents) + " input events waiting");
    return;
  }
  push_input(event);
}

HttpReply RemoteWorkbench::download(const std::string& name) {
  const std::filesystem::path& file = bench_.path();
  const std::string stem = file.empty() ? std::string("session") : file.stem().string();
  HttpReply reply;
  try {
    if (name == "session.json") {
      reply.content_type = "application/json";
      reply.body = dump_session(bench_.session_with_run());
      reply.filename = stem + ".json";
    } else if (name == "trajectory.csv") {
      reply.content_type = "text/csv; charset=utf-8";
      reply.body = bench_.export_bytes(workbench::ExportKind::kTrajectoryCsv);
      reply.filename = stem + "-trajectory.csv";
    } else if (const auto view = png_view(name)) {
      // The dashboard, or one view (robot.png, torques.png …), as the Export menu writes them.
      reply.content_type = "image/png";
      reply.body = *view == ui::View::kDashboard
                       ? bench_.export_bytes(workbench::ExportKind::kDashboardPng)
                       : bench_.export_bytes(workbench::ExportKind::kViewPng, *view);
      reply.filename =
          stem + (*view == ui::View::kDashboard ? "" : "-" + name.substr(0, name.size() - 4)) +
          ".png";
      resized_ = true;  // the snapshot drew into the frame: the next frame is sent whole
    } else {
      return text_reply(404, "no download named " + name.substr(0, 64) +
                                 " (session.json, trajectory.csv, dashboard.png, robot.png, "
                                 "torques.png, angles.png, euler.png, rates.png, "
                                 "convergence.png)");
    }
  } catch (const SessionError& e) {
    return text_reply(500, std::string("could not make ") + name + ": " + e.what());
  }
  log_ << "felis serve: sent " << reply.filename << " (" << reply.body.size() << " bytes)\n";
  return reply;
}

HttpReply RemoteWorkbench::upload(const std::string& name, std::string body) {
  const std::string file_name = upload_file_name(name);
  if (file_name.empty()) {
    return text_reply(400, "an upload needs ?name=FILE.json (or a .png Felis wrote), got \"" +
                               name.substr(0, 64) + "\"");
  }
  try {
    parse_session(session_text(body, file_name), file_name);
  } catch (const SessionError& e) {
    return text_reply(400, e.what());
  }
  // Kept in --root under its name, or NAME-2, NAME-3 … beside a file of that name: an upload
  // never replaces a file, not even one that appears while it is written.
  std::filesystem::path path;
  try {
    path = io::write_new_file(options_.root / std::filesystem::path(file_name), body);
  } catch (const SessionError& e) {
    return text_reply(409, e.what());
  }
  log_ << "felis serve: wrote the upload " << path.string() << '\n';
  bench_.open_from_prompt(path);
  return text_reply(200, "uploaded as " + path.filename().string() +
                             "; the workbench opens it (asking first if the session shown has "
                             "unsaved changes)");
}

}  // namespace felis::serve
