// The HTTP and WebSocket server (Boost.Beast over Boost.Asio, one io_context run by the caller).
#include "felis/serve/server.hpp"

#include <sys/random.h>

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it

#include <array>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cerrno>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <utility>

namespace felis::serve {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

std::string make_token() {
  unsigned char bytes[16];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = ::getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("getrandom failed: ") + std::strerror(errno));
    }
    got += static_cast<std::size_t>(n);
  }
  static const char kHex[] = "0123456789abcdef";
  std::string token;
  for (const unsigned char b : bytes) {
    token.push_back(kHex[b >> 4]);
    token.push_back(kHex[b & 15]);
  }
  return token;
}

bool same_token(const std::string& a, const std::string& b) {
  // Compares every byte of the longer one whatever the first difference.
  const std::size_t n = std::max(a.size(), b.size());
  unsigned difference = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    difference |= static_cast<unsigned>(x ^ y);
  }
  return difference == 0 && !a.empty();
}

namespace {

std::string_view view_of(beast::string_view text) {
  return {text.data(), text.size()};
}

// "/path?a=1&b=x%20y" → path and decoded parameters (the first of each name).
struct Target {
  std::string path;
  std::map<std::string, std::string> query;
};

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::optional<std::string> percent_decoded(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hex_digit(text[i + 1]);
      const int lo = hex_digit(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else if (text[i] == '+') {
      out.push_back(' ');
    } else {
      out.push_back(text[i]);
    }
  }
  return out;
}

std::optional<Target> parse_target(std::string_view target) {
  Target t;
  const std::size_t q = target.find('?');
  t.path = std::string(target.substr(0, q));
  if (q == std::string_view::npos) return t;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const std::size_t amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const std::size_t eq = pair.find('=');
    const auto name = percent_decoded(pair.substr(0, eq));
    const auto value = percent_decoded(eq == std::string_view::npos ? "" : pair.substr(eq + 1));
    if (!name || !value) return std::nullopt;
    t.query.emplace(*name, *value);
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return t;
}

// The Host header names this server: "localhost" or an IP literal, with its port. A name that
// resolves here (DNS rebinding) is refused.
bool host_is_ours(std::string_view host, unsigned short port) {
  const std::string suffix = ":" + std::to_string(port);
  if (host.size() <= suffix.size() || host.substr(host.size() - suffix.size()) != suffix) {
    return false;
  }
  std::string name(host.substr(0, host.size() - suffix.size()));
  if (name == "localhost") return true;
  if (name.size() > 2 && name.front() == '[' && name.back() == ']') {
    name = name.substr(1, name.size() - 2);
  }
  boost::system::error_code ec;
  asio::ip::make_address(name, ec);
  return !ec;
}

}  // namespace

class WsSession;

struct Server::Impl {
  Impl(ServerOptions o, ServerHost& h, std::ostream& l)
      : options(std::move(o)), host(h), log(l), acceptor(io) {}

  ServerOptions options;
  ServerHost& host;
  std::ostream& log;
  std::size_t connections = 0;
  ClientId next_id = 1;
  bool stopping = false;
  std::map<ClientId, std::shared_ptr<WsSession>> clients;
  asio::io_context io;
  tcp::acceptor acceptor;
  unsigned short port = 0;

  void note(const std::string& line) const { log << "felis serve: " << line << std::endl; }
  void accept();
};

namespace {

// Counts a connection while it is open.
class Counted {
 public:
  explicit Counted(Server::Impl& impl) : impl_(impl) { ++impl_.connections; }
  ~Counted() { --impl_.connections; }
  Counted(const Counted&) = delete;
  Counted& operator=(const Counted&) = delete;

 private:
  Server::Impl& impl_;
};

std::string peer_of(const tcp::socket& socket) {
  boost::system::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  if (ec) return "?";
  return endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

}  // namespace

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(beast::tcp_stream stream, Server::Impl& impl, std::string peer)
      : ws_(std::move(stream)), impl_(impl), count_(impl), peer_(std::move(peer)) {}

