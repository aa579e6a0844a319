#include "world/footbot_proximity.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "world/footbot_physics.h"

namespace waggle::world {
namespace {

using P = FootbotProximity;
constexpr double kR = FootbotWorld::kRadiusM;
constexpr double kDeg = std::numbers::pi / 180.0;

// A swarm of robots at the given poses in a 4 m x 3 m arena.
Swarm at(std::initializer_list<std::array<double, 3>> poses) {
  Swarm s(static_cast<int>(poses.size()), kR, 4.0, 3.0);
  int i = 0;
  for (const auto& p : poses) EXPECT_TRUE(s.place(i++, p[0], p[1], p[2]));
  return s;
}

// Sensor k's distance found by walking its ray in steps of 1 um: the first
// point inside another disc or outside the arena (an independent check of
// the exact ray casts).
double walked(const Swarm& s, int i, int k) {
  const double a = s.heading(i) + P::sensor_bearing(k);
  const double ux = std::cos(a), uy = std::sin(a);
  for (double t = 0.0; t <= P::kRangeM; t += 1e-6) {
    const double px = s.x(i) + (kR + t) * ux, py = s.y(i) + (kR + t) * uy;
    if (px <= 0.0 || py <= 0.0 || px >= s.width_m() || py >= s.height_m()) return t;
    for (int j = 0; j < s.size(); ++j) {
      if (j != i && std::hypot(px - s.x(j), py - s.y(j)) <= kR) return t;
    }
  }
  return -1.0;
}

TEST(FootbotProximity, TwentyFourSensorsFifteenDegreesApartFromSevenAndAHalf) {
  EXPECT_NEAR(P::sensor_bearing(0), 7.5 * kDeg, 1e-12);
  EXPECT_NEAR(P::sensor_bearing(1), 22.5 * kDeg, 1e-12);
  EXPECT_NEAR(P::sensor_bearing(12), -172.5 * kDeg, 1e-12);
  EXPECT_NEAR(P::sensor_bearing(23), -7.5 * kDeg, 1e-12);
}

TEST(FootbotProximity, AloneInTheOpenItSeesNothing) {
  const Swarm s = at({{2.0, 1.5, 0.3}});
  for (int k = 0; k < P::kSensors; ++k) EXPECT_LT(P::ray_distance(s, 0, k), 0.0) << k;
  EXPECT_FALSE(P::nearest_threat(s, 0).found);
}

TEST(FootbotProximity, RaysMeetARobotAheadWhereWalkingThemDoes) {
  // Robot 1 centred 0.05 m beyond touching, straight ahead of robot 0.
  const Swarm s = at({{2.0, 1.5, 0.0}, {2.0 + 2 * kR + 0.05, 1.5, 1.0}});
  int seen = 0;
  for (int k = 0; k < P::kSensors; ++k) {
    const double d = P::ray_distance(s, 0, k), w = walked(s, 0, k);
    if (w < 0.0) {
      EXPECT_LT(d, 0.0) << k;
    } else {
      ++seen;
      EXPECT_NEAR(d, w, 2e-6) << k;
    }
  }
  EXPECT_GE(seen, 2);  // at least the two rays either side of the heading
  const ProximityThreat t = P::nearest_threat(s, 0);
  ASSERT_TRUE(t.found);
  EXPECT_NEAR(std::fabs(t.bearing_rad), 7.5 * kDeg, 1e-12);
  EXPECT_NEAR(t.reading, std::exp(-P::ray_distance(s, 0, 0)), 1e-12);
  EXPECT_GT(t.reading, std::exp(-P::kRangeM));
}

TEST(FootbotProximity, ARobotBehindIsSeenButIsNoThreat) {
  // Directly behind: only the rays at +-172.5 and +-157.5 degrees meet it,
  // outside the +-150 degrees a threat needs.
  const Swarm s = at({{2.0, 1.5, 0.0}, {2.0 - 2 * kR - 0.02, 1.5, 0.0}});
  EXPECT_GE(P::ray_distance(s, 0, 11), 0.0);
  EXPECT_GE(P::ray_distance(s, 0, 12), 0.0);
  EXPECT_FALSE(P::nearest_threat(s, 0).found);
}

TEST(FootbotProximity, AWallWithinRangeThreatensAndOneBeyondDoesNot) {
  // Facing the east wall (x = 4) from 0.06 m away, then from 0.2 m.
  const Swarm near = at({{4.0 - kR - 0.06, 1.5, 0.0}});
  const ProximityThreat t = P::nearest_threat(near, 0);
  ASSERT_TRUE(t.found);
  EXPECT_NEAR(P::ray_distance(near, 0, 0), walked(near, 0, 0), 2e-6);
  const double c = std::cos(7.5 * kDeg);
  EXPECT_NEAR(t.reading, std::exp(-(kR * (1.0 - c) + 0.06) / c), 1e-9);
  const Swarm far = at({{4.0 - kR - 0.2, 1.5, 0.0}});
  EXPECT_FALSE(P::nearest_threat(far, 0).found);
}

TEST(FootbotProximity, TheNearestOfTwoThreatsIsTheOneReported) {
  // One robot ahead-left at 0.08 m, one ahead-right at 0.02 m from the edge.
  const double a = 40 * kDeg, b = -70 * kDeg;
  const double dl = 2 * kR + 0.08, dr = 2 * kR + 0.02;
  const Swarm s = at({{2.0, 1.5, 0.0},
                      {2.0 + dl * std::cos(a), 1.5 + dl * std::sin(a), 0.0},
                      {2.0 + dr * std::cos(b), 1.5 + dr * std::sin(b), 0.0}});
  const ProximityThreat t = P::nearest_threat(s, 0);
  ASSERT_TRUE(t.found);
  EXPECT_LT(t.bearing_rad, 0.0);  // the right-hand one
  EXPECT_NEAR(t.bearing_rad, b, 7.5 * kDeg + 1e-9);
}

// FORDYCA's choice keeps the first threat in ring order (from 7.5 degrees
// left, anticlockwise) away from the arena's origin: a far robot on the left
// wins over a near one on the right.
TEST(FootbotProximity, FordycasChoiceIsTheFirstThreatInRingOrder) {
  const double a = 60 * kDeg, b = -30 * kDeg;
  const double dl = 2 * kR + 0.09, dr = 2 * kR + 0.01;
  const Swarm s = at({{2.0, 1.5, 0.0},
                      {2.0 + dl * std::cos(a), 1.5 + dl * std::sin(a), 0.0},
                      {2.0 + dr * std::cos(b), 1.5 + dr * std::sin(b), 0.0}});
  const ProximityThreat nearest = P::nearest_threat(s, 0), fordyca = P::fordyca_threat(s, 0);
  ASSERT_TRUE(nearest.found);
  ASSERT_TRUE(fordyca.found);
  EXPECT_LT(nearest.bearing_rad, 0.0);
  EXPECT_GT(fordyca.bearing_rad, 0.0);
  EXPECT_LT(fordyca.reading, nearest.reading);
  // Alone, the right-hand robot meets several rays: FORDYCA's loop keeps the
  // first of them in ring order, not the nearest.
  const Swarm one = at({{2.0, 1.5, 0.0}, {2.0 + dr * std::cos(b), 1.5 + dr * std::sin(b), 0.0}});
  int first = -1;
  for (int k = 0; k < P::kSensors && first < 0; ++k) {
    if (std::fabs(P::sensor_bearing(k)) <= P::kThreatBearingRad && P::ray_distance(one, 0, k) >= 0.0) first = k;
  }
  ASSERT_GE(first, 0);
  EXPECT_EQ(P::fordyca_threat(one, 0).bearing_rad, P::sensor_bearing(first));
  EXPECT_EQ(P::fordyca_threat(one, 0).reading, std::exp(-P::ray_distance(one, 0, first)));
  EXPECT_NE(P::nearest_threat(one, 0).bearing_rad, P::sensor_bearing(first));
}

}  // namespace
}  // namespace waggle::world
