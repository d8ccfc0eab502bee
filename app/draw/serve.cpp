// `felis serve [SESSION]`'s body, in the draw library: the workbench headless (OSMesa), shown in a
// browser through felis_serve (ui/serve). Its options are registered by commands/serve.cpp.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio/ip/address.hpp>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <system_error>

#include "cli_support.hpp"
#include "draw/commands.hpp"
#include "felis/io/png_text.hpp"
#include "felis/serve/page.hpp"
#include "felis/serve/remote.hpp"
#include "felis/serve/server.hpp"
#include "felis/session/files.hpp"
#include "felis/ui/renderer.hpp"
#include "felis/workbench/out_dir.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::app::draw {

namespace {

std::atomic<int> g_stop_signal{0};

extern "C" void on_stop_signal(int signal) {
  g_stop_signal.store(signal);
}

// Ctrl+C and SIGTERM end the loop between frames (the second Ctrl+C is the default: it kills).
void catch_stop_signals() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  action.sa_flags = static_cast<int>(SA_RESETHAND);
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  ::signal(SIGPIPE, SIG_IGN);
}

std::filesystem::path checked_root(const std::string& root) {
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::canonical(root, ec);
  if (ec) throw SessionError("", "--root", root + ": " + ec.message());
  if (!std::filesystem::is_directory(canonical, ec)) {
    throw SessionError("", "--root", root + " is not a folder");
  }
  return canonical;
}

// A session the page left unsaved when the server stops: its recovery file (inside --root) is
// brought up to date, and offered when that session is next opened.
void keep_unsaved(workbench::Workbench& bench, std::ostream& err) {
  try {
    const std::filesystem::path kept = bench.autosave_now();
    if (kept.empty()) return;
    err << "felis serve: the session had unsaved changes: kept in " << kept.string()
        << " (offered when it is opened again)\n";
  } catch (const SessionError& e) {
    err << "felis serve: the session had unsaved changes and could not be kept: " << e.what()
        << '\n';
  }
}

}  // namespace

void run_serve(const ServeOptions& options, const Context& context) {
  std::ostream& err = *context.err;
  boost::system::error_code address_error;
  const auto address = boost::asio::ip::make_address(options.bind, address_error);
  if (address_error) {
    throw SessionError("", "--bind",
                       "\"" + options.bind + "\" is not an IP address (e.g. 127.0.0.1 or ::1)");
  }
  const std::filesystem::path root = checked_root(options.root);

  Session session;
  std::filesystem::path session_path;
  if (!options.session_path.empty()) {
    session_path = std::filesystem::absolute(options.session_path);
    session = load_session(session_path);
  }

  ui::RendererOptions renderer_options;
  renderer_options.backend.kind = ui::BackendKind::kHeadless;
  renderer_options.backend.width = 1280;
  renderer_options.backend.height = 800;
  renderer_options.interactive = false;  // the page's input goes into the input queue
  // A person's time (double clicks, key repeat, the animation's speed), and no blinking text
  // cursor, which would need frames while nothing happens.
  renderer_options.real_time = true;
  renderer_options.cursor_blink = false;
  std::optional<ui::Renderer> renderer;
  try {
    renderer.emplace(renderer_options);
  } catch (const std::runtime_error& e) {
    throw SessionError("", "serve", std::string("cannot draw off-screen: ") + e.what());
  }

  workbench::WorkbenchOptions wb_options;
  wb_options.presets_dir = options.presets_dir;  // read-only presets; the recent list is not kept
  // Recovery files stay in --root like every file serve writes: beside the session, and those of
  // a session with no file in the root itself.
  wb_options.recovery.enabled = true;
  wb_options.recovery.folder = root;
  workbench::Workbench bench(*renderer, wb_options);
  std::filesystem::path document_path = session_path;
  if (!session_path.empty() && io::is_png_file(session_path)) {
    document_path.clear();
    err << "felis serve: " << session_path.string()
        << " is a picture: its session opens unsaved (Save as writes it as JSON)\n";
  }
  bench.open(std::move(session), document_path);
  if (options.scale > 0.0) bench.set_scale(options.scale);
  // Paths typed in the page are relative to --root, and none may leave it.
  std::error_code ec;
  std::filesystem::current_path(root, ec);
  if (ec) throw SessionError("", "--root", root.string() + ": " + ec.message());
  bench.confine_files(workbench::OutDir(root, "--root"));
  if (!document_path.empty() && bench.path() != document_path) {
    err << "felis serve: " << document_path.string() << " is outside --root: Save writes "
        << bench.path().string() << '\n';
  }

  serve::ServerOptions server_options;
  server_options.bind = options.bind;
  server_options.port = static_cast<unsigned short>(options.port);
  server_options.token = serve::make_token();
  server_options.max_connections = static_cast<std::size_t>(options.max_connections);
  server_options.idle_timeout =
      std::chrono::seconds(static_cast<long>(std::max(1.0, options.idle_timeout)));
  server_options.assets = serve::page_assets();

  serve::RemoteOptions remote_options;
  remote_options.root = root;
  remote_options.jpeg_quality = options.jpeg_quality;
  serve::RemoteWorkbench remote(bench, *renderer, remote_options, err);
  std::optional<serve::Server> server;
  try {
    server.emplace(server_options, remote, err);
  } catch (const std::runtime_error& e) {
    throw SessionError("", "--port " + std::to_string(options.port), e.what());
  }
  remote.attach(*server);

  if (!address.is_loopback()) {
    err << "felis serve: warning: listening on " << options.bind
        << ", so the workbench is reachable from the network by anyone who has the URL; "
           "prefer the default 127.0.0.1 with an SSH tunnel (ssh -L "
        << server->port() << ":127.0.0.1:" << server->port() << " HOST)\n";
  }
  err << "felis serve: files open and save in " << root.string() << '\n';
  *context.out << "felis serve: open " << server->url() << std::endl;
  catch_stop_signals();
  while (g_stop_signal.load() == 0) {
    if (!remote.step(std::chrono::milliseconds(200))) break;
  }
  if (const int signal = g_stop_signal.load(); signal != 0) {
    err << "felis serve: stopping (" << strsignal(signal) << ")\n";
  }
  const serve::RemoteStats& stats = remote.stats();
  const double per_frame =
      stats.frames_drawn > 0 ? 1e3 / static_cast<double>(stats.frames_drawn) : 0.0;
  err << "felis serve: " << stats.frames_drawn << " frames drawn ("
      << stats.draw_seconds * per_frame << " ms each, " << stats.encode_seconds * per_frame
      << " ms to compare and encode), " << stats.frames_sent << " sent (" << stats.bytes_sent
      << " bytes), " << stats.messages << " messages, " << stats.protocol_errors << " refused\n";
  if (!bench.runner().idle()) {
    bench.send(workbench::RunCommandKind::kStop);
    bench.runner().wait_idle(10.0);
  }
  keep_unsaved(bench, err);
}

}  // namespace felis::app::draw
