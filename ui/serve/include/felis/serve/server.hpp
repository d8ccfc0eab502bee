// `felis serve`'s network side: one HTTP and WebSocket server (Boost.Beast) on one thread, run by
// the caller's loop between frames (poll / run_for), so that what it hands over — messages,
// downloads, uploads — reaches the workbench on the thread that draws it.
//
// Security (docs/serve.md): every request needs the token (constant-time comparison), or it gets
// 403 and no socket; the Host header must name the server (DNS rebinding), an Origin header must
// be the page's own; the page is sent with a Content-Security-Policy that allows nothing but
// itself. Caps: connections, header and message sizes, uploads, a time limit on each request and
// on a silent socket. A connection that breaks a rule is closed with a logged reason; the server
// goes on serving the others.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace felis::serve {

using ClientId = std::uint64_t;

struct ServerOptions {
  std::string bind = "127.0.0.1";        // an address, never a name
  unsigned short port = 0;               // 0: any free port (port() says which)
  std::string token;                     // 32 hex digits (make_token)
  std::size_t max_connections = 16;      // HTTP and WebSocket together
  std::size_t max_message_bytes = 4096;  // a WebSocket message from a client
  std::size_t max_upload_bytes = std::size_t{16} << 20;
  std::size_t max_header_bytes = 8192;
  std::chrono::seconds request_timeout{30};  // reading one HTTP request, or a WebSocket handshake
  std::chrono::seconds idle_timeout{120};    // a WebSocket that answers no ping for this long
  // The pieces of the page: path ("/", "/app.js") → content type and body. "{{TOKEN}}" in a body
  // is replaced by the token.
  struct Asset {
    std::string path;
    std::string content_type;
    std::string body;
  };
  std::vector<Asset> assets;
};

// 128 random bits from the OS (getrandom), as 32 hex digits.
std::string make_token();
// Equal strings, in time that does not depend on where they differ.
bool same_token(const std::string& a, const std::string& b);

struct HttpReply {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
  std::string filename;  // non-empty: sent as a download (Content-Disposition: attachment)
};

// What the server hands to its owner, on the thread that calls poll / run_for.
class ServerHost {
 public:
  virtual ~ServerHost() = default;
  // GET /download/NAME (authenticated).
  virtual HttpReply download(const std::string& name) = 0;
  // POST /upload?name=NAME with the body (authenticated, at most max_upload_bytes).
  virtual HttpReply upload(const std::string& name, std::string body) = 0;
  virtual void connected(ClientId client) = 0;
  virtual void disconnected(ClientId client) = 0;
  // A text message from a client; the host may close() the client.
  virtual void message(ClientId client, const std::string& text) = 0;
};

class Server {
 public:
  // Listens at once; throws std::runtime_error naming the address when it cannot.
  Server(ServerOptions options, ServerHost& host, std::ostream& log);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  [[nodiscard]] unsigned short port() const;
  [[nodiscard]] const ServerOptions& options() const;
  // The URL to open, with the token.
  [[nodiscard]] std::string url() const;

  // Runs what is ready without waiting; or waits up to timeout for something to happen.
  void poll();
  void run_for(std::chrono::milliseconds timeout);

  void send_text(ClientId client, std::string text);
  void send_binary(ClientId client, std::shared_ptr<const std::string> bytes);
  // True when nothing is waiting to be sent to the client (the next frame may go now).
  [[nodiscard]] bool idle(ClientId client) const;
  // Closes the client's socket with a reason, logged and sent in the close frame.
  void close(ClientId client, const std::string& reason);
  [[nodiscard]] std::vector<ClientId> clients() const;
  // Connections open now (HTTP and WebSocket).
  [[nodiscard]] std::size_t connections() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace felis::serve
