// Fuzz target: the 6-byte packet codec (robots/message.h).
//
// The input is a received buffer. decode() must never throw or read outside
// it, must accept exactly the buffers the header's table allows, and an
// accepted buffer must encode back to the same bytes. The same bytes also go
// through the hex helpers and the cell-state parser.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>
#include <string_view>

#include "robots/message.h"

namespace {

void check(bool ok, const char* what) {
  if (!ok) {
    __builtin_printf("packet invariant violated: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace waggle::robots;
  using waggle::net::Frame;
  using waggle::net::from_hex;
  using waggle::net::to_hex;
  const std::span<const std::uint8_t> bytes(data, size);

  const DecodeResult r = decode(bytes);
  const bool valid = size == kPacketSize && data[kOffsetState] >= 1 && data[kOffsetState] <= 3 &&
                     data[kOffsetReserved] == 0;
  check(r.ok() == valid, "decode accepts exactly the valid frames");
  if (r.ok()) {
    const Packet& p = r.packet();
    const Frame f = encode(p);
    check(std::memcmp(f.data(), data, kPacketSize) == 0, "encode(decode(b)) == b");
    check(decode(f).ok() && decode(f).packet() == p, "decode(encode(p)) == p");
    check(!to_string(p.state).empty() && to_string(p.state) != "invalid", "state has a name");
    check(Packet::quantize_tau(p.tau()) == p.pheromone, "tau quantisation round trip");
  } else {
    const DecodeError e = r.error();
    if (size != kPacketSize) {
      check(e == DecodeError::kWrongSize, "size is checked first");
    } else if (data[kOffsetState] < 1 || data[kOffsetState] > 3) {
      check(e == DecodeError::kInvalidState, "state is checked second");
    } else {
      check(e == DecodeError::kReservedNonZero, "reserved is checked last");
    }
    check(to_string(e) != "unknown error", "error has a message");
  }

  // Hex: to_hex of any bytes parses back to them.
  const std::string hex = to_hex(bytes);
  check(hex.size() == 2 * size, "two hex digits a byte");
  std::string back;
  check(from_hex(hex, back), "to_hex output parses");
  check(back.size() == size && std::memcmp(back.data(), data, size) == 0, "from_hex(to_hex(b)) == b");

  // The same input as text for from_hex: on success it has half as many bytes
  // as it has hex digits, and printing them gives those digits in lower case.
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::string parsed;
  if (from_hex(text, parsed)) {
    std::string digits;
    for (char c : text) {
      if (c == ' ' || c == ':' || c == '-') continue;
      digits += static_cast<char>(c >= 'A' && c <= 'F' ? c - 'A' + 'a' : c);
    }
    const std::span<const std::uint8_t> pb(reinterpret_cast<const std::uint8_t*>(parsed.data()),
                                           parsed.size());
    check(to_hex(pb) == digits, "to_hex(from_hex(t)) == digits of t");
  }

  CellState s;
  if (parse_cell_state(text, s)) check(parse_cell_state(to_string(s), s), "cell state name parses");

  // Eight bytes as a double: quantize_tau never leaves 0..255 and clamps.
  if (size >= sizeof(double)) {
    double tau;
    std::memcpy(&tau, data, sizeof tau);
    const std::uint8_t q = Packet::quantize_tau(tau);
    if (tau >= 1.0) check(q == 255, "tau >= 1 quantises to 255");
    if (!(tau > 0.0)) check(q == 0, "tau <= 0 or NaN quantises to 0");
  }
  return 0;
}
