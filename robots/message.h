#pragma once
// The 6-byte belief packet of White, Harwell & Gini, byte-exact on the wire.
//
//   byte | field     | encoding
//   -----+-----------+----------------------------------------------------
//     0  | X         | cell column, 0..W-1
//     1  | Y         | cell row, 0..H-1
//     2  | state     | 1 Unknown, 2 Empty, 3 HasBlock (0 and >3 are invalid)
//     3  | reserved  | 0 when sent; non-zero is malformed
//     4  | entity    | block id 1..255, 0 = none
//     5  | pheromone | round(tau * 255); decoded as byte / 255 (default;
//          |           | see TauEncoding for the other readings)
//
// No padding, no checksum, no length field: the packet is exactly kPacketSize
// bytes, carried as a frame of that length (the radio's net::Frame, which does
// not read it). Example: cell (17, 42), HasBlock, block 7, tau 0.5 ->
// 11 2a 03 00 07 80.
//
// Encoding is explicit, byte by byte (never a struct memcpy). Decoding a bad
// buffer returns an error value naming the fault; it never throws. Whether the
// cell lies inside a receiver's grid is the receiver's check (the codec does
// not know the grid).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "net/frame.h"

namespace waggle::robots {

inline constexpr std::size_t kPacketSize = 6;
inline constexpr std::size_t kOffsetX = 0;
inline constexpr std::size_t kOffsetY = 1;
inline constexpr std::size_t kOffsetState = 2;
inline constexpr std::size_t kOffsetReserved = 3;
inline constexpr std::size_t kOffsetEntity = 4;
inline constexpr std::size_t kOffsetPheromone = 5;
static_assert(kOffsetPheromone + 1 == kPacketSize, "the packet is exactly 6 bytes");

static_assert(kPacketSize <= net::kMaxFrameBytes, "the radio carries the packet");

enum class CellState : std::uint8_t { kUnknown = 1, kEmpty = 2, kHasBlock = 3 };

// "unknown", "empty", "has_block".
std::string_view to_string(CellState s);
// Parses "unknown" / "empty" / "has_block" (also "1".."3"); false if not one of them.
bool parse_cell_state(std::string_view text, CellState& out);

// How byte 5 carries tau (scenario key comm.tau_encoding; docs/model.md, section Readings):
//   kRound:  round(255 tau), decoded as byte / 255 (the default). A relayed
//            claim can look as fresh as the sighting: round(255 b/255 (1 - rho))
//            is b for rho <= 1 / 510, so a claim passed around never ages.
//   kFloor:  floor(255 tau), decoded as byte / 255. A decayed relay encodes to
//            a byte below the one it came from, so claims age as they travel.
//   kTenths: FORDYCA's uint8(10 tau): truncation of 10 tau, clamped to the byte
//            (tau <= 0 -> 0, so at most 10 for tau <= 1), decoded as byte / 10,
//            not clamped (bytes 11..255 decode above 1, as in FORDYCA; a
//            receiver stores at most 1).
enum class TauEncoding : std::uint8_t { kRound, kFloor, kTenths };

// tau (clamped to [0, 1]; NaN -> 0) as the pheromone byte under `e`.
std::uint8_t encode_tau(double tau, TauEncoding e);
// The tau a receiver reads from pheromone byte `b` under `e`.
inline double decode_tau(std::uint8_t b, TauEncoding e) { return e == TauEncoding::kTenths ? b / 10.0 : b / 255.0; }

struct Packet {
  std::uint8_t x = 0;
  std::uint8_t y = 0;
  CellState state = CellState::kUnknown;
  std::uint8_t entity = 0;     // block id, 0 = none
  std::uint8_t pheromone = 0;  // quantised tau: tau = pheromone / 255

  double tau() const { return pheromone / 255.0; }
  // round(tau * 255) with tau clamped to [0, 1] (encode_tau under kRound).
  static std::uint8_t quantize_tau(double tau);

  friend bool operator==(const Packet&, const Packet&) = default;
};

net::Frame encode(const Packet& p);

enum class DecodeError : std::uint8_t {
  kWrongSize,        // buffer is not exactly 6 bytes
  kInvalidState,     // byte 2 is not 1, 2 or 3
  kReservedNonZero,  // byte 3 is not 0
};
std::string_view to_string(DecodeError e);

// Either a packet or the first fault found (size, then state, then reserved).
// A plain struct, not a variant: receivers decode every frame they get, so
// decode() is inline and cheap.
class DecodeResult {
 public:
  DecodeResult(Packet p) : packet_(p), ok_(true) {}       // NOLINT(google-explicit-constructor)
  DecodeResult(DecodeError e) : error_(e), ok_(false) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok(); }
  // REQUIRES: ok().
  const Packet& packet() const { return packet_; }
  // REQUIRES: !ok().
  DecodeError error() const { return error_; }

 private:
  Packet packet_{};
  DecodeError error_ = DecodeError::kWrongSize;
  bool ok_;
};

inline DecodeResult decode(std::span<const std::uint8_t> b) {
  if (b.size() != kPacketSize) return DecodeError::kWrongSize;
  const std::uint8_t state = b[kOffsetState];
  if (state < 1 || state > 3) return DecodeError::kInvalidState;
  if (b[kOffsetReserved] != 0) return DecodeError::kReservedNonZero;
  Packet p;
  p.x = b[kOffsetX];
  p.y = b[kOffsetY];
  p.state = static_cast<CellState>(state);
  p.entity = b[kOffsetEntity];
  p.pheromone = b[kOffsetPheromone];
  return p;
}

}  // namespace waggle::robots
