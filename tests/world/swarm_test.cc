#include "world/swarm.h"

#include <gtest/gtest.h>

namespace waggle::world {
namespace {

TEST(Swarm, PlaceRefusesOverlapAndWalls) {
  Swarm s(3, 0.085, 24.0, 12.0);
  EXPECT_TRUE(s.place(0, 5.0, 5.0, 0.0));
  EXPECT_FALSE(s.place(1, 5.16, 5.0, 0.0));  // 0.16 < 0.17
  EXPECT_TRUE(s.place(1, 5.171, 5.0, 0.0));  // just clear
  EXPECT_FALSE(s.place(2, 0.08, 5.0, 0.0));  // through the wall
  EXPECT_TRUE(s.place(2, 0.085, 5.0, 0.0));
  EXPECT_EQ(s.count_overlaps(), 0);
}

TEST(Swarm, MoveShortensOrRefusesAStepIntoAnotherRobot) {
  Swarm s(2, 0.085, 24.0, 12.0);
  ASSERT_TRUE(s.place(0, 5.0, 5.0, 0.0));
  ASSERT_TRUE(s.place(1, 5.19, 5.0, 0.0));  // gap 0.02
  EXPECT_DOUBLE_EQ(s.move(0, 0.02, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(s.x(0), 5.02);
  EXPECT_DOUBLE_EQ(s.move(0, 0.02, 0.0), 0.0);  // even a quarter step would overlap
  EXPECT_DOUBLE_EQ(s.x(0), 5.02);
  EXPECT_DOUBLE_EQ(s.move(0, -0.02, 0.0), 1.0);  // moving away is fine
  EXPECT_DOUBLE_EQ(s.move(0, 0.0, 0.0), 1.0);
  EXPECT_EQ(s.count_overlaps(), 0);
}

TEST(Swarm, IndexFollowsMovesAcrossBuckets) {
  Swarm s(2, 0.085, 24.0, 12.0, 0.5);
  ASSERT_TRUE(s.place(0, 0.45, 0.3, 0.0));
  ASSERT_TRUE(s.place(1, 1.5, 0.3, 0.0));
  for (int k = 0; k < 40; ++k) ASSERT_GT(s.move(0, 0.02, 0.0), 0.0);  // to x = 1.25, two buckets on
  int seen = 0;
  s.for_each_near(1.5, 0.3, 0.5, 1, [&](int j) { seen += j == 0; });
  EXPECT_EQ(seen, 1);
  EXPECT_DOUBLE_EQ(s.move(0, 0.1, 0.0), 0.5);  // 1.35 would overlap robot 1; 1.30 fits
}

TEST(Swarm, RandomPlacementDoesNotOverlap) {
  Swarm s(128, 0.085, 24.0, 12.0);
  core::Rng rng(1, "test.placement");
  s.place_random(rng, 2.0, 22.0, 2.0, 10.0);
  EXPECT_EQ(s.count_overlaps(), 0);
  for (int i = 0; i < s.size(); ++i) {
    EXPECT_GE(s.x(i), 2.0);
    EXPECT_LT(s.x(i), 22.0);
    for (int j = 0; j < i; ++j) {
      const double dx = s.x(i) - s.x(j), dy = s.y(i) - s.y(j);
      EXPECT_GE(dx * dx + dy * dy, 0.17 * 0.17);
    }
  }
}

}  // namespace
}  // namespace waggle::world
