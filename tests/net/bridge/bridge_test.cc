// The bridge in one process: a run's kernel paced by it, external nodes as
// UDP sockets of the test (net/bridge/bridge.h).
#include "net/bridge/bridge.h"

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include "core/simulator.h"
#include "net/channel.h"
#include "net/medium.h"

namespace waggle::net::bridge {
namespace {

namespace asio = boost::asio;
using udp = asio::ip::udp;

struct Client {
  asio::io_context io;
  udp::socket s{io};
  udp::endpoint to;
  explicit Client(const std::string& endpoint) {
    const auto colon = endpoint.rfind(':');
    to = udp::endpoint(asio::ip::make_address(endpoint.substr(0, colon)),
                       static_cast<unsigned short>(std::stoi(endpoint.substr(colon + 1))));
    s.open(udp::v4());
    s.connect(to);
  }
  void send(const std::vector<std::uint8_t>& d) { s.send(asio::buffer(d)); }
  // The next datagram within 2 s, or empty.
  std::vector<std::uint8_t> next() {
    s.non_blocking(true);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    std::vector<std::uint8_t> buf(2048);
    while (std::chrono::steady_clock::now() < until) {
      boost::system::error_code ec;
      const std::size_t n = s.receive(asio::buffer(buf), 0, ec);
      if (!ec) {
        buf.resize(n);
        return buf;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return {};
  }
};

TEST(Bridge, BindsToLoopbackByDefaultAndRefusesABadAddress) {
  Bridge b(BridgeOptions{});
  EXPECT_EQ(b.endpoint().rfind("127.0.0.1:", 0), 0u) << b.endpoint();
  BridgeOptions bad;
  bad.address = "not-an-address";
  EXPECT_THROW(Bridge{bad}, std::runtime_error);
  BridgeOptions slow;
  slow.speed = 0;
  EXPECT_THROW(Bridge{slow}, std::invalid_argument);
}

// Two external nodes 1 m apart on a 100 ms channel: one's frame reaches the
// other stamped 100 ms after its send; refusals are counted and answered.
TEST(Bridge, TwoNodesExchangeAFrameAndGarbageIsRefused) {
  core::Simulator sim;
  Medium medium(sim, parse_channel("range(2) | delay(const, 100ms)"), 1, core::Time::ms(200));
  std::atomic<bool> stop{false};
  BridgeOptions o;
  o.speed = 20;  // 1 s simulated in 50 ms
  o.stop = &stop;
  Bridge bridge(o);
  bridge.attach(sim, medium);
  Client a(bridge.endpoint()), b(bridge.endpoint());
  std::thread run([&] { bridge.run_until(sim, core::Time::s(30)); });

  a.send(encode_hello(kAnyNode, 1.0, 1.0));
  auto w = a.next();
  ASSERT_GE(w.size(), 8u);
  EXPECT_EQ(w[3], static_cast<std::uint8_t>(Type::kWelcome));
  EXPECT_EQ(w[4], 0);  // node 0: no robots here
  b.send(encode_hello(kAnyNode, 2.0, 1.0));
  w = b.next();
  ASSERT_GE(w.size(), 8u);
  EXPECT_EQ(w[4], 1);
  a.send(encode_send(0, std::vector<std::uint8_t>{1, 2, 3}));
  const auto sent = a.next();
  ASSERT_EQ(sent.size(), 18u);
  EXPECT_EQ(sent[3], static_cast<std::uint8_t>(Type::kSent));
  std::int64_t stamp = 0, arrived = 0;
  std::memcpy(&stamp, sent.data() + 8, 8);
  const auto f = b.next();
  ASSERT_EQ(f.size(), 8u + 13 + 3);
  EXPECT_EQ(f[3], static_cast<std::uint8_t>(Type::kFrame));
  std::memcpy(&arrived, f.data() + 8, 8);
  EXPECT_EQ(arrived - stamp, 100'000'000);
  EXPECT_EQ(f[16], 0);  // from node 0
  EXPECT_EQ(f[21], 1);

  b.send({'W', 'G', 9, 1});      // short
  EXPECT_EQ(b.next()[3], static_cast<std::uint8_t>(Type::kError));
  b.send(encode_send(0, std::vector<std::uint8_t>{1}));  // node 0 is a's
  const auto e = b.next();
  ASSERT_GE(e.size(), 9u);
  EXPECT_EQ(e[8], static_cast<std::uint8_t>(ErrorCode::kUnknownNode));
  stop = true;  // ends run_until at its next wake
  run.join();
  const BridgeStats s = bridge.stats();
  EXPECT_EQ(s.nodes_joined, 2u);
  EXPECT_EQ(s.refused[static_cast<std::size_t>(ErrorCode::kUnknownNode)], 1u);
  EXPECT_EQ(s.refused_total, 2u);
  EXPECT_EQ(s.frames_out, 1u);
  EXPECT_GT(s.lag_samples, 0u);
}

}  // namespace
}  // namespace waggle::net::bridge
