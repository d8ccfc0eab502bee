// A small HTTP and WebSocket client (Boost.Beast) for the server tests: every read has a time
// limit, so a server that wedges fails the test instead of hanging it.
#pragma once

#include <utility>  // before Asio (Boost 1.74's awaitable.hpp)

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <map>
#include <optional>
#include <string>

namespace felis::serve::testing {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

struct Reply {
  int status = 0;  // 0: no answer
  std::string body;
  std::map<std::string, std::string> headers;
};

inline Reply request(unsigned short port, http::verb method, const std::string& target,
                     const std::map<std::string, std::string>& headers = {},
                     std::string body = {}) {
  asio::io_context io;
  beast::tcp_stream stream(io);
  Reply reply;
  beast::error_code ec;
  stream.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port), ec);
  if (ec) return reply;
  http::request<http::string_body> req(method, target, 11);
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  for (const auto& [name, value] : headers) req.set(name, value);
  req.body() = std::move(body);
  req.prepare_payload();
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(std::size_t{64} << 20);
  // The answer is read while the request is written: a server may answer (413) before the body.
  http::async_write(stream, req, [&](beast::error_code, std::size_t) {});
  http::async_read(stream, buffer, parser, [&](beast::error_code, std::size_t) {});
  io.run_for(std::chrono::seconds(30));
  if (!parser.is_done()) return reply;
  const auto& res = parser.get();
  reply.status = static_cast<int>(res.result_int());
  reply.body = res.body();
  for (const auto& field : res) {
    reply.headers[std::string(field.name_string().data(), field.name_string().size())] =
        std::string(field.value().data(), field.value().size());
  }
  return reply;
}

struct Message {
  bool binary = false;
  std::string data;
};

class WsClient {
 public:
  // Connects and upgrades; false (and why()) when the server refuses.
  bool connect(unsigned short port, const std::string& target, const std::string& origin) {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port),
                                         ec);
    if (ec) {
      why_ = ec.message();
      return false;
    }
    ws_.set_option(websocket::stream_base::decorator([origin](websocket::request_type& req) {
      if (!origin.empty()) req.set(http::field::origin, origin);
    }));
    websocket::response_type response;
    ws_.handshake(response, "127.0.0.1:" + std::to_string(port), target, ec);
    status_ = static_cast<int>(response.result_int());
    if (ec) {
      why_ = ec.message();
      return false;
    }
    ws_.read_message_max(std::size_t{64} << 20);
    return true;
  }
  [[nodiscard]] int status() const { return status_; }
  [[nodiscard]] const std::string& why() const { return why_; }

  bool send_text(const std::string& text) {
    beast::error_code ec;
    ws_.text(true);
    ws_.write(asio::buffer(text), ec);
    return !ec;
  }
  bool send_binary(const std::string& bytes) {
    beast::error_code ec;
    ws_.binary(true);
    ws_.write(asio::buffer(bytes), ec);
    return !ec;
  }
  // The next message, or nullopt after the time limit or when the socket closed (closed() and
  // close_reason() say).
  std::optional<Message> read(std::chrono::milliseconds limit) {
    beast::flat_buffer buffer;
    std::optional<Message> message;
    bool done = false;
    ws_.async_read(buffer, [&](beast::error_code ec, std::size_t) {
      done = true;
      if (ec) {
        closed_ = true;
        close_reason_ = ws_.reason().reason.c_str();
        close_code_ = ws_.reason().code;
        return;
      }
      message = Message{ws_.got_binary(), beast::buffers_to_string(buffer.data())};
    });
    io_.restart();
    io_.run_for(limit);
    if (!done) {
      // The read is abandoned with the socket.
      beast::error_code ignored;
      beast::get_lowest_layer(ws_).socket().cancel(ignored);
      io_.restart();
      io_.run_for(std::chrono::milliseconds(200));
    }
    return message;
  }
  // Reads until a message of the kind wanted (a frame: binary) or the time limit.
  std::optional<Message> read_until(bool binary, std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      auto m = read(std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now()));
      if (!m) return std::nullopt;
      if (m->binary == binary) return m;
    }
    return std::nullopt;
  }
  void close() {
    beast::error_code ec;
    ws_.close(websocket::close_code::normal, ec);
  }
  [[nodiscard]] bool closed() const { return closed_; }
  [[nodiscard]] const std::string& close_reason() const { return close_reason_; }
  [[nodiscard]] int close_code() const { return close_code_; }

 private:
  asio::io_context io_;
  websocket::stream<beast::tcp_stream> ws_{io_};
  int status_ = 0;
  std::string why_;
  bool closed_ = false;
  std::string close_reason_;
  int close_code_ = 0;
};

}  // namespace felis::serve::testing
