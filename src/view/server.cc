#include "view/server.h"

#include <sys/socket.h>
#include <sys/time.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <vector>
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

}  // namespace

std::string live_message(double speed) {
  char num[32];
  const auto [end, ec] = std::to_chars(num, num + sizeof num, speed);
  return "{\"live\":true,\"speed\":" + (ec == std::errc() ? std::string(num, end) : std::string("1")) + "}";
}

namespace {

void handle(tcp::socket socket, Feed& feed, const std::atomic<bool>* stop) {
  try {
    set_timeouts(socket);
    beast::flat_buffer buffer(8192);
    http::request_parser<http::string_body> parser;
    parser.header_limit(8192);
    parser.body_limit(64);
    beast::error_code ec;
    http::read(socket, buffer, parser, ec);
    if (ec) return;
    const auto& req = parser.get();
    const std::string target(req.target());
    if (req.method() == http::verb::post && target == "/control" && feed.is_live()) {
      const bool ok = feed.command(req.body());
      reply(socket, ok ? http::status::ok : http::status::bad_request, "text/plain",
            ok ? "ok\n" : "unknown command\n", req.version());
      return;
    }
    if (req.method() != http::verb::get) {
      reply(socket, http::status::method_not_allowed, "text/plain", "only GET\n", req.version());
      return;
    }
    if (target == "/ws" && websocket::is_upgrade(req)) {
      websocket::stream<tcp::socket> ws(std::move(socket));
      ws.read_message_max(4096);  // the page sends nothing large
      ws.accept(req);
      if (feed.is_live()) {
        ws.text(true);
        ws.write(asio::buffer(live_message(feed.speed())));
      }
      ws.binary(true);
      std::string chunk;
      std::size_t sent = 0;
      while (stop == nullptr || !stop->load()) {
        if (!feed.read(sent, kChunkBytes, chunk, 100)) break;
        if (chunk.empty()) continue;
        ws.write(asio::buffer(chunk));
        sent += chunk.size();
      }
      ws.text(true);
      ws.write(asio::buffer(std::string("{\"done\":true}")));
      ws.close(websocket::close_code::normal, ec);
      return;
    }
    if (target == "/favicon.ico") {  // browsers ask for it; the page has none
      reply(socket, http::status::no_content, "text/plain", "", req.version());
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

Feed Feed::whole(std::string bytes) {
  Feed f;
  f.bytes_ = std::move(bytes);
  f.done_ = true;
  return f;
}

Feed Feed::live(double speed) {
  Feed f;
  f.live_ = true;
  f.speed_ = speed;
  return f;
}

void Feed::append(std::string_view bytes) {
  {
    std::lock_guard lock(m_);
    bytes_.append(bytes);
  }
  cv_.notify_all();
}

void Feed::finish() {
  {
    std::lock_guard lock(m_);
    done_ = true;
  }
  cv_.notify_all();
}

bool Feed::read(std::size_t from, std::size_t max, std::string& out, int ms) {
  std::unique_lock lock(m_);
  cv_.wait_for(lock, std::chrono::milliseconds(ms), [&] { return bytes_.size() > from || done_; });
  out.assign(bytes_, std::min(from, bytes_.size()), max);
  return !(done_ && from >= bytes_.size());
}

bool Feed::command(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.remove_suffix(1);
  {
    std::lock_guard lock(m_);
    if (text == "pause") {
      paused_ = true;
    } else if (text == "resume") {
      paused_ = false;
    } else if (text == "step") {
      ++steps_;
    } else if (text.substr(0, 6) == "speed=") {
      double x = 0;
      try {
        x = std::stod(std::string(text.substr(6)));
      } catch (const std::exception&) {
        return false;
      }
      if (!(x > 0 && x <= 1e6)) return false;
      speed_ = x;
    } else {
      return false;
    }
  }
  commands_.notify_all();
  return true;
}

bool Feed::paused() const {
  std::lock_guard lock(m_);
  return paused_;
}

bool Feed::take_step() {
  std::lock_guard lock(m_);
  if (steps_ == 0) return false;
  --steps_;
  return true;
}

double Feed::speed() const {
  std::lock_guard lock(m_);
  return speed_;
}

void Feed::wait_command(int ms) {
  std::unique_lock lock(m_);
  commands_.wait_for(lock, std::chrono::milliseconds(ms));
}

void serve(Feed& feed, const ServeOptions& options) {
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
  const std::string host =
      bound.address().is_v6() ? "[" + bound.address().to_string() + "]" : bound.address().to_string();
  if (options.on_listening) options.on_listening("http://" + host + ":" + std::to_string(bound.port()) + "/");
  std::atomic<int> active{0};
  // A duplicate descriptor of each open connection, so that a stop can shut
  // them down: a connection blocked on its client (a closing handshake never
  // answered, a write to a page that stopped reading) then ends at once. A
  // duplicate keeps the socket itself alive until its thread removes it.
  std::mutex open_m;
  std::vector<int> open;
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
    const int dup = ::dup(socket.native_handle());
    if (dup >= 0) {
      const std::lock_guard lock(open_m);
      open.push_back(dup);
    }
    // The socket is gone before `active` falls: serve() may return (and its
    // io_context end) as soon as it reaches zero.
    std::thread([s = std::optional<tcp::socket>(std::move(socket)), &feed, &active, &open_m, &open, dup,
                 stop = options.stop]() mutable {
      handle(std::move(*s), feed, stop);
      s.reset();
      if (dup >= 0) {
        const std::lock_guard lock(open_m);
        open.erase(std::find(open.begin(), open.end(), dup));
        ::close(dup);
      }
      --active;
    }).detach();
  }
  // Connections still open finish on their own threads (a live stream
  // notices the stop within 100 ms; one blocked on its client is shut down
  // here); wait for them, as they read `feed`.
  {
    const std::lock_guard lock(open_m);
    for (int fd : open) ::shutdown(fd, SHUT_RDWR);
  }
  while (active.load() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

}  // namespace waggle::view
