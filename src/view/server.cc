#include "view/server.h"

#include <sys/socket.h>
#include <sys/time.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "view/page.h"

namespace waggle::view {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

void set_timeouts(tcp::socket& s) {
  timeval tv{};
  tv.tv_sec = kIdleSeconds;
  setsockopt(s.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(s.native_handle(), SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

void reply(tcp::socket& s, http::status status, const std::string& type, std::string body, unsigned version) {
  http::response<http::string_body> res{status, version};
  res.set(http::field::server, "waggle view");
  res.set(http::field::content_type, type);
  res.set(http::field::cache_control, "no-store");
  res.set("X-Content-Type-Options", "nosniff");
  res.keep_alive(false);
  res.body() = std::move(body);
  res.prepare_payload();
  beast::error_code ec;
  http::write(s, res, ec);
}

void handle(tcp::socket socket, const std::string& recording) {
  try {
    set_timeouts(socket);
    beast::flat_buffer buffer(8192);
    http::request_parser<http::empty_body> parser;
    parser.header_limit(8192);
    parser.body_limit(0);
    beast::error_code ec;
    http::read(socket, buffer, parser, ec);
    if (ec) return;
    const auto& req = parser.get();
    if (req.method() != http::verb::get) {
      reply(socket, http::status::method_not_allowed, "text/plain", "only GET\n", req.version());
      return;
    }
    const std::string target(req.target());
    if (target == "/ws" && websocket::is_upgrade(req)) {
      websocket::stream<tcp::socket> ws(std::move(socket));
      ws.read_message_max(4096);  // the page sends nothing large
      ws.accept(req);
      ws.binary(true);
      for (std::size_t at = 0; at < recording.size(); at += kChunkBytes) {
        const std::size_t n = std::min(kChunkBytes, recording.size() - at);
        ws.write(asio::buffer(recording.data() + at, n));
      }
      ws.text(true);
      ws.write(asio::buffer(std::string("{\"done\":true}")));
      ws.close(websocket::close_code::normal, ec);
      return;
    }
    if (target == "/" || target == "/index.html") {
      reply(socket, http::status::ok, "text/html; charset=utf-8", std::string(kPageHtml), req.version());
      return;
    }
    reply(socket, http::status::not_found, "text/plain", "not found\n", req.version());
  } catch (const std::exception&) {
    // A client that goes away mid-transfer ends its own connection only.
  }
}

}  // namespace

void serve(const std::string& recording, const ServeOptions& options) {
  asio::io_context io;
  beast::error_code ec;
  const auto address = asio::ip::make_address(options.bind, ec);
  if (ec) throw std::runtime_error("--bind: '" + options.bind + "' is not an IP address");
  tcp::acceptor acceptor(io);
  const tcp::endpoint at(address, options.port);
  acceptor.open(at.protocol(), ec);
  if (!ec) acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(at, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + options.bind + ":" + std::to_string(options.port) + ": " +
                             ec.message());
  }
  acceptor.non_blocking(true);
  const tcp::endpoint bound = acceptor.local_endpoint();
  const std::string host = bound.address().is_v6() ? "[" + bound.address().to_string() + "]" : bound.address().to_string();
  if (options.on_listening) options.on_listening("http://" + host + ":" + std::to_string(bound.port()) + "/");
  std::atomic<int> active{0};
  while (options.stop == nullptr || !options.stop->load()) {
    tcp::socket socket(io);
    acceptor.accept(socket, ec);
    if (ec == asio::error::would_block || ec == asio::error::try_again) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    if (ec) continue;
    socket.non_blocking(false);
    if (active.load() >= kMaxConnections) {
      set_timeouts(socket);
      reply(socket, http::status::service_unavailable, "text/plain", "busy\n", 11);
      continue;
    }
    ++active;
    std::thread([s = std::move(socket), &recording, &active]() mutable {
      handle(std::move(s), recording);
      --active;
    }).detach();
  }
  // Connections still open finish on their own threads; wait for them, as
  // they read `recording`.
  while (active.load() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

}  // namespace waggle::view
