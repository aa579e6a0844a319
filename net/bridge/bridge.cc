#include "net/bridge/bridge.h"

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "net/medium.h"

namespace waggle::net::bridge {

namespace asio = boost::asio;
using udp = asio::ip::udp;
using Clock = std::chrono::steady_clock;

namespace {
// How often a wait wakes to look at the stop flag.
constexpr auto kPoll = std::chrono::milliseconds(50);
// Datagrams read in one go before the clock is looked at again.
constexpr int kReadBurst = 4096;
}  // namespace

struct Bridge::Impl {
  struct Node {
    bool active = false;
    udp::endpoint from;
    RadioPort* port = nullptr;
  };

  BridgeOptions options;
  asio::io_context io;
  udp::socket socket{io};
  asio::steady_timer timer{io};
  core::Simulator* sim = nullptr;
  Medium* medium = nullptr;
  std::uint32_t robots = 0;
  std::vector<Node> nodes;  // index: id - robots
  Clock::time_point start{};
  bool started = false;
  BridgeStats stats;
  std::vector<float> lags_ms;
  Clock::time_point last_warning{};
  Clock::time_point error_window{};
  int errors_in_window = 0;
  std::array<std::uint8_t, 2048> buffer{};

  explicit Impl(BridgeOptions o) : options(std::move(o)) {
    if (!(options.speed > 0.0) || !std::isfinite(options.speed)) {
      throw std::invalid_argument("the bridge's speed must be a positive number, got " + std::to_string(options.speed));
    }
    boost::system::error_code ec;
    const asio::ip::address addr = asio::ip::make_address(options.address, ec);
    if (ec) throw std::runtime_error("cannot listen on '" + options.address + "': not an IP address");
    const udp::endpoint at(addr, options.port);
    socket.open(at.protocol(), ec);
    if (!ec) socket.bind(at, ec);
    if (!ec) socket.non_blocking(true, ec);
    if (ec) {
      throw std::runtime_error("cannot listen on " + options.address + ":" + std::to_string(options.port) +
                               ": " + ec.message());
    }
    // Room for a burst (the system may cap it; a flood beyond it is dropped
    // by the system, unread and uncounted). A refusal here changes nothing.
    socket.set_option(asio::socket_base::receive_buffer_size(4 << 20), ec);
  }

  std::int64_t sim_ns_at(Clock::time_point w) const {
    const double ns = std::chrono::duration<double, std::nano>(w - start).count() * options.speed;
    return ns <= 0 ? 0 : ns >= 9e18 ? INT64_MAX : static_cast<std::int64_t>(ns);
  }
  Clock::time_point wall_at(core::Time t) const {
    const double ns = static_cast<double>(t.count_ns()) / options.speed;
    return start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::nano>(ns));
  }
  bool stop_asked() const { return options.stop != nullptr && options.stop->load(std::memory_order_relaxed); }

  void reply(const udp::endpoint& to, const std::vector<std::uint8_t>& bytes) {
    boost::system::error_code ec;
    socket.send_to(asio::buffer(bytes), to, 0, ec);
    if (ec) ++stats.send_failures;
  }

  void refuse(const udp::endpoint& to, ErrorCode code, std::uint32_t node, const std::string& why) {
    ++stats.refused[static_cast<std::size_t>(code)];
    ++stats.refused_total;
    const Clock::time_point now = Clock::now();
    if (now - error_window >= std::chrono::seconds(1)) {
      error_window = now;
      errors_in_window = 0;
    }
    if (errors_in_window >= kErrorRepliesPerSecond) {
      ++stats.error_replies_suppressed;
      return;
    }
    ++errors_in_window;
    ++stats.error_replies;
    reply(to, encode_error(node, code, why));
  }

  // The node `id` if `from` holds it, else null.
  Node* held(std::uint32_t id, const udp::endpoint& from) {
    if (id < robots || id - robots >= nodes.size()) return nullptr;
    Node& n = nodes[id - robots];
    return n.active && n.from == from ? &n : nullptr;
  }

  bool place(std::uint32_t id, double x, double y, const udp::endpoint& from) {
    try {
      medium->set_position(id, x, y);
      return true;
    } catch (const std::invalid_argument& e) {
      refuse(from, ErrorCode::kBadPosition, id, e.what());
      return false;
    }
  }

