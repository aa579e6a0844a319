#include "core/time.h"

#include <cmath>
#include <cstdlib>

namespace waggle::core {

Time Time::from_seconds(double seconds) {
  return Time(static_cast<std::int64_t>(std::llround(seconds * 1e9)));
}

std::string Time::to_string() const {
  if (ns_ == 0) return "0s";
  const bool neg = ns_ < 0;
  // Magnitude as unsigned so INT64_MIN prints too.
  std::uint64_t mag = neg ? 0 - static_cast<std::uint64_t>(ns_) : static_cast<std::uint64_t>(ns_);
  struct Unit { std::uint64_t scale; const char* name; };
  static constexpr Unit kUnits[] = {{1'000'000'000, "s"}, {1'000'000, "ms"}, {1'000, "us"}, {1, "ns"}};
  std::string out = neg ? "-" : "";
  for (const Unit& u : kUnits) {
    if (mag >= u.scale || u.scale == 1) {
      out += std::to_string(mag / u.scale);
      std::uint64_t frac = mag % u.scale;
      if (frac != 0) {
        // Exact decimal fraction, trailing zeros trimmed.
        std::string digits = std::to_string(frac);
        std::string padded = std::string(std::to_string(u.scale).size() - 1 - digits.size(), '0') + digits;
        while (!padded.empty() && padded.back() == '0') padded.pop_back();
        out += "." + padded;
      }
      out += u.name;
      return out;
    }
  }
  return out;
}

}  // namespace waggle::core
