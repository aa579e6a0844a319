#include "robots/message.h"

#include <cmath>

namespace waggle::robots {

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

net::Frame encode(const Packet& p) {
  std::uint8_t f[kPacketSize];
  f[kOffsetX] = p.x;
  f[kOffsetY] = p.y;
  f[kOffsetState] = static_cast<std::uint8_t>(p.state);
  f[kOffsetReserved] = 0;
  f[kOffsetEntity] = p.entity;
  f[kOffsetPheromone] = p.pheromone;
  return net::Frame(f);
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

}  // namespace waggle::robots
