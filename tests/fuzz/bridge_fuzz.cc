// Fuzz target: the bridge's datagram decoder (net/bridge/protocol.h), what
// `waggle emulate` reads from any program on its UDP port.
//
// decode_request() must never throw or read outside the datagram; a datagram
// it accepts must encode back to the same bytes; one it refuses must be
// refused for the first rule it breaks (magic, header, version, type, size,
// position), with a message, and the ERROR reply to it must fit the longest
// reply the protocol allows.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "net/bridge/protocol.h"

namespace {

void check(bool ok, const char* what) {
  if (!ok) {
    __builtin_printf("bridge protocol invariant violated: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace waggle::net::bridge;
  const std::span<const std::uint8_t> bytes(data, size);
  Decoded d;
  try {
    d = decode_request(bytes);
  } catch (...) {
    check(false, "decode_request never throws");
  }
  const bool magic = size >= 2 && data[0] == 0x57 && data[1] == 0x47;
  if (d.request) {
    check(magic && size >= kHeaderBytes && data[2] == kVersion, "an accepted datagram has a whole, current header");
    const Request& r = *d.request;
    std::uint32_t node = 0;
    std::memcpy(&node, data + 4, 4);  // little-endian hosts only, as the protocol's tests
    check(r.node == node && d.node == node, "the node id is the header's");
    std::vector<std::uint8_t> again;
    switch (r.type) {
      case Type::kHello: again = encode_hello(r.node, r.x_m, r.y_m); break;
      case Type::kMove: again = encode_move(r.node, r.x_m, r.y_m); break;
      case Type::kSend:
        again = encode_send(r.node, std::span<const std::uint8_t>(r.frame.data(), r.frame.size()));
        break;
      case Type::kBye: again = encode_bye(r.node); break;
      default: check(false, "only client types are accepted");
    }
    check(again.size() == size && std::memcmp(again.data(), data, size) == 0, "encode(decode(d)) == d");
    if (r.type == Type::kHello || r.type == Type::kMove) {
      check(std::isfinite(r.x_m) && std::isfinite(r.y_m), "an accepted position is finite");
    }
    if (r.type == Type::kSend) check(r.frame.size() <= waggle::net::kMaxFrameBytes, "a frame fits the radio");
  } else {
    check(!d.why.empty(), "a refusal says why");
    check(!error_name(d.error).empty(), "a refusal has a name");
    if (!magic) check(d.error == ErrorCode::kBadMagic, "the magic is checked first");
    else if (size < kHeaderBytes) check(d.error == ErrorCode::kShort, "then the header's length");
    else if (data[2] != kVersion) check(d.error == ErrorCode::kBadVersion, "then the version");
    const std::vector<std::uint8_t> reply = encode_error(d.node, d.error, d.why);
    check(reply.size() <= kMaxReplyBytes, "the ERROR reply fits kMaxReplyBytes");
  }
  return 0;
}
