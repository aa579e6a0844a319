#include "net/packet.h"

#include <cmath>

namespace waggle::net {

std::string_view to_string(CellState s) {
  switch (s) {
    case CellState::kUnknown:
      return "unknown";
    case CellState::kEmpty:
      return "empty";
    case CellState::kHasBlock:
      return "has_block";
  }
  return "invalid";
}

bool parse_cell_state(std::string_view text, CellState& out) {
  if (text == "unknown" || text == "1") {
    out = CellState::kUnknown;
    return true;
  }
  if (text == "empty" || text == "2") {
    out = CellState::kEmpty;
    return true;
  }
  if (text == "has_block" || text == "3") {
    out = CellState::kHasBlock;
    return true;
  }
  return false;
}

std::uint8_t Packet::quantize_tau(double tau) {
  if (!(tau > 0.0)) return 0;  // also maps NaN to 0
  if (tau >= 1.0) return 255;
  return static_cast<std::uint8_t>(std::lround(tau * 255.0));
}

std::uint8_t encode_tau(double tau, TauEncoding e) {
  switch (e) {
    case TauEncoding::kRound: return Packet::quantize_tau(tau);
    case TauEncoding::kFloor:
      if (!(tau > 0.0)) return 0;
      if (tau >= 1.0) return 255;
      return static_cast<std::uint8_t>(std::floor(tau * 255.0));
    case TauEncoding::kTenths:
      if (!(tau > 0.0)) return 0;
      if (tau >= 1.0) return 10;
      return static_cast<std::uint8_t>(tau * 10.0);  // uint8(10 tau): truncation
  }
  return 0;
}

Frame encode(const Packet& p) {
  Frame f{};
  f[kOffsetX] = p.x;
  f[kOffsetY] = p.y;
  f[kOffsetState] = static_cast<std::uint8_t>(p.state);
  f[kOffsetReserved] = 0;
  f[kOffsetEntity] = p.entity;
  f[kOffsetPheromone] = p.pheromone;
  return f;
}

std::string_view to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kWrongSize:
      return "wrong size (a packet is exactly 6 bytes)";
    case DecodeError::kInvalidState:
      return "invalid state byte (must be 1, 2 or 3)";
    case DecodeError::kReservedNonZero:
      return "reserved byte is not zero";
  }
  return "unknown error";
}

std::string to_hex(std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(bytes.size() * 2);
  for (std::uint8_t v : bytes) {
    out.push_back(kDigits[v >> 4]);
    out.push_back(kDigits[v & 0xf]);
  }
  return out;
}

bool from_hex(std::string_view text, std::string& out) {
  out.clear();
  int pending = -1;
  for (char c : text) {
    if (c == ' ' || c == ':' || c == '-') continue;
    int v;
    if (c >= '0' && c <= '9')
      v = c - '0';
    else if (c >= 'a' && c <= 'f')
      v = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F')
      v = c - 'A' + 10;
    else
      return false;
    if (pending < 0) {
      pending = v;
    } else {
      out.push_back(static_cast<char>((pending << 4) | v));
      pending = -1;
    }
  }
  return pending < 0;
}

}  // namespace waggle::net
