// The workbench behind `felis serve`: the pages' input goes into ImGui's IO one frame at a time
// (a press and its release never fall in one frame), a frame is drawn only when something may have
// changed (input, a resize, a running optimisation, the animation playing), and only the rectangle
// that changed is sent, to each page when it has taken in the last one. One page controls at a
// time; the others watch the same picture.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "felis/serve/frames.hpp"
#include "felis/serve/protocol.hpp"
#include "felis/serve/server.hpp"
#include "felis/ui/backend.hpp"

namespace felis::ui {
class Renderer;
}
namespace felis::workbench {
class Workbench;
}

namespace felis::serve {

struct RemoteOptions {
  std::filesystem::path root;  // uploads are written here (the workbench is confined to it)
  int jpeg_quality = 85;
  double max_fps = 60.0;  // frames drawn per second at most while something moves
};

// Counters for the log, the tests and the benchmark.
struct RemoteStats {
  std::uint64_t frames_drawn = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t messages = 0;
  std::uint64_t protocol_errors = 0;
  double draw_seconds = 0.0;    // drawing frames and reading their pixels back
  double encode_seconds = 0.0;  // comparing them and encoding what changed
};

class RemoteWorkbench : public ServerHost {
 public:
  RemoteWorkbench(workbench::Workbench& bench, ui::Renderer& renderer, RemoteOptions options,
                  std::ostream& log);
  ~RemoteWorkbench() override;
  RemoteWorkbench(const RemoteWorkbench&) = delete;
  RemoteWorkbench& operator=(const RemoteWorkbench&) = delete;

  void attach(Server& server) { server_ = &server; }
  // One turn: the network, then a frame when one is due, then the frames that can go out; waits
  // (at most max_wait) when nothing is due. False once the workbench has quit.
  bool step(std::chrono::milliseconds max_wait = std::chrono::milliseconds(500));
  [[nodiscard]] const RemoteStats& stats() const { return stats_; }
  [[nodiscard]] std::optional<ClientId> controller() const { return controller_; }

  // ServerHost
  HttpReply download(const std::string& name) override;
  HttpReply upload(const std::string& name, std::string body) override;
  void connected(ClientId client) override;
  void disconnected(ClientId client) override;
  void message(ClientId client, const std::string& text) override;

 private:
  struct Client {
    SequenceCheck order;
    std::uint64_t shown = 0;  // the last of its input the workbench has taken in
    std::uint64_t told = 0;   // the last `shown` it was sent (in a frame or an ack)
    Rect pending;             // what changed since its last frame
    int width = 0;            // its view
    int height = 0;
  };
  [[nodiscard]] bool running() const;
  [[nodiscard]] bool busy() const;
  [[nodiscard]] bool frame_due() const;
  void draw_frame();
  void send_frames();
  void send_state();
  // Input that changed nothing on screen is acknowledged once the workbench has settled, so a
  // page can tell that all it sent has been taken in.
  void send_acks();
  void set_controller(std::optional<ClientId> client);
  void release_input();
  void fit_to(const Client& client);
  // Takes queued events into this frame's input until one would undo a change made this frame.
  void take_events();

  workbench::Workbench& bench_;
  ui::Renderer& renderer_;
  RemoteOptions options_;
  std::ostream& log_;
  Server* server_ = nullptr;
  JpegEncoder encoder_;
  std::map<ClientId, Client> clients_;
  std::optional<ClientId> controller_;
  std::deque<InputEvent> events_;  // the controller's, not yet in a frame

  // ImGui's input as the controller left it.
  float mouse_x_ = -1e30f;
  float mouse_y_ = -1e30f;
  bool buttons_[3] = {false, false, false};
  bool keys_[kMaxKeyCode + 1] = {};
  int mods_ = 0;
  float wheel_x_ = 0.0f;
  float wheel_y_ = 0.0f;
  std::string characters_;
  // ImGui's clipboard: what the page pasted, and what the workbench copied (sent to the
  // controlling page, which puts it on the person's clipboard).
  std::string clipboard_;
  bool copied_ = false;
  static const char* get_clipboard(void* self);
  static void set_clipboard(void* self, const char* text);

  ui::Image last_;  // the picture as last drawn
  std::uint64_t frame_number_ = 0;
  int settle_ = 2;  // frames still to draw after a change (ImGui may need more than one)
  bool resized_ = false;
  std::chrono::steady_clock::time_point last_frame_{};
  std::map<ClientId, std::string> client_state_;  // the state message each was sent last
  RemoteStats stats_;
};

}  // namespace felis::serve
