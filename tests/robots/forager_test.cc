#include "robots/forager.h"
#include "tests/robots/scene.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <vector>

namespace waggle::robots {
namespace {

TEST(Penalty, SineConstantNoneByHand) {
  EXPECT_EQ(manipulation_penalty(PenaltyKind::kSine, 0, 0), 50);
  EXPECT_EQ(manipulation_penalty(PenaltyKind::kSine, 0, 25), 100);
  EXPECT_EQ(manipulation_penalty(PenaltyKind::kSine, 0, 10), 79);  // floor(50 sin(0.2 pi) + 50)
  EXPECT_EQ(manipulation_penalty(PenaltyKind::kSine, 0, 75), 1);   // floor(0) -> at least 1
  EXPECT_EQ(manipulation_penalty(PenaltyKind::kConstant, 7, 75), 7);
  EXPECT_EQ(manipulation_penalty(PenaltyKind::kConstant, 0, 75), 1);
  EXPECT_EQ(manipulation_penalty(PenaltyKind::kNone, 7, 75), 0);
}

TEST(Perception, CountsKnownBeliefsThatDifferFromTruthBeforeCorrecting) {
  Scene s(3);
  ASSERT_TRUE(s.arena->relocate(1, s.cell(50, 31)));
  ASSERT_TRUE(s.arena->relocate(2, s.cell(52, 32)));
  ASSERT_TRUE(s.arena->relocate(3, s.cell(70, 30)));
  Forager& f = s.add(0, 10.1, 6.1);  // cell (50, 30); line of sight x 48..52, y 28..32
  BeliefGrid& b = f.belief();
  b.set(s.cell(49, 30), CellState::kHasBlock, 9, 0.8);  // truth empty: 1
  b.set(s.cell(50, 31), CellState::kEmpty, 0, 0.0);     // truth block 1: 1
  b.set(s.cell(52, 32), CellState::kHasBlock, 2, 0.5);  // right: 0
  b.set(s.cell(48, 28), CellState::kEmpty, 0, 0.0);     // right: 0
  b.set(s.cell(60, 30), CellState::kHasBlock, 8, 0.9);  // wrong, but out of sight: 0
  // (51, 30) stays Unknown (never counts).
  f.perceive();
  EXPECT_EQ(f.inaccuracies(), 2u);
  EXPECT_EQ(b.state(s.cell(49, 30)), CellState::kEmpty);
  EXPECT_EQ(b.block(s.cell(50, 31)), 1);
  EXPECT_EQ(b.state(s.cell(51, 30)), CellState::kEmpty);
  EXPECT_EQ(b.state(s.cell(60, 30)), CellState::kHasBlock);
  EXPECT_DOUBLE_EQ(b.tau(s.cell(50, 31)), 0.999);  // observed, then one decay step
  f.perceive();  // now consistent
  EXPECT_EQ(f.inaccuracies(), 2u);
}

TEST(Perception, LineOfSightIsClippedAtWalls) {
  Scene s(1);
  ASSERT_TRUE(s.arena->relocate(1, s.cell(0, 0)));
  Forager& f = s.add(0, 0.1, 0.1);
  f.perceive();
  EXPECT_EQ(f.belief().block(s.cell(0, 0)), 1);
  EXPECT_EQ(f.belief().state(s.cell(2, 2)), CellState::kEmpty);
  EXPECT_EQ(f.belief().state(s.cell(3, 0)), CellState::kUnknown);
}

TEST(Forager, GoesToTheBlockItBelievesInPicksItUpAndDeliversIt) {
  Scene s(2);
  ASSERT_TRUE(s.arena->relocate(1, s.cell(100, 30)));  // (20.1, 6.1)
  ASSERT_TRUE(s.arena->relocate(2, s.cell(100, 55)));
  Forager& f = s.add(0, 10.0, 6.0, 3.14159);  // facing away from the block
  f.belief().set(s.cell(100, 30), CellState::kHasBlock, 1, 0.9);
  std::int64_t t = 0;
  for (; t < 2000 && f.carrying() == 0; ++t) {
    f.tick(t);
    if (f.carrying() == 0) {
      ASSERT_EQ(f.target_cell(), s.cell(100, 30)) << "tick " << t;
    }
  }
  ASSERT_EQ(f.carrying(), 1) << "never picked up its believed block";
  // About 10.1 m at 0.1 m/s (0.02 m a tick) = 505 ticks, straight there.
  EXPECT_GE(t, 500);
  EXPECT_LT(t, 520);
  EXPECT_EQ(s.arena->block_cell(1), -1);
  EXPECT_EQ(f.inaccuracies(), 0u);
  for (; t < 4000 && f.delivered() == 0; ++t) f.tick(t);
  EXPECT_EQ(f.delivered(), 1u);
  EXPECT_EQ(s.arena->delivered(), 1u);
  EXPECT_EQ(s.arena->blocks_on_cells(), 2);
  EXPECT_GE(s.arena->block_cell(1), 0);  // respawned with the same id
}

TEST(Forager, ABelievedBlockThatIsGoneIsCorrectedAndTheNextChosen) {
  Scene s(1);
  ASSERT_TRUE(s.arena->relocate(1, s.cell(40, 10)));
  Forager& f = s.add(0, 6.0, 6.0);
  BeliefGrid& b = f.belief();
  b.set(s.cell(50, 30), CellState::kHasBlock, 7, 1.0);  // a ghost, 4 m away: chosen first
  b.set(s.cell(40, 10), CellState::kHasBlock, 1, 0.2);  // real, farther and staler
  std::int64_t t = 0;
  f.tick(t++);
  ASSERT_EQ(f.target_cell(), s.cell(50, 30));
  for (; t < 3000 && f.carrying() == 0; ++t) f.tick(t);
  EXPECT_EQ(f.carrying(), 1);
  EXPECT_EQ(b.state(s.cell(50, 30)), CellState::kEmpty);  // corrected on sight
  EXPECT_EQ(f.inaccuracies(), 1u);                         // the ghost, once
}

TEST(Forager, PicksUpABlockItReachesOnTheWayToAnother) {
  Scene s(2);
  ASSERT_TRUE(s.arena->relocate(1, s.cell(80, 30)));  // on the straight line to the target
  ASSERT_TRUE(s.arena->relocate(2, s.cell(100, 30)));
  Forager& f = s.add(0, 10.1, 6.1);
  f.belief().set(s.cell(100, 30), CellState::kHasBlock, 2, 1.0);  // block 1 is not yet known
  for (std::int64_t t = 0; t < 1000 && f.carrying() == 0; ++t) f.tick(t);
  EXPECT_EQ(f.carrying(), 1);
  EXPECT_EQ(s.arena->block_cell(2), s.cell(100, 30));
}

TEST(Forager, CrwTargetsWhatItSeesAndNeverCountsInaccuracies) {
  Scene s(75, 16, "crw");
  for (int i = 0; i < 16; ++i) s.add(i, 19.0 + 0.3 * (i % 4), 3.0 + 1.5 * (i / 4));
  for (std::int64_t t = 0; t < 5000; ++t)
    for (auto& f : s.foragers) f->tick(t);
  std::uint64_t delivered = 0;
  for (auto& f : s.foragers) {
    EXPECT_FALSE(f->has_memory());
    EXPECT_EQ(f->inaccuracies(), 0u);
    delivered += f->delivered();
  }
  EXPECT_GT(delivered, 0u);
  EXPECT_EQ(s.arena->delivered(), delivered);
}

int overlap_ticks() {
  // Full length by default; WAGGLE_OVERLAP_TICKS shortens it (e.g. under
  // sanitizers) without weakening what each tick checks.
  const char* env = std::getenv("WAGGLE_OVERLAP_TICKS");
  return env != nullptr ? std::atoi(env) : 50000;
}

TEST(Forager, NoOverlapEver128RobotsFullRun) {
  Scene s(75, 128, "silent");
  s.params.penalty = PenaltyKind::kSine;
  s.foragers.clear();
  core::Rng rng(3, "test.start");
  s.swarm->place_random(rng, 2.0, 22.0, 2.0, 10.0);
  for (int i = 0; i < 128; ++i) s.foragers.push_back(std::make_unique<Forager>(i, s.params, s.ctx, 3, nullptr));
  const int ticks = overlap_ticks();
  const double r = s.swarm->radius_m();
  for (int t = 0; t < ticks; ++t) {
    for (auto& f : s.foragers) f->tick(t);
    if (t % 10 == 0 || t == ticks - 1) {
      // Independent of the spatial index: all pairs.
      for (int i = 0; i < 128; ++i) {
        ASSERT_GE(s.swarm->x(i), r);
        ASSERT_LE(s.swarm->x(i), 24.0 - r);
        ASSERT_GE(s.swarm->y(i), r);
        ASSERT_LE(s.swarm->y(i), 12.0 - r);
        for (int j = 0; j < i; ++j) {
          const double dx = s.swarm->x(i) - s.swarm->x(j), dy = s.swarm->y(i) - s.swarm->y(j);
          ASSERT_GE(dx * dx + dy * dy, 4 * r * r) << "robots " << i << " and " << j << " overlap at tick " << t;
        }
      }
    }
  }
  std::uint64_t delivered = 0;
  for (auto& f : s.foragers) delivered += f->delivered();
  EXPECT_GT(delivered, static_cast<std::uint64_t>(ticks) / 1000);  // they do forage, not just stand still
}

// The [robots] and [memory] settings check themselves and name the field as
// the section does (the scenario adds the section; tests/experiment covers that).
TEST(ForagerSettings, DefaultsValidateAndEachBadValueNamesItsField) {
  EXPECT_FALSE(ForagerSettings{}.validate());
  EXPECT_FALSE(MemorySettings{}.validate());
  const auto field = [](const core::ParamCheck& e) { return e ? e->field : std::string("(none)"); };
  ForagerSettings f;
  f.explore_speed_mps = 0.2;  // above max_speed
  EXPECT_EQ(field(f.validate()), "explore_speed");
  f = {};
  f.los_cells = 4;
  EXPECT_EQ(field(f.validate()), "los_cells");
  f = {};
  f.heading_noise_deg = 181;
  EXPECT_EQ(field(f.validate()), "heading_noise");
  f = {};
  f.nest_drop_ticks = -1;
  EXPECT_EQ(field(f.validate()), "nest_drop_ticks");
  MemorySettings m;
  m.rho = 1.5;
  EXPECT_EQ(field(m.validate()), "rho");
  m = {};
  m.forget_below = 1.0;
  EXPECT_EQ(field(m.validate()), "forget_below");
  m.forget_below = 0.0;  // never forget
  EXPECT_FALSE(m.validate());
}

}  // namespace
}  // namespace waggle::robots