  void hello(const Request& r, const udp::endpoint& from) {
    ++stats.hello;
    std::uint32_t id = r.node;
    if (id == kAnyNode) {
      std::size_t i = 0;
      while (i < nodes.size() && nodes[i].active) ++i;
      id = robots + static_cast<std::uint32_t>(i);
    } else if (id < robots) {
      return refuse(
          from, ErrorCode::kIdTaken, id,
          "node " + std::to_string(id) + " is a simulated robot (robots are 0.." + std::to_string(robots - 1) + ")");
    } else if (id - robots < nodes.size() && nodes[id - robots].active && !(nodes[id - robots].from == from)) {
      return refuse(from, ErrorCode::kIdTaken, id, "node " + std::to_string(id) + " is held by another address");
    } else if (id - robots > nodes.size()) {
      return refuse(from, ErrorCode::kIdTaken, id,
                    "ids are given in order: the next new id is " + std::to_string(robots + nodes.size()));
    }
    const std::size_t i = id - robots;
    if (i == nodes.size()) {
      if (nodes.size() >= kMaxExternalNodes) {
        return refuse(from, ErrorCode::kFull, id,
                      "the bridge holds at most " + std::to_string(kMaxExternalNodes) + " nodes");
      }
      RadioPort& port = medium->add_node();
      Node n;
      n.port = &port;
      nodes.push_back(n);
    }
    Node& n = nodes[i];
    if (!place(id, r.x_m, r.y_m, from)) return;
    if (!n.active) {
      medium->set_on_air(id, true);
      ++stats.nodes_joined;
    }
    n.active = true;
    n.from = from;
    reply(from, encode_welcome(id, sim->now().count_ns(), medium->slot().count_ns(), robots));
  }

  void handle(std::span<const std::uint8_t> datagram, const udp::endpoint& from, Clock::time_point at) {
    ++stats.datagrams;
    const Decoded d = decode_request(datagram);
    if (!d.request) return refuse(from, d.error, d.node, d.why);
    const Request& r = *d.request;
    // The datagram takes effect at its simulated time: the clock moves there
    // (no event lies between now and it, or those events are due too).
    const core::Time next = sim->next_time();
    const core::Time t = std::clamp(core::Time::ns(sim_ns_at(at)), sim->now(), std::min(next, limit));
    if (t > sim->now()) sim->run_until(t);
    if (r.type == Type::kHello) return hello(r, from);
    Node* n = held(r.node, from);
    if (n == nullptr) {
      return refuse(from, ErrorCode::kUnknownNode, r.node,
                    "node " + std::to_string(r.node) + " has not joined from this address (send HELLO first)");
    }
    switch (r.type) {
      case Type::kMove:
        ++stats.move;
        place(r.node, r.x_m, r.y_m, from);
        break;
      case Type::kSend: {
        ++stats.send;
        const SendStatus s = n->port->send(r.frame);
        if (s == SendStatus::kRefusedSameSlot) ++stats.sends_refused_same_slot;
        reply(from, encode_sent(r.node, sim->now().count_ns(), s == SendStatus::kRefusedSameSlot, r.frame.size()));
        break;
      }
      case Type::kBye:
        ++stats.bye;
        ++stats.nodes_left;
        n->active = false;
        n->port->clear_inbox();
        medium->set_on_air(r.node, false);
        break;
      default: break;
    }
  }

  // Reads what the socket holds now (up to a burst).
  void drain() {
    for (int k = 0; k < kReadBurst; ++k) {
      udp::endpoint from;
      boost::system::error_code ec;
      const std::size_t n = socket.receive_from(asio::buffer(buffer), from, 0, ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) return;
      if (ec) continue;  // e.g. a refused earlier reply (ICMP); nothing to read in it
      handle({buffer.data(), n}, from, Clock::now());
    }
  }

