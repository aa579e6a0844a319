#include "world/footbot_physics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>

#include "core/rng.h"

namespace waggle::world {
namespace {

using W = FootbotWorld;
constexpr double kTick = 0.2;  // s: the paper's 5 ticks a second

// Differential drive as ARGoS integrates it: the wheel speeds set at the
// start of a tick give the body a velocity along its heading at that moment,
// held over the tick's sub-steps, and an angular velocity. Chipmunk moves
// bodies before it solves the joints, so the first sub-step after a command
// still moves with the velocity of the one before (a lag of dt / 10; the
// drive's force limit is no limit here: 15 N on 1.6 kg changes the speed by
// 0.19 m/s in one sub-step).
struct Kinematics {
  double x, y, a;
  double vx = 0, vy = 0, w = 0;  // the velocity the body last had
  void tick(double left, double right) {
    const double v = 0.5 * (left + right);
    const double nvx = v * std::cos(a), nvy = v * std::sin(a), nw = (right - left) / W::kInterwheelM;
    const double h = kTick / W::kSubsteps;
    for (int k = 0; k < W::kSubsteps; ++k) {
      if (k == 1) vx = nvx, vy = nvy, w = nw;
      x += vx * h;
      y += vy * h;
      a += w * h;
    }
    vx = nvx, vy = nvy, w = nw;
  }
};

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

// What the iterative solver leaves between the body and its control.
constexpr double kPositionTolM = 1e-4;
constexpr double kHeadingTolRad = 1e-5;

TEST(FootbotPhysics, DrivenStraightItCoversSpeedTimesTime) {
  W w(10, 10);
  w.add_robot(1, 2, 0);
  for (int t = 0; t < 50; ++t) {
    w.set_wheels(0, 0.1, 0.1);
    w.step(kTick);
  }
  // 1 m in 10 s, less the first sub-step (0.02 s at rest)
  EXPECT_NEAR(w.x(0), 1 + 0.1 * (50 * kTick - kTick / W::kSubsteps), kPositionTolM);
  EXPECT_NEAR(w.y(0), 2, 1e-9);
  EXPECT_NEAR(w.heading(0), 0, 1e-9);
}

TEST(FootbotPhysics, AWheelSpeedAboveTheCapDrivesAtTheCap) {
  W w(10, 10);
  w.add_robot(1, 2, 0);
  for (int t = 0; t < 50; ++t) {
    w.set_wheels(0, 5.0, 5.0);
    w.step(kTick);
  }
  EXPECT_NEAR(w.x(0), 1 + W::kMaxWheelSpeedMps * (50 * kTick - kTick / W::kSubsteps), kPositionTolM);
}

TEST(FootbotPhysics, ATurnFollowsTheDifferentialDriveKinematics) {
  W w(10, 10);
  w.add_robot(5, 5, 0.3);
  Kinematics k{5, 5, 0.3};
  for (int t = 0; t < 60; ++t) {  // 12 s: 4.3 rad round a circle of 0.21 m
    w.set_wheels(0, 0.05, 0.1);
    k.tick(0.05, 0.1);
    w.step(kTick);
    ASSERT_NEAR(w.x(0), k.x, kPositionTolM) << "tick " << t;
    ASSERT_NEAR(w.y(0), k.y, kPositionTolM) << "tick " << t;
    ASSERT_NEAR(wrap(w.heading(0) - k.a), 0, kHeadingTolRad) << "tick " << t;
  }
}

TEST(FootbotPhysics, OppositeWheelsTurnOnTheSpot) {
  W w(10, 10);
  w.add_robot(5, 5, 0);
  for (int t = 0; t < 10; ++t) {
    w.set_wheels(0, -0.1, 0.1);
    w.step(kTick);
  }
  EXPECT_NEAR(w.x(0), 5, 1e-6);
  EXPECT_NEAR(w.y(0), 5, 1e-6);
  EXPECT_NEAR(wrap(w.heading(0) - 0.2 / W::kInterwheelM * (10 * kTick - kTick / W::kSubsteps)), 0, kHeadingTolRad);
}

TEST(FootbotPhysics, TwoBodiesPushedTogetherDoNotInterpenetrateBeyondTheSlop) {
  W w(10, 10);
  w.add_robot(1, 1, 0);                   // drives east
  w.add_robot(1.4, 1, std::numbers::pi);  // drives west, into it
  double deepest = 0;
  for (int t = 0; t < 100; ++t) {
    w.set_wheels(0, 0.1, 0.1);
    w.set_wheels(1, 0.1, 0.1);
    w.step(kTick);
    deepest = std::max(deepest, w.deepest_overlap());
  }
  EXPECT_LE(deepest, W::kCollisionSlopM);
  // Far inside it in fact: the contact stops the approach the sub-step it is
  // found, and the drives' 15 N never squeeze the discs further.
  EXPECT_LT(deepest, 0.01);
  // They met (centres about two radii apart) and stalled there.
  EXPECT_NEAR(w.x(1) - w.x(0), 2 * W::kRadiusM, 0.01);
  EXPECT_NEAR(0.5 * (w.x(0) + w.x(1)), 1.2, 0.01);
}

TEST(FootbotPhysics, AStandingRobotIsPushedAtHalfThePushersSpeed) {
  // A robot with its wheels at 0 is held by the same 15 N a driving one
  // pushes with. The two forces cancel once they touch, and nothing rubs on
  // the ground in this 2D model, so the pair keeps the speed the contact
  // left it: a perfectly inelastic collision (elasticity 0) of equal masses,
  // half the pusher's speed. ARGoS's dynamics2d foot-bots behave the same.
  W w(10, 10);
  w.add_robot(1, 1, 0);
  w.add_robot(1.3, 1, 0);
  double before = 0;
  for (int t = 0; t < 60; ++t) {
    if (t == 50) before = w.x(1);
    w.set_wheels(0, 0.1, 0.1);
    w.set_wheels(1, 0, 0);
    w.step(kTick);
  }
  EXPECT_NEAR((w.x(1) - before) / (10 * kTick), 0.05, 1e-3);
  EXPECT_NEAR(w.x(1) - w.x(0), 2 * W::kRadiusM, 0.01);
  EXPECT_LE(w.deepest_overlap(), W::kCollisionSlopM);
}

TEST(FootbotPhysics, ARobotDrivenIntoAWallStops) {
  W w(4, 4);
  w.add_robot(0.5, 2, std::numbers::pi);  // facing the wall at x = 0
  for (int t = 0; t < 50; ++t) {           // 1 m of driving for 0.41 m of room
    w.set_wheels(0, 0.1, 0.1);
    w.step(kTick);
  }
  const double stopped = w.x(0);
  EXPECT_NEAR(stopped, W::kRadiusM, 0.01);
  EXPECT_LE(w.deepest_overlap(), W::kCollisionSlopM);
  w.set_wheels(0, 0.1, 0.1);
  w.step(kTick);
  EXPECT_NEAR(w.x(0), stopped, 1e-4);  // still pushing, not moving
}

TEST(FootbotPhysics, ARobotOutsideTheArenaIsRefused) {
  W w(4, 4);
  EXPECT_THROW(w.add_robot(0.01, 2, 0), std::invalid_argument);
  EXPECT_THROW(w.add_robot(2, 3.99, 0), std::invalid_argument);
  EXPECT_THROW(W(0.1, 4), std::invalid_argument);
}

// A crowd driven by random wheel speeds: the same calls give the same bits,
// and the run's bits are pinned on this platform (Chipmunk calls the C
// library's cos and sin: another C library may change the last bits, and
// with them this hash; see src/world/footbot_physics.h).
std::uint64_t crowd_hash() {
  W w(3, 3);
  for (int i = 0; i < 25; ++i) w.add_robot(0.4 + 0.5 * (i % 5), 0.4 + 0.5 * (i / 5), 0.7 * i);
  core::Rng rng(7, "footbot");
  for (int t = 0; t < 300; ++t) {
    for (int i = 0; i < w.size(); ++i) w.set_wheels(i, rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
    w.step(kTick);
  }
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (int i = 0; i < w.size(); ++i) {
    for (const double v : {w.x(i), w.y(i), w.heading(i)}) {
      std::uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      h = (h ^ bits) * 0x100000001b3ull;
    }
  }
  EXPECT_LE(w.deepest_overlap(), W::kCollisionSlopM);
  return h;
}

TEST(FootbotPhysics, GoldenCrowdRun) {
  const std::uint64_t a = crowd_hash();
  EXPECT_EQ(a, crowd_hash());
  EXPECT_EQ(a, 0x6ce4922ef50723a7u) << std::hex << a;
}

}  // namespace
}  // namespace waggle::world
