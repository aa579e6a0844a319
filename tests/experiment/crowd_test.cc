#include "experiment/crowd.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "experiment/runner.h"

namespace waggle::experiment {
namespace {

using namespace scenario;

ModelConfig small(const char* c) {
  ModelConfig m;
  m.comm.controller = c;
  m.run.ticks = 3000;
  m.run.seed = 5;
  return m;
}

RunOptions probed() {
  RunOptions o;
  o.crowd_radius_m = 1.0;
  return o;
}

TEST(Crowd, ProbeChangesNoResult) {
  for (const char* c : {"utility", "rcs", "silent"}) {
    const ModelConfig m = small(c);
    const RunResult plain = run_once(m);
    const RunResult with = run_once(m, probed());
    EXPECT_EQ(plain.hash, with.hash);
    EXPECT_EQ(plain.blocks, with.blocks);
    EXPECT_EQ(plain.inaccuracies, with.inaccuracies);
    EXPECT_TRUE(plain.crowd.empty());
    ASSERT_EQ(with.crowd.size(), with.series.size());
    for (std::size_t k = 0; k < with.series.size(); ++k) EXPECT_EQ(with.crowd[k].tick, with.series[k].tick);
  }
}

TEST(Crowd, CountsAreConsistentWithTheRun) {
  const ModelConfig m = small("utility");
  const RunResult r = run_once(m, probed());
  CrowdRow sum;
  for (const CrowdRow& row : r.crowd) sum += row;
  EXPECT_EQ(sum.tick, m.run.ticks);
  // Every delivered block was picked up; a robot gets out of r at most once per pickup.
  EXPECT_GE(sum.pickups, r.blocks);
  EXPECT_LE(sum.escapes, sum.pickups);
  EXPECT_LE(sum.crowded_pickups, sum.pickups);
  EXPECT_LE(sum.blocked, sum.moving);
  EXPECT_LE(sum.avoiding, sum.moving);
  // Moving robot-ticks: at most every robot on every tick but the first.
  EXPECT_LE(sum.moving, static_cast<std::uint64_t>(m.robots.count) * static_cast<std::uint64_t>(m.run.ticks - 1));
  EXPECT_GT(sum.moving, 0u);
  // The radio's figures are the medium's counters.
  EXPECT_EQ(sum.broadcasts, r.medium.sent);
  EXPECT_EQ(sum.delivered, r.medium.delivered);
  EXPECT_EQ(sum.offered, r.medium.offered);
  // The crowd at the most-targeted cell cannot exceed the swarm.
  EXPECT_LE(sum.crowd_sum, sum.target_ticks * static_cast<std::uint64_t>(m.robots.count));
  EXPECT_LE(sum.targeting_sum, sum.target_ticks * static_cast<std::uint64_t>(m.robots.count));
  EXPECT_GT(sum.target_ticks, 0u) << "utility robots head for blocks";
}

TEST(Crowd, SilentRunHasNoPacketsAndNoTargetsFromTheRadio) {
  const RunResult r = run_once(small("silent"), probed());
  CrowdRow sum;
  for (const CrowdRow& row : r.crowd) sum += row;
  EXPECT_EQ(sum.broadcasts, 0u);
  EXPECT_TRUE(std::isnan(crowd_measures(sum).delivered_per_packet));
}

TEST(Crowd, MeasuresAreTheRatiosOfTheCounts) {
  CrowdRow r;
  r.target_ticks = 4;
  r.crowd_sum = 10;
  r.targeting_sum = 6;
  r.moving = 200;
  r.blocked = 50;
  r.avoiding = 100;
  r.pickups = 8;
  r.crowded_pickups = 2;
  r.escapes = 5;
  r.escape_ticks = 60;
  r.broadcasts = 10;
  r.delivered = 35;
  r.offered = 40;
  const CrowdMeasures m = crowd_measures(r);
  EXPECT_DOUBLE_EQ(m.target_crowd, 2.5);
  EXPECT_DOUBLE_EQ(m.target_robots, 1.5);
  EXPECT_DOUBLE_EQ(m.blocked_share, 0.25);
  EXPECT_DOUBLE_EQ(m.avoiding_share, 0.5);
  EXPECT_DOUBLE_EQ(m.crowded_pickup_share, 0.25);
  EXPECT_DOUBLE_EQ(m.escape_ticks, 12.0);
  EXPECT_DOUBLE_EQ(m.delivered_per_packet, 3.5);
  EXPECT_DOUBLE_EQ(m.offered_per_packet, 4.0);
  for (int k = 0; k < kCrowdMeasures; ++k) EXPECT_FALSE(std::isnan(crowd_measure(m, k))) << kCrowdMeasureTable[k].name;
  EXPECT_TRUE(std::isnan(crowd_measures(CrowdRow{}).escape_ticks));
}

TEST(Crowd, AsyncModeIsRefused) {
  ModelConfig m = small("utility");
  m.run.mode = TickMode::kAsync;
  EXPECT_THROW(run_once(m, probed()), std::invalid_argument);
}

}  // namespace
}  // namespace waggle::experiment
