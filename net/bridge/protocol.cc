#include "net/bridge/protocol.h"

#include <cmath>
#include <cstring>

namespace waggle::net::bridge {
namespace {

// The largest coordinate a node may report, m (the medium's own limit is 1e9).
constexpr double kMaxCoordinate_m = 1e6;

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_f64(std::vector<std::uint8_t>& out, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put_u64(out, bits);
}
std::vector<std::uint8_t> header(Type type, std::uint32_t node) {
  std::vector<std::uint8_t> out{0x57, 0x47, kVersion, static_cast<std::uint8_t>(type)};
  out.reserve(kMaxReplyBytes);
  put_u32(out, node);
  return out;
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
double get_f64(const std::uint8_t* p) {
  std::uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

Decoded refuse(ErrorCode code, std::uint32_t node, std::string why) {
  Decoded d;
  d.error = code;
  d.node = node;
  d.why = std::move(why);
  return d;
}

}  // namespace

std::string_view error_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kBadMagic: return "bad_magic";
    case ErrorCode::kBadVersion: return "bad_version";
    case ErrorCode::kShort: return "short";
    case ErrorCode::kLong: return "long";
    case ErrorCode::kUnknownType: return "unknown_type";
    case ErrorCode::kUnknownNode: return "unknown_node";
    case ErrorCode::kIdTaken: return "id_taken";
    case ErrorCode::kBadPosition: return "bad_position";
    case ErrorCode::kFull: return "full";
  }
  return "unknown";
}

Decoded decode_request(std::span<const std::uint8_t> d) {
  if (d.size() < 2 || d[0] != 0x57 || d[1] != 0x47) {
    return refuse(ErrorCode::kBadMagic, 0, "not a waggle bridge datagram (it must begin with \"WG\")");
  }
  if (d.size() < kHeaderBytes) {
    return refuse(ErrorCode::kShort, 0,
                  "a datagram of " + std::to_string(d.size()) + " bytes is shorter than the 8-byte header");
  }
  const std::uint32_t node = get_u32(d.data() + 4);
  if (d[2] != kVersion) {
    return refuse(ErrorCode::kBadVersion, node,
                  "version " + std::to_string(d[2]) + "; this emulator speaks version " + std::to_string(kVersion));
  }
  const std::size_t body = d.size() - kHeaderBytes;
  const std::uint8_t* b = d.data() + kHeaderBytes;
  Request r;
  r.node = node;
  const auto size_is = [&](std::size_t want, const char* what) -> std::optional<Decoded> {
    if (body == want) return std::nullopt;
    return refuse(body < want ? ErrorCode::kShort : ErrorCode::kLong, node,
                  std::string(what) + " needs " + std::to_string(want) + " bytes after the header, got " +
                      std::to_string(body));
  };
  switch (d[3]) {
    case static_cast<std::uint8_t>(Type::kHello):
    case static_cast<std::uint8_t>(Type::kMove): {
      const bool hello = d[3] == static_cast<std::uint8_t>(Type::kHello);
      if (auto e = size_is(16, hello ? "HELLO" : "MOVE")) return *e;
      r.type = hello ? Type::kHello : Type::kMove;
      r.x_m = get_f64(b);
      r.y_m = get_f64(b + 8);
      if (!std::isfinite(r.x_m) || !std::isfinite(r.y_m) || std::fabs(r.x_m) > kMaxCoordinate_m ||
          std::fabs(r.y_m) > kMaxCoordinate_m) {
        return refuse(ErrorCode::kBadPosition, node, "a position must be finite and within 1e6 m of the origin");
      }
      break;
    }
    case static_cast<std::uint8_t>(Type::kSend):
      if (body > kMaxFrameBytes) {
        return refuse(ErrorCode::kLong, node,
                      "a frame of " + std::to_string(body) + " bytes; the radio carries at most " +
                          std::to_string(kMaxFrameBytes));
      }
      r.type = Type::kSend;
      r.frame.assign({b, body});
      break;
    case static_cast<std::uint8_t>(Type::kBye):
      if (auto e = size_is(0, "BYE")) return *e;
      r.type = Type::kBye;
      break;
    default:
      return refuse(ErrorCode::kUnknownType, node, "type " + std::to_string(d[3]) + " is not one a client sends");
  }
  Decoded out;
  out.request = r;
  out.node = node;
  return out;
}

std::vector<std::uint8_t> encode_hello(std::uint32_t node, double x_m, double y_m) {
  auto out = header(Type::kHello, node);
  put_f64(out, x_m);
  put_f64(out, y_m);
  return out;
}
std::vector<std::uint8_t> encode_move(std::uint32_t node, double x_m, double y_m) {
  auto out = header(Type::kMove, node);
  put_f64(out, x_m);
  put_f64(out, y_m);
  return out;
}
std::vector<std::uint8_t> encode_send(std::uint32_t node, std::span<const std::uint8_t> frame) {
  auto out = header(Type::kSend, node);
  out.insert(out.end(), frame.begin(), frame.end());
  return out;
}
std::vector<std::uint8_t> encode_bye(std::uint32_t node) { return header(Type::kBye, node); }
std::vector<std::uint8_t> encode_welcome(std::uint32_t node, std::int64_t now_ns, std::int64_t tick_ns,
                                         std::uint32_t robots) {
  auto out = header(Type::kWelcome, node);
  put_u64(out, static_cast<std::uint64_t>(now_ns));
  put_u64(out, static_cast<std::uint64_t>(tick_ns));
  put_u32(out, robots);
  put_u32(out, static_cast<std::uint32_t>(kMaxFrameBytes));
  return out;
}
std::vector<std::uint8_t> encode_sent(std::uint32_t node, std::int64_t stamp_ns, bool refused, std::size_t length) {
  auto out = header(Type::kSent, node);
  put_u64(out, static_cast<std::uint64_t>(stamp_ns));
  out.push_back(refused ? 1 : 0);
  out.push_back(static_cast<std::uint8_t>(length));
  return out;
}
std::vector<std::uint8_t> encode_frame(std::uint32_t node, std::int64_t arrived_ns, std::uint32_t sender,
                                       bool corrupted, std::span<const std::uint8_t> frame) {
  auto out = header(Type::kFrame, node);
  put_u64(out, static_cast<std::uint64_t>(arrived_ns));
  put_u32(out, sender);
  out.push_back(corrupted ? 1 : 0);
  out.insert(out.end(), frame.begin(), frame.end());
  return out;
}
std::vector<std::uint8_t> encode_error(std::uint32_t node, ErrorCode code, std::string_view message) {
  auto out = header(Type::kError, node);
  out.push_back(static_cast<std::uint8_t>(code));
  const std::string_view m = message.substr(0, kMaxErrorText);
  out.insert(out.end(), m.begin(), m.end());
  return out;
}

}  // namespace waggle::net::bridge
