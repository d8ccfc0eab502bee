// The workbench behind `felis serve`: the controlling page's input goes into the renderer's input
// queue (felis/ui/input.hpp, which takes it into ImGui a frame's worth at a time, by the same rules
// as a window's), a frame is drawn only when something may have changed (input, a resize, a
// running optimisation, the animation playing), and only the rectangle that changed is sent, to
// each page when it has taken in the last one. One page controls at a time; the others watch the
// same picture.
#pragma once

#include <chrono>
#include <cstdint>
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
  // The workbench's own (Workbench::frame_due_in), and at once after a resize or for a first page.
  [[nodiscard]] std::optional<std::chrono::steady_clock::duration> frame_due(
      std::chrono::steady_clock::time_point now) const;
  void draw_frame();
  void send_frames();
  void send_state();
  // Input that changed nothing on screen is acknowledged once the workbench has settled, so a
  // page can tell that all it sent has been taken in.
  void send_acks();
  void set_controller(std::optional<ClientId> client);
  void fit_to(const Client& client);
  // The controller's event into the input queue (a button or a key with its modifiers, a pointer
  // that moved first).
  void push_input(const InputEvent& event);

  workbench::Workbench& bench_;
  ui::Renderer& renderer_;
  RemoteOptions options_;
  std::ostream& log_;
  Server* server_ = nullptr;
  JpegEncoder encoder_;
  std::map<ClientId, Client> clients_;
  std::optional<ClientId> controller_;
  // Where the queued events leave the pointer (a button message states its position).
  double pointer_x_ = -1e30;
  double pointer_y_ = -1e30;

  ui::Image last_;  // the picture as last drawn
  std::uint64_t frame_number_ = 0;
  bool resized_ = false;
  std::chrono::steady_clock::time_point last_frame_{};
  std::map<ClientId, std::string> client_state_;  // the state message each was sent last
  RemoteStats stats_;
};

}  // namespace felis::serve