  // Frames delivered to the bridge's nodes leave as FRAME datagrams.
  void forward() {
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      Node& n = nodes[i];
      if (n.port->inbox().empty()) continue;
      if (n.active) {
        const auto id = static_cast<std::uint32_t>(robots + i);
        for (const Received& r : n.port->inbox()) {
          reply(n.from, encode_frame(id, r.arrived.count_ns(), r.sender, r.corrupted, r.bytes.bytes()));
          ++stats.frames_out;
        }
      }
      n.port->clear_inbox();
    }
  }

  // Waits until `target` (wall), reading datagrams; returns early when one
  // schedules something before `due` (simulated) or a stop is asked. The
  // socket's wait and the timer stay armed across wakes: a wake costs one
  // handler, however many datagrams arrive.
  bool socket_armed = false, readable = false;
  bool timer_armed = false, timer_fired = false;
  Clock::time_point timer_at{};
  void wait_until(Clock::time_point target, core::Time due) {
    for (;;) {
      drain();
      forward();
      if (sim->next_time() < due || stop_asked() || sim->stopped()) return;
      const Clock::time_point now = Clock::now();
      if (now >= target) return;
      if (!socket_armed) {
        socket_armed = true;
        socket.async_wait(udp::socket::wait_read, [this](const boost::system::error_code& ec) {
          socket_armed = false;
          if (!ec) readable = true;
        });
      }
      const Clock::time_point want = std::min(target, now + kPoll);
      if (!timer_armed || timer_at != want) {
        timer_armed = true;
        timer_at = want;
        timer.expires_at(want);  // a wait still pending ends as aborted
        timer.async_wait([this](const boost::system::error_code& ec) {
          if (ec == asio::error::operation_aborted) return;
          timer_armed = false;
          timer_fired = true;
        });
      }
      while (!readable && !timer_fired) io.run_one();
      readable = false;
      timer_fired = false;
    }
  }

  ~Impl() {
    boost::system::error_code ec;
    timer.cancel();
    socket.cancel(ec);
    io.poll();
  }

  core::Time limit = core::Time::max();

  void run_until(core::Time stop) {
    limit = stop;
    if (!started) {
      started = true;
      start = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double, std::nano>(sim->now().count_ns() / options.speed));
    }
    const Clock::time_point wall0 = Clock::now();
    const core::Time sim0 = sim->now();
    for (;;) {
      if (sim->stopped()) break;
      const core::Time next = sim->next_time();
      if (next > stop) {
        // Nothing left before the end: the run still lasts its time.
        wait_until(wall_at(stop), stop);
        if (sim->next_time() <= stop && !stop_asked()) continue;
        break;
      }
      wait_until(wall_at(next), next);
      if (stop_asked() && sim->next_time() > stop) break;
      const core::Time due = sim->next_time();
      if (due > stop) continue;
      const double lag = std::chrono::duration<double, std::milli>(Clock::now() - wall_at(due)).count();
      note_lag(lag > 0 ? lag : 0.0, due);
      sim->run_until(due);
      forward();
    }
    stats.wall_s += std::chrono::duration<double>(Clock::now() - wall0).count();
    stats.simulated_s += static_cast<double>((sim->now() - sim0).count_ns()) * 1e-9;
  }

  void note_lag(double ms, core::Time at) {
    lags_ms.push_back(static_cast<float>(ms));
    if (ms > stats.lag_max_ms) stats.lag_max_ms = ms;
    if (ms > kLagWarning_ms && options.on_warning) {
      const Clock::time_point now = Clock::now();
      if (last_warning == Clock::time_point{} || now - last_warning >= std::chrono::seconds(5)) {
        last_warning = now;
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "emulate: %.0f ms behind the wall clock at simulated %.1f s (speed %g): the run cannot keep up",
                      ms, static_cast<double>(at.count_ns()) * 1e-9, options.speed);
        options.on_warning(buf);
      }
    }
  }
};

Bridge::Bridge(BridgeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Bridge::~Bridge() = default;

std::string Bridge::endpoint() const {
  const udp::endpoint e = impl_->socket.local_endpoint();
  return e.address().to_string() + ":" + std::to_string(e.port());
}

void Bridge::attach(core::Simulator& sim, Medium& medium) {
  impl_->sim = &sim;
  impl_->medium = &medium;
  impl_->robots = static_cast<std::uint32_t>(medium.node_count());
}

void Bridge::run_until(core::Simulator& sim, core::Time stop) {
  if (impl_->sim != &sim) throw std::logic_error("Bridge::run_until: not the simulator attached");
  impl_->run_until(stop);
}

BridgeStats Bridge::stats() const {
  BridgeStats s = impl_->stats;
  std::vector<float> v = impl_->lags_ms;
  s.lag_samples = v.size();
  if (!v.empty()) {
    double sum = 0;
    for (const float x : v) sum += x;
    s.lag_mean_ms = sum / static_cast<double>(v.size());
    const auto at = [&v](double p) {
      const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1));
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
      return static_cast<double>(v[k]);
    };
    s.lag_p50_ms = at(0.50);
    s.lag_p95_ms = at(0.95);
    s.lag_p99_ms = at(0.99);
  }
  return s;
}

}  // namespace waggle::net::bridge
