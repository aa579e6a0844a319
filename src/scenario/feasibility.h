#pragma once
// What a scenario asks of the machine before it runs: whether the world and
// radio constructors would accept it, and how much memory one run holds.

#include <cstdint>

#include "scenario/config.h"

namespace waggle::scenario {

// What the world and radio constructors would refuse, checked without
// running: the arena a whole number of cells, enough candidate cells for the
// blocks, room in the start region to place the robots at random without
// overlap (at most kMaxStartCoverage of its area covered), and a run short
// enough for 64-bit nanoseconds. Throws std::invalid_argument "field: why",
// field being a key or a key prefix ("arena", "robots", "run").
void check_feasible(const ModelConfig& config);
inline constexpr double kMaxStartCoverage = 0.4;  // random sequential placement jams near 0.547
inline constexpr std::int64_t kMaxRunMs = 1'000'000'000'000;  // 10^12 ms, about 31.7 years

// Bytes one run of `config` could hold at its peak (belief grids, world,
// radio, event records): an upper bound that counts every tile of every
// robot's grid as if it were filled, where a run fills only the tiles its
// robots see or hear of (set 9 at 10,000 robots holds about 1/27 of it).
// Trace and pcap files go to disk and are not counted; per-link channel
// state (gilbert) is counted for every pair in range only roughly.
std::uint64_t estimate_run_bytes(const ModelConfig& config);

}  // namespace waggle::scenario
