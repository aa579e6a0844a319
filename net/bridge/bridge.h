#pragma once
// Bridge: external programs on the emulated radio, in real time (`waggle
// emulate`). It is a RunDriver (net/driver.h): it runs the kernel paced to
// the wall clock, simulated time = speed x wall time since the first event,
// and serves a UDP socket (127.0.0.1 unless told otherwise) where external
// programs join the radio as nodes, move, send frames and receive what the
// channel delivers to them (datagrams: net/bridge/protocol.h).
//
// Timing. Before the events of simulated time t run, the bridge waits (on a
// Boost.Asio steady_timer, never spinning) until the wall clock reaches
// start + t / speed, reading datagrams meanwhile. A datagram read at wall
// time w takes effect at simulated time (w - start) x speed, no earlier than
// the kernel's now and no later than its next event: a SEND is transmitted
// then (and answered by SENT with that stamp), a MOVE moves the node then.
// Frames the channel delivers to a bridge node leave as FRAME datagrams as
// soon as their delivery event has run. The lag (wall clock past the time an
// event was due, measured before each batch of events of one time) is
// recorded; stats() gives its percentiles, and on_warning is called (at most
// every 5 s) when it exceeds kLagWarning.
//
// Nodes. A HELLO from an address takes the id it asks for if that id is
// free (a node that left, or the next new one), or the next free id; the
// simulated robots are nodes 0 .. robots - 1. A node is held by the address
// it joined from; datagrams naming it from elsewhere are refused. BYE takes
// it off the air (Medium::set_on_air) and frees its id. At most
// kMaxExternalNodes nodes.
//
// Refusals. A malformed datagram, one naming a node it does not hold, or a
// HELLO that cannot be served is counted by its ErrorCode and answered with
// ERROR, at most kErrorRepliesPerSecond replies a second in all (the rest are
// counted as suppressed), so a flood costs the emulator a read and a count
// per datagram.

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/simulator.h"
#include "net/bridge/protocol.h"
#include "net/driver.h"

namespace waggle::net::bridge {

inline constexpr std::size_t kMaxExternalNodes = 4096;
inline constexpr int kErrorRepliesPerSecond = 100;
inline constexpr double kLagWarning_ms = 50.0;

struct BridgeOptions {
  std::string address = "127.0.0.1";
  unsigned short port = 0;  // 0: a free port
  double speed = 1.0;       // simulated seconds per wall second, > 0
  // Polled between events and while waiting; when true, the run stops.
  const std::atomic<bool>* stop = nullptr;
  // Called (from run_until) when the lag exceeds kLagWarning_ms, with a message.
  std::function<void(const std::string&)> on_warning;
};

struct BridgeStats {
  std::uint64_t datagrams = 0;  // read from the socket
  std::uint64_t hello = 0, move = 0, send = 0, bye = 0;
  std::uint64_t sends_refused_same_slot = 0;  // SENDs the radio refused (one per tick slot)
  std::uint64_t frames_out = 0;               // FRAME datagrams sent
  std::array<std::uint64_t, 10> refused{};    // by ErrorCode (index = code)
  std::uint64_t refused_total = 0;
  std::uint64_t error_replies = 0, error_replies_suppressed = 0;
  std::uint64_t send_failures = 0;            // datagrams the socket would not send
  std::uint64_t nodes_joined = 0, nodes_left = 0;
  // Lag: how far the wall clock was past an event's due time, ms.
  std::uint64_t lag_samples = 0;
  double lag_max_ms = 0, lag_p50_ms = 0, lag_p95_ms = 0, lag_p99_ms = 0, lag_mean_ms = 0;
  double wall_s = 0, simulated_s = 0;
};

class Bridge final : public RunDriver {
 public:
  // Binds the socket. Throws std::runtime_error naming the address when it
  // cannot (a bad address, a port in use) and std::invalid_argument for a
  // speed that is not > 0.
  explicit Bridge(BridgeOptions options);
  ~Bridge() override;
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  // "127.0.0.1:PORT", the port bound.
  std::string endpoint() const;

  void attach(core::Simulator& sim, Medium& medium) override;
  void run_until(core::Simulator& sim, core::Time stop) override;

  // The figures so far (lag percentiles as of the last run_until).
  BridgeStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace waggle::net::bridge
