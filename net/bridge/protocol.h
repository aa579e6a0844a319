#pragma once
// The bridge's datagrams: how an external program talks to `waggle emulate`
// over UDP (net/bridge/bridge.h). Version 1. Every datagram starts with an
// 8-byte header; all numbers are little-endian.
//
//   offset size  field
//   0      2     magic "WG" (0x57 0x47)
//   2      1     version (1)
//   3      1     type
//   4      4     node id (u32): the sender's for a client's datagram, the
//                addressee's for the emulator's; kAnyNode in a HELLO that
//                takes the next free id
//
// From a client (a node):
//   HELLO   (1)  x f64, y f64 (m)        join at (x, y); answered by WELCOME
//   MOVE    (2)  x f64, y f64 (m)        the node's new position
//   SEND    (3)  0..32 bytes             broadcast this frame; answered by SENT
//   BYE     (4)  (nothing)               leave; the id may be taken again
// From the emulator:
//   WELCOME (129) now i64 (ns), tick i64 (ns), robots u32, max_frame u32
//                the id is the header's; `robots` simulated robots are
//                nodes 0 .. robots - 1 (0 when they are silent)
//   SENT    (130) stamp i64 (ns), status u8 (0 sent, 1 refused: a second
//                send in one tick slot), frame length u8
//                the simulated time the frame was sent at
//   FRAME   (131) arrived i64 (ns), sender u32, flags u8 (bit 0: the channel
//                corrupted the bytes), then the frame's bytes
//                a frame the channel delivered to the node
//   ERROR   (132) code u8, then a message (UTF-8, at most 200 bytes)
//                why a datagram was refused (see ErrorCode); the header's id
//                is the one the refused datagram named
//
// Times are simulated: nanoseconds since the run began. A datagram of the
// wrong size for its type, of an unknown type or version, or with a bad
// magic is refused with ERROR and counted; nothing in a datagram can make
// the emulator fail. decode() never throws.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "net/frame.h"

namespace waggle::net::bridge {

inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 8;
inline constexpr std::uint32_t kAnyNode = 0xFFFFFFFFu;
inline constexpr std::size_t kMaxErrorText = 200;
// The longest datagram a client sends (a SEND of the longest frame) and the
// longest the emulator sends (an ERROR with the longest message).
inline constexpr std::size_t kMaxRequestBytes = kHeaderBytes + kMaxFrameBytes;
inline constexpr std::size_t kMaxReplyBytes = kHeaderBytes + 1 + kMaxErrorText;

enum class Type : std::uint8_t {
  kHello = 1,
  kMove = 2,
  kSend = 3,
  kBye = 4,
  kWelcome = 129,
  kSent = 130,
  kFrame = 131,
  kError = 132,
};

enum class ErrorCode : std::uint8_t {
  kBadMagic = 1,      // not a bridge datagram
  kBadVersion = 2,    // a version this emulator does not speak
  kShort = 3,         // shorter than its type needs
  kLong = 4,          // longer than its type allows
  kUnknownType = 5,   // a type a client does not send
  kUnknownNode = 6,   // no such node joined from this address
  kIdTaken = 7,       // HELLO for an id that is not free
  kBadPosition = 8,   // a coordinate that is not finite or beyond 1e6 m
  kFull = 9,          // no more external nodes (kMaxExternalNodes)
};
std::string_view error_name(ErrorCode code);

// A client's datagram, decoded.
struct Request {
  Type type = Type::kHello;
  std::uint32_t node = 0;
  double x_m = 0.0, y_m = 0.0;  // HELLO, MOVE
  Frame frame;                  // SEND
};

// A client datagram's verdict: the request, or why it is refused (with the
// node id the header named, 0 when there was no whole header).
struct Decoded {
  std::optional<Request> request;
  ErrorCode error = ErrorCode::kBadMagic;
  std::uint32_t node = 0;
  std::string why;
};
Decoded decode_request(std::span<const std::uint8_t> datagram);

// Encoders of the emulator's datagrams (and of the client's, for tests and
// the C++ example).
std::vector<std::uint8_t> encode_hello(std::uint32_t node, double x_m, double y_m);
std::vector<std::uint8_t> encode_move(std::uint32_t node, double x_m, double y_m);
std::vector<std::uint8_t> encode_send(std::uint32_t node, std::span<const std::uint8_t> frame);
std::vector<std::uint8_t> encode_bye(std::uint32_t node);
std::vector<std::uint8_t> encode_welcome(std::uint32_t node, std::int64_t now_ns, std::int64_t tick_ns,
                                         std::uint32_t robots);
std::vector<std::uint8_t> encode_sent(std::uint32_t node, std::int64_t stamp_ns, bool refused, std::size_t length);
std::vector<std::uint8_t> encode_frame(std::uint32_t node, std::int64_t arrived_ns, std::uint32_t sender,
                                       bool corrupted, std::span<const std::uint8_t> frame);
std::vector<std::uint8_t> encode_error(std::uint32_t node, ErrorCode code, std::string_view message);

}  // namespace waggle::net::bridge