  void start(http::request<http::empty_body> request) {
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout timeout{};
    timeout.handshake_timeout = impl_.options.request_timeout;
    timeout.idle_timeout = impl_.options.idle_timeout;
    timeout.keep_alive_pings = true;
    ws_.set_option(timeout);
    ws_.read_message_max(impl_.options.max_message_bytes);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& response) { response.set(http::field::server, "felis"); }));
    ws_.async_accept(request,
                     [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  void send(std::shared_ptr<const std::string> bytes, bool binary) {
    if (closing_) return;
    queued_bytes_ += bytes->size();
    queue_.push_back({std::move(bytes), binary});
    // A page that does not read what it is sent is cut off before it holds the server's memory.
    constexpr std::size_t kMaxQueuedBytes = std::size_t{64} << 20;
    if (queue_.size() > 1024 || queued_bytes_ > kMaxQueuedBytes) {
      close("it does not read what it is sent (" + std::to_string(queue_.size()) +
            " messages waiting)");
      return;
    }
    if (!writing_) write_next();
  }

  [[nodiscard]] bool idle() const { return !writing_ && queue_.empty(); }

  void close(const std::string& reason) {
    if (closing_) return;
    closing_ = true;
    impl_.note("closing client " + std::to_string(id_) + " (" + peer_ + "): " + reason);
    close_reason_ = reason.substr(0, 120);  // a close frame holds 123 bytes of reason
    // What waits is dropped; a message being written stays until its write ends.
    while (queue_.size() > (writing_ ? 1u : 0u)) {
      queued_bytes_ -= queue_.back().bytes->size();
      queue_.pop_back();
    }
    if (!writing_) do_close();
  }

 private:
  struct Outgoing {
    std::shared_ptr<const std::string> bytes;
    bool binary;
  };

  void on_accept(beast::error_code ec) {
    if (ec) {
      impl_.note("WebSocket handshake with " + peer_ + " failed: " + ec.message());
      return;
    }
    id_ = impl_.next_id++;
    impl_.clients[id_] = shared_from_this();
    registered_ = true;
    impl_.note("client " + std::to_string(id_) + " (" + peer_ + ") connected");
    impl_.host.connected(id_);
    read();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      std::string why;
      if (ec == websocket::error::message_too_big) {
        why = "a message over " + std::to_string(impl_.options.max_message_bytes) + " bytes";
      } else if (ec == websocket::error::closed) {
        why = "closed by the page";
      } else if (ec == asio::error::eof || ec == asio::error::connection_reset ||
                 ec == asio::error::not_connected) {
        why = "the page went away";
      } else if (ec == beast::error::timeout) {
        why = "silent for " + std::to_string(impl_.options.idle_timeout.count()) + " s";
      } else {
        why = ec.message();
      }
      finish(why);
      return;
    }
    if (!ws_.got_text()) {
      buffer_.consume(buffer_.size());
      close("a binary message (the page sends text)");
      read();
      return;
    }
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (!closing_ && !impl_.stopping) impl_.host.message(id_, text);
    read();  // also after close(): the read ends when the close handshake does
  }

  void write_next() {
    writing_ = true;
    ws_.binary(queue_.front().binary);
    ws_.async_write(
        asio::buffer(*queue_.front().bytes),
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(beast::error_code ec) {
    writing_ = false;
    if (!queue_.empty()) {
      queued_bytes_ -= queue_.front().bytes->size();
      queue_.pop_front();
    }
    if (ec) return;  // the read side sees the broken socket and finishes
    if (closing_) {
      do_close();
    } else if (!queue_.empty()) {
      write_next();
    }
  }

  void do_close() {
    if (close_sent_) return;
    close_sent_ = true;
    ws_.async_close(websocket::close_reason(websocket::close_code::policy_error, close_reason_),
                    [self = shared_from_this()](beast::error_code) {
                      beast::error_code ignored;
                      beast::get_lowest_layer(self->ws_).socket().close(ignored);
                    });
  }

  void finish(const std::string& why) {
    if (!registered_) return;
    registered_ = false;
    if (!closing_) impl_.note("client " + std::to_string(id_) + " (" + peer_ + "): " + why);
    const auto self = shared_from_this();  // alive until this call returns
    impl_.clients.erase(id_);
    if (!impl_.stopping) impl_.host.disconnected(id_);
  }

  websocket::stream<beast::tcp_stream> ws_;
  Server::Impl& impl_;
  Counted count_;
  std::string peer_;
  ClientId id_ = 0;
  bool registered_ = false;
  beast::flat_buffer buffer_;
  std::deque<Outgoing> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool closing_ = false;
  bool close_sent_ = false;
  std::string close_reason_;
};

namespace {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, Server::Impl& impl)
      : peer_(peer_of(socket)), stream_(std::move(socket)), impl_(impl), count_(impl) {}

  void start() {
    header_.emplace();
    header_->header_limit(static_cast<std::uint32_t>(impl_.options.max_header_bytes));
    // The body's size is judged after the header (413 for an upload over the cap, with a reason).
    header_->body_limit(std::numeric_limits<std::uint64_t>::max());
    stream_.expires_after(impl_.options.request_timeout);
    http::async_read_header(
        stream_, buffer_, *header_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_header(ec); });
  }

 private:
  void refuse(int status, const std::string& why) {
    impl_.note("refused " + std::string(view_of(header_->get().method_string())) + " " +
               std::string(view_of(header_->get().target()).substr(0, 80)) + " from " + peer_ +
               ": " + why);
    HttpReply reply;
    reply.status = status;
    reply.body = why + "\n";
    respond(std::move(reply));
  }

  void on_header(beast::error_code ec) {
    if (ec) {
      if (ec != http::error::end_of_stream) {
        impl_.note("a request from " + peer_ + " could not be read: " + ec.message());
      }
      return;
    }
    const auto& request = header_->get();
    const std::string host(view_of(request[http::field::host]));
    if (!host_is_ours(host, impl_.port)) {
      refuse(403, "the Host header \"" + host.substr(0, 80) +
                      "\" does not name this server (use 127.0.0.1 or localhost and its port)");
      return;
    }
    host_ = host;
    if (const auto origin = request.find(http::field::origin); origin != request.end()) {
      if (view_of(origin->value()) != "http://" + host) {
        refuse(403, "the Origin \"" + std::string(view_of(origin->value()).substr(0, 80)) +
                        "\" is not this server's page");
        return;
      }
    }
    const auto target = parse_target(view_of(request.target()));
    if (!target) {
      refuse(400, "a malformed request target");
      return;
    }
    const auto token = target->query.find("token");
    if (token == target->query.end() || !same_token(token->second, impl_.options.token)) {
      refuse(403, token == target->query.end() ? "no token" : "a wrong token");
      return;
    }
    const std::string& path = target->path;
    if (path == "/ws") {
      if (!websocket::is_upgrade(request)) {
        refuse(400, "/ws takes a WebSocket upgrade only");
        return;
      }
      const auto session = std::make_shared<WsSession>(std::move(stream_), impl_, peer_);
      session->start(header_->release());
      return;
    }
    if (path == "/upload") {
      if (request.method() != http::verb::post) {
        refuse(405, "/upload takes POST");
        return;
      }
      const auto name = target->query.find("name");
      upload_name_ = name == target->query.end() ? std::string() : name->second;
      if (const auto length = header_->content_length();
          length && *length > impl_.options.max_upload_bytes) {
        refuse(413, "an upload of " + std::to_string(*length) + " bytes (at most " +
                        std::to_string(impl_.options.max_upload_bytes) + ")");
        return;
      }
      body_.emplace(std::move(*header_));
      body_->body_limit(impl_.options.max_upload_bytes);
      http::async_read(
          stream_, buffer_, *body_,
          [self = shared_from_this()](beast::error_code e, std::size_t) { self->on_body(e); });
      return;
    }
    if (request.method() != http::verb::get) {
      refuse(405, std::string(view_of(request.method_string())) + " is not served here");
      return;
    }
    if (path.rfind("/download/", 0) == 0) {
      respond(impl_.host.download(path.substr(10)));
      return;
    }
    for (const auto& asset : impl_.options.assets) {
      if (asset.path != path) continue;
      HttpReply reply;
      reply.content_type = asset.content_type;
      reply.body = asset.body;
      for (std::size_t at; (at = reply.body.find("{{TOKEN}}")) != std::string::npos;) {
        reply.body.replace(at, 9, impl_.options.token);
      }
      respond(std::move(reply));
      return;
    }
    refuse(404, "nothing is served at " + path.substr(0, 80));
  }

  void on_body(beast::error_code ec) {
    if (ec == http::error::body_limit) {
      HttpReply reply;
      reply.status = 413;
      reply.body = "an upload over " + std::to_string(impl_.options.max_upload_bytes) + " bytes\n";
      impl_.note("refused an upload from " + peer_ + ": over the cap");
      respond(std::move(reply));
      return;
    }
    if (ec) {
      impl_.note("an upload from " + peer_ + " could not be read: " + ec.message());
      return;
    }
    respond(impl_.host.upload(upload_name_, body_->release().body()));
  }

  void respond(HttpReply reply) {
    auto response = std::make_shared<http::response<http::string_body>>();
    response->version(11);
    response->result(static_cast<http::status>(reply.status));
    response->set(http::field::server, "felis");
    response->set(http::field::content_type, reply.content_type);
    response->set(http::field::cache_control, "no-store");
    response->set("X-Content-Type-Options", "nosniff");
    response->set("Referrer-Policy", "no-referrer");
    response->set("X-Frame-Options", "DENY");
    response->set("Content-Security-Policy",
                  "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: "
                  "data:; connect-src 'self' ws://" +
                      host_ + "; form-action 'none'; frame-ancestors 'none'; base-uri 'none'");
    if (!reply.filename.empty()) {
      response->set(http::field::content_disposition,
                    "attachment; filename=\"" + reply.filename + "\"");
    }
    response->keep_alive(false);
    response->body() = std::move(reply.body);
    response->prepare_payload();
    stream_.expires_after(impl_.options.request_timeout);
    http::async_write(stream_, *response,
                      [self = shared_from_this(), response](beast::error_code ec, std::size_t) {
                        beast::error_code ignored;
                        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                        if (!ec) self->linger();
                      });
  }

  // What the client still sends (a refused upload's body) is read and dropped for a few seconds,
  // so that closing the socket does not reset the connection before the client read the answer.
  void linger() {
    stream_.expires_after(std::chrono::seconds(5));
    stream_.async_read_some(asio::buffer(drain_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                              self->drained_ += n;
                              if (!ec && self->drained_ < (std::size_t{64} << 20)) self->linger();
                            });
  }

  std::string peer_;
  beast::tcp_stream stream_;
  Server::Impl& impl_;
  Counted count_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> header_;
  std::optional<http::request_parser<http::string_body>> body_;
  std::string host_;
  std::string upload_name_;
  std::array<char, 16384> drain_{};
  std::size_t drained_ = 0;
};

}  // namespace

