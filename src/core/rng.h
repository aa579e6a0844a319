#pragma once
// Random streams.
//
// Every component draws from its own PCG stream (pcg64: 128-bit state,
// 64-bit output, libpcg-cpp), derived by a stable hash of
// (run seed, component name, index, index2): never by creation order, so adding,
// removing or reordering components never changes another component's draws.
//
// The distributions are our own code, not <random>'s, so a seed gives the same
// numbers with any C++ standard library.
//
// An Rng is a value: copy it to fork a stream exactly. Not thread-safe; each
// run owns its streams.

#include <cstdint>
#include <pcg_random.hpp>
#include <string_view>

namespace waggle::core {

// 64-bit FNV-1a, fed byte by byte. Stable across platforms and releases.
struct Fnv1a64 {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  constexpr void add_byte(std::uint8_t b) {
    h ^= b;
    h *= 0x100000001b3ULL;
  }
  // The 8 bytes of v, least significant first.
  constexpr void add_u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) add_byte(static_cast<std::uint8_t>(v >> (8 * k)));
  }
};

// FNV-1a of the bytes of `s`.
constexpr std::uint64_t fnv1a64(std::string_view s) {
  Fnv1a64 f;
  for (char c : s) f.add_byte(static_cast<std::uint8_t>(c));
  return f.h;
}

// SplitMix64's finaliser: a bijective 64-bit mix.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// A stable 64-bit key for (seed, name, index, index2); used to derive streams
// and for derived seeds (e.g. the seed of replication i).
constexpr std::uint64_t stream_key(std::uint64_t seed, std::string_view name,
                                   std::uint64_t index = 0, std::uint64_t index2 = 0) {
  std::uint64_t h = mix64(seed);
  h = mix64(h ^ fnv1a64(name));
  h = mix64(h ^ index);
  h = mix64(h ^ (index2 * 0xd1342543de82ef95ULL));
  return h;
}

class Rng {
 public:
  // The stream for component `name` (e.g. "robot.motion"), instance `index`
  // (e.g. robot id), sub-index `index2` (e.g. the receiver of a link).
  Rng(std::uint64_t run_seed, std::string_view name, std::uint64_t index = 0,
      std::uint64_t index2 = 0);

  // Raw 64 random bits.
  std::uint64_t next_u64() { return engine_(); }

  // Uniform on [0, 1) with 53 random bits: k * 2^-53, k uniform in [0, 2^53).
  double uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  // Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // Unbiased uniform integer in [0, n) (Lemire's multiply-and-reject). REQUIRES: n > 0.
  std::uint64_t below(std::uint64_t n) {
    __extension__ using U128 = unsigned __int128;
    U128 m = static_cast<U128>(next_u64()) * n;
    if (static_cast<std::uint64_t>(m) < n) [[unlikely]]
      return below_slow(n, m);
    return static_cast<std::uint64_t>(m >> 64);
  }
  // Unbiased uniform integer in [lo, hi]. REQUIRES: lo <= hi.
  std::int64_t between(std::int64_t lo, std::int64_t hi);
  // True with probability p (p <= 0 never, p >= 1 always); one draw.
  bool bernoulli(double p) { return uniform01() < p; }
  // Exponential with the given mean (> 0), by inversion.
  double exponential(double mean);
  // Normal(mean, sd) by the Marsaglia polar method (no cached spare, so each
  // call's draws depend only on the stream position).
  double normal(double mean, double sd);
  // Normal(mean, sd) conditioned on [lo, hi], by rejection (REQUIRES lo < hi;
  // falls back to uniform on [lo, hi] if the interval holds almost no mass).
  double truncated_normal(double mean, double sd, double lo, double hi);

 private:
  __extension__ std::uint64_t below_slow(std::uint64_t n, unsigned __int128 m);

  pcg64 engine_;
};

}  // namespace waggle::core
