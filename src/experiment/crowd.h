#pragma once
// The crowd probe: measurements that show whether a swarm piles into a jam
// around the cells it is told about (`waggle crowd`). It only reads the
// robots, the world and the radio's counters; a run with the probe on gives
// the same results, series and hashes as one without it.
//
// Measured on every tick (sync mode) and reported per sampled interval:
//  - target crowd: robots whose centre lies within `radius_m` (1 m) of the
//    centre of the most-targeted cell (the cell the most robots in
//    state to-block are heading for; ties: the lowest cell index), averaged
//    over the interval's ticks that have a target, and how many robots target
//    that cell;
//  - blocked share: of the robot-ticks spent in a moving state (explore,
//    to-block, to-nest; not in-nest, where standing on the nest's centre is
//    arrival), the share in which the robot did not move
//    (its step did not fit: another body or a wall in the way), and the
//    share in which its avoidance turned it (something ahead within sensing
//    range);
//  - leaving a crowd: for each block picked up, the ticks the loaded robot
//    spends on its way to the nest (state to-nest) before it is more than
//    `radius_m` from where it picked the block up, counted in the interval in
//    which it gets out (or delivers); and how many pickups were made with at
//    least kCrowdOthers other robots within `radius_m`;
//  - radio: frames delivered per broadcast and links offered per broadcast
//    (receivers in range) in the interval.

#include <cstdint>
#include <vector>

#include "net/medium.h"
#include "robots/forager.h"
#include "world/grid.h"
#include "world/swarm.h"

namespace waggle::experiment {

// Counts over one interval; the measures are their ratios (crowd_measures).
struct CrowdRow {
  std::int64_t tick = 0;              // ticks done at the end of the interval
  std::uint64_t target_ticks = 0;     // ticks with some robot heading for a block cell
  std::uint64_t crowd_sum = 0;        // robots within radius of the most-targeted cell, summed over those ticks
  std::uint64_t targeting_sum = 0;    // robots heading for that cell, summed likewise
  std::uint64_t moving = 0;           // robot-ticks in a moving state
  std::uint64_t blocked = 0;          // ... in which the robot did not move
  std::uint64_t avoiding = 0;         // ... in which it turned to avoid a body or a wall ahead
  std::uint64_t pickups = 0;          // blocks picked up
  std::uint64_t crowded_pickups = 0;  // ... with at least kCrowdOthers others within radius
  std::uint64_t escapes = 0;          // loaded robots that got out of radius
  std::uint64_t escape_ticks = 0;     // their to-nest ticks to get out, summed
  std::uint64_t broadcasts = 0;       // the medium's sent
  std::uint64_t delivered = 0;        // frames delivered
  std::uint64_t offered = 0;          // links in range
  CrowdRow& operator+=(const CrowdRow& o);
};

// The measures of a row (or of a sum of rows); NaN where a denominator is 0.
struct CrowdMeasures {
  double target_crowd;          // mean robots within radius of the most-targeted cell
  double target_robots;         // mean robots heading for it
  double blocked_share;         // blocked / moving
  double avoiding_share;        // avoiding / moving
  double crowded_pickup_share;  // crowded_pickups / pickups
  double escape_ticks;          // mean to-nest ticks to get out of radius
  double delivered_per_packet;  // delivered / broadcasts
  double offered_per_packet;    // offered / broadcasts
};
CrowdMeasures crowd_measures(const CrowdRow& r);

// Each measure once: its CSV column, its Markdown heading, the decimals it is
// printed with, whether `waggle crowd` tabulates it over time, and its field.
struct CrowdMeasureInfo {
  const char* name;
  const char* heading;
  int digits;
  bool over_time;
  double CrowdMeasures::*field;
};
inline constexpr int kCrowdMeasures = 8;
extern const CrowdMeasureInfo kCrowdMeasureTable[kCrowdMeasures];
inline double crowd_measure(const CrowdMeasures& m, int k) { return m.*kCrowdMeasureTable[k].field; }

inline constexpr int kCrowdOthers = 3;

class CrowdProbe {
 public:
  CrowdProbe(double radius_m, const world::GridGeometry& grid);

  // After every robot has ticked.
  void on_tick(const std::vector<robots::Forager>& foragers, const world::Swarm& swarm);
  // At the end of a sampled interval; `medium` null without communication.
  void on_sample(std::int64_t end_tick, const net::MediumCounters* medium);

  const std::vector<CrowdRow>& rows() const { return rows_; }

 private:
  struct Carry {
    bool tracking = false;
    double x = 0.0, y = 0.0;  // where the block was picked up
    std::uint64_t ticks = 0;  // to-nest ticks since
  };
  int others_within(const world::Swarm& swarm, int id, double x, double y) const;

  double radius_m_;
  const world::GridGeometry* grid_;
  bool first_ = true;
  std::vector<double> px_, py_;
  std::vector<robots::ForagerState> pstate_;
  std::vector<std::uint8_t> pcarry_;
  std::vector<Carry> carry_;
  std::vector<int> targets_;  // scratch
  CrowdRow cur_;  // the running interval
  std::uint64_t prev_sent_ = 0, prev_delivered_ = 0, prev_offered_ = 0;
  std::vector<CrowdRow> rows_;
};

}  // namespace waggle::experiment