void Server::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec != asio::error::operation_aborted) note("accept failed: " + ec.message());
    } else if (connections >= options.max_connections) {
      note("refused a connection from " + peer_of(socket) + ": " + std::to_string(connections) +
           " are open (the cap)");
      beast::error_code ignored;
      socket.close(ignored);
    } else {
      std::make_shared<HttpSession>(std::move(socket), *this)->start();
    }
    if (acceptor.is_open()) accept();
  });
}

Server::Server(ServerOptions options, ServerHost& host, std::ostream& log)
    : impl_(std::make_unique<Impl>(std::move(options), host, log)) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(impl_->options.bind, ec);
  if (ec) throw std::runtime_error("--bind " + impl_->options.bind + " is not an IP address");
  const tcp::endpoint endpoint(address, impl_->options.port);
  const std::string where = impl_->options.bind + ":" + std::to_string(impl_->options.port);
  impl_->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(endpoint, ec);
  if (!ec) impl_->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("cannot listen at " + where + ": " + ec.message());
  impl_->port = impl_->acceptor.local_endpoint().port();
  impl_->accept();
}

Server::~Server() {
  impl_->stopping = true;
  boost::system::error_code ignored;
  impl_->acceptor.close(ignored);
  impl_->clients.clear();
}

unsigned short Server::port() const {
  return impl_->port;
}
const ServerOptions& Server::options() const {
  return impl_->options;
}

