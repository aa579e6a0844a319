#include "core/rng.h"

#include <cmath>

#include "core/fmath.h"

namespace waggle::core {

Rng::Rng(std::uint64_t run_seed, std::string_view name, std::uint64_t index, std::uint64_t index2) {
  const std::uint64_t key = stream_key(run_seed, name, index, index2);
  // State and stream (increment) both from the key, through independent mixes.
  __extension__ using U128 = unsigned __int128;
  const U128 state = (static_cast<U128>(mix64(key ^ 0x5851f42d4c957f2dULL)) << 64) | mix64(key);
  const U128 stream = (static_cast<U128>(mix64(key ^ 0x14057b7ef767814fULL)) << 64) |
                      mix64(key ^ 0xda3e39cb94b95bdbULL);
  engine_ = pcg64(state, stream);
}

// The rare branch of below(): the first product's low half fell under n, so
// it may lie in the biased zone and is redrawn until it clears the threshold.
__extension__ std::uint64_t Rng::below_slow(std::uint64_t n, unsigned __int128 m) {
  __extension__ using U128 = unsigned __int128;
  const std::uint64_t threshold = (0 - n) % n;
  auto low = static_cast<std::uint64_t>(m);
  while (low < threshold) {
    m = static_cast<U128>(next_u64()) * n;
    low = static_cast<std::uint64_t>(m);
  }
  return static_cast<std::uint64_t>(m >> 64);
}

std::int64_t Rng::between(std::int64_t lo, std::int64_t hi) {
  const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
  if (span == UINT64_MAX) return static_cast<std::int64_t>(next_u64());
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) + below(span + 1));
}

double Rng::exponential(double mean) {
  // 1 - U is in (0, 1], so the log is finite.
  return -mean * core::fm::log(1.0 - uniform01());
}

double Rng::normal(double mean, double sd) {
  for (;;) {
    const double u = 2.0 * uniform01() - 1.0;
    const double v = 2.0 * uniform01() - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return mean + sd * u * std::sqrt(-2.0 * core::fm::log(s) / s);
  }
}

double Rng::truncated_normal(double mean, double sd, double lo, double hi) {
  if (sd <= 0.0) return std::fmin(std::fmax(mean, lo), hi);
  for (int i = 0; i < 10'000; ++i) {
    const double x = normal(mean, sd);
    if (x >= lo && x <= hi) return x;
  }
  return uniform(lo, hi);
}

}  // namespace waggle::core
