// An example robot on waggle's emulated radio, in C++ with Boost.Asio: it
// joins at a position, sends the paper's 6-byte packet once a tick (a block
// claimed in the cell it stands on) and prints the packets it hears. It
// writes and reads the packet byte by byte, as a robot's firmware would (the
// byte table is robots/message.h's). Datagrams: net/bridge/protocol.h.
//
//   waggle emulate scenarios/set9.ini                      # prints "on udp 127.0.0.1:PORT"
//   build/net/bridge/waggle_example_robot 127.0.0.1 PORT [X Y SECONDS]

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "net/bridge/protocol.h"

namespace asio = boost::asio;
using udp = asio::ip::udp;
namespace br = waggle::net::bridge;

namespace {

std::int64_t i64_at(const std::uint8_t* p) {
  std::int64_t v;
  std::memcpy(&v, p, sizeof v);  // little-endian hosts (x86-64, AArch64)
  return v;
}
std::uint32_t u32_at(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s HOST PORT [X Y SECONDS]\n", argv[0]);
    return 2;
  }
  const double x = argc > 4 ? std::stod(argv[3]) : 12.0, y = argc > 4 ? std::stod(argv[4]) : 6.0;
  const double seconds = argc > 5 ? std::stod(argv[5]) : 10.0;
  asio::io_context io;
  udp::socket s(io);
  s.open(udp::v4());
  s.connect(udp::endpoint(asio::ip::make_address(argv[1]), static_cast<unsigned short>(std::stoi(argv[2]))));
  s.send(asio::buffer(br::encode_hello(br::kAnyNode, x, y)));
  std::vector<std::uint8_t> buf(2048);
  s.non_blocking(true);
  std::uint32_t id = br::kAnyNode;
  std::int64_t tick_ns = 200'000'000;
  const auto start = std::chrono::steady_clock::now();
  auto next_send = start;
  int sent = 0, heard = 0;
  while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(seconds)) {
    boost::system::error_code ec;
    const std::size_t n = s.receive(asio::buffer(buf), 0, ec);
    if (ec == asio::error::would_block) {
      if (id != br::kAnyNode && std::chrono::steady_clock::now() >= next_send) {
        // X, Y, state 3 (HasBlock), reserved 0, block id, pheromone 255 (tau 1).
        const std::uint8_t packet[6] = {static_cast<std::uint8_t>(x / 0.2), static_cast<std::uint8_t>(y / 0.2), 3, 0,
                                        static_cast<std::uint8_t>(1 + id % 255), 255};
        s.send(asio::buffer(br::encode_send(id, packet)));
        ++sent;
        next_send += std::chrono::nanoseconds(tick_ns);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    if (ec || n < br::kHeaderBytes || buf[0] != 'W' || buf[1] != 'G') continue;
    const auto type = static_cast<br::Type>(buf[3]);
    if (type == br::Type::kWelcome && n >= 32) {
      id = u32_at(buf.data() + 4);
      tick_ns = i64_at(buf.data() + 16);
      std::printf("joined as node %u beside %u simulated robots; a tick is %g s\n", id, u32_at(buf.data() + 24),
                  static_cast<double>(tick_ns) * 1e-9);
      next_send = std::chrono::steady_clock::now();
    } else if (type == br::Type::kFrame && n >= 21) {
      ++heard;
      const std::uint8_t* p = buf.data() + 21;
      const double t = static_cast<double>(i64_at(buf.data() + 8)) * 1e-9;
      static const char* const kStates[] = {"?", "unknown", "empty", "has_block"};
      if (n - 21 == 6 && p[2] >= 1 && p[2] <= 3 && p[3] == 0) {
        std::printf("t=%.1f s from %u: cell (%d, %d) %s, block %d, tau %.2f\n", t, u32_at(buf.data() + 16), p[0], p[1],
                    kStates[p[2]], p[4], p[5] / 255.0);
      } else {
        std::printf("t=%.1f s from %u: %zu bytes, not a packet\n", t, u32_at(buf.data() + 16), n - 21);
      }
    } else if (type == br::Type::kError && n > 9) {
      std::printf("refused: %.*s\n", static_cast<int>(n - 9), reinterpret_cast<const char*>(buf.data() + 9));
    }
  }
  if (id != br::kAnyNode) s.send(asio::buffer(br::encode_bye(id)));
  std::printf("sent %d packets, heard %d\n", sent, heard);
  return 0;
}