std::string Server::url() const {
  const auto address = asio::ip::make_address(impl_->options.bind);
  std::string host = address.is_unspecified() ? std::string(address.is_v6() ? "[::1]" : "127.0.0.1")
                                              : (address.is_v6() ? "[" + address.to_string() + "]"
                                                                 : address.to_string());
  return "http://" + host + ":" + std::to_string(impl_->port) + "/?token=" + impl_->options.token;
}

void Server::poll() {
  impl_->io.poll();
}

void Server::run_for(std::chrono::milliseconds timeout) {
  impl_->io.run_one_for(timeout);
  impl_->io.poll();
}

void Server::send_text(ClientId client, std::string text) {
  if (const auto it = impl_->clients.find(client); it != impl_->clients.end()) {
    it->second->send(std::make_shared<const std::string>(std::move(text)), false);
  }
}

void Server::send_binary(ClientId client, std::shared_ptr<const std::string> bytes) {
  if (const auto it = impl_->clients.find(client); it != impl_->clients.end()) {
    it->second->send(std::move(bytes), true);
  }
}

bool Server::idle(ClientId client) const {
  const auto it = impl_->clients.find(client);
  return it != impl_->clients.end() && it->second->idle();
}

void Server::close(ClientId client, const std::string& reason) {
  if (const auto it = impl_->clients.find(client); it != impl_->clients.end()) {
    it->second->close(reason);
  }
}

std::vector<ClientId> Server::clients() const {
  std::vector<ClientId> ids;
  for (const auto& [id, session] : impl_->clients) ids.push_back(id);
  return ids;
}

std::size_t Server::connections() const {
  return impl_->connections;
}

}  // namespace felis::serve
