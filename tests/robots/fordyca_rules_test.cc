// The rules FORDYCA's two runnable versions differ in (robots/forager.h,
// robots/comm_policy.h, robots/belief_grid.h; readings fordyca_ace84533 and
// fordyca_65f9cedf), each on a hand-built scene that shows it.

#include <gtest/gtest.h>

#include <vector>

#include "robots/comm_policy.h"
#include "robots/controller.h"
#include "robots/forager.h"
#include "robots/message.h"
#include "tests/robots/scene.h"

namespace waggle::robots {
namespace {

Packet block_claim(int x, int y, std::uint8_t id, std::uint8_t tenths) {
  Packet p;
  p.x = static_cast<std::uint8_t>(x);
  p.y = static_cast<std::uint8_t>(y);
  p.state = CellState::kHasBlock;
  p.entity = id;
  p.pheromone = tenths;
  return p;
}

// FORDYCA's receive path: tenths, block claims only, tau > 0.1, stored at 1.0.
CommParams fordyca_receive(ClaimLanding where) {
  CommParams c;
  c.tau_encoding = TauEncoding::kTenths;
  c.accept_states = AcceptStates::kHasBlock;
  c.min_tau = 0.11;
  c.accept_tau = AcceptTau::kReset;
  c.claims = where;
  return c;
}

TEST(ClaimStore, AStoredClaimSurvivesASightingOfItsEmptyCell) {
  Scene s(1);
  ASSERT_TRUE(s.arena->relocate(1, s.cell(100, 30)));
  Forager& f = s.add(0, 10.1, 6.1);  // cell (50, 30); line of sight x 48..52, y 28..32
  BeliefGrid& b = f.belief();
  const CommPolicy store(fordyca_receive(ClaimLanding::kStore), s.arena->grid(), controller_named("rcs"));
  // A claim about block 7 in a cell the robot is about to see empty.
  ASSERT_EQ(store.accept(b, block_claim(51, 30, 7, 9)), Acceptance::kIntegrated);
  EXPECT_EQ(b.state(s.cell(51, 30)), CellState::kUnknown) << "the grid cell is not written";
  f.perceive();
  EXPECT_EQ(b.state(s.cell(51, 30)), CellState::kEmpty) << "sight writes the grid cell";
  ASSERT_EQ(b.stored_claims().size(), 1u) << "but the stored claim stays";
  EXPECT_EQ(b.stored_claims()[0].cell, s.cell(51, 30));
  EXPECT_EQ(b.stored_claims()[0].id, 7);
  // The stale test reads the grid cell (tau 0): every repeat is accepted and
  // refreshes the stored claim to 1.0.
  b.decay();
  EXPECT_LT(b.claim_tau(b.stored_claims()[0]), 1.0);
  EXPECT_EQ(store.accept(b, block_claim(51, 30, 7, 9)), Acceptance::kIntegrated);
  EXPECT_DOUBLE_EQ(b.claim_tau(b.stored_claims()[0]), 1.0);
  // It leaves when the robot sees block 7 elsewhere ...
  b.observe_block(s.cell(60, 30), 7);
  EXPECT_TRUE(b.stored_claims().empty());
  // ... or another block in its cell.
  ASSERT_EQ(store.accept(b, block_claim(52, 31, 8, 9)), Acceptance::kIntegrated);
  b.observe_block(s.cell(52, 31), 9);
  EXPECT_TRUE(b.stored_claims().empty());

  // The same claim landing in the grid (ace84533) is corrected by sight.
  Scene t(1);
  ASSERT_TRUE(t.arena->relocate(1, t.cell(100, 30)));
  Forager& g = t.add(0, 10.1, 6.1);
  const CommPolicy grid(fordyca_receive(ClaimLanding::kBelief), t.arena->grid(), controller_named("rcs"));
  ASSERT_EQ(grid.accept(g.belief(), block_claim(51, 30, 7, 9)), Acceptance::kIntegrated);
  EXPECT_EQ(g.belief().state(t.cell(51, 30)), CellState::kHasBlock);
  EXPECT_TRUE(g.belief().claimed(t.cell(51, 30)));
  g.perceive();
  EXPECT_EQ(g.belief().state(t.cell(51, 30)), CellState::kEmpty);
  EXPECT_FALSE(g.belief().claimed(t.cell(51, 30)));
  EXPECT_EQ(g.inaccuracies(), 1u) << "the wrong claim counts as an inaccuracy once";
}

TEST(ClaimStore, AStoreOnlyClaimIsNeverSentAndARelayCanBeRefused) {
  Scene s(1);
  Forager& f = s.add(0, 10.1, 6.1);
  BeliefGrid& b = f.belief();
  const CommPolicy store(fordyca_receive(ClaimLanding::kStore), s.arena->grid(), controller_named("utility"));
  ASSERT_EQ(store.accept(b, block_claim(80, 30, 5, 9)), Acceptance::kIntegrated);
  // A sender describes grid cells: the stored claim's cell reads Unknown ...
  EXPECT_EQ(store.describe(b, s.cell(80, 30)).state, CellState::kUnknown);
  // ... and utility, which describes the best believed block, has none.
  core::Rng rng{4, "test.relay"};
  EXPECT_FALSE(store.select(b, rng).has_value());

  // In the grid a claim is passed on, unless comm.relay = false.
  CommParams relay = fordyca_receive(ClaimLanding::kBelief);
  const CommPolicy passes(relay, s.arena->grid(), controller_named("utility"));
  relay.relay = false;
  const CommPolicy keeps(relay, s.arena->grid(), controller_named("utility"));
  BeliefGrid& c = s.add(0, 10.1, 6.1).belief();
  ASSERT_EQ(passes.accept(c, block_claim(80, 30, 5, 9)), Acceptance::kIntegrated);
  EXPECT_EQ(passes.describe(c, s.cell(80, 30)).state, CellState::kHasBlock);
  EXPECT_EQ(passes.describe(c, s.cell(80, 30)).entity, 5);
  const Packet kept = keeps.describe(c, s.cell(80, 30));
  EXPECT_EQ(kept.state, CellState::kUnknown);
  EXPECT_EQ(kept.pheromone, 0);
  // Once the robot has seen the cell, the belief is its own and is sent.
  c.observe_block(s.cell(80, 30), 5);
  EXPECT_EQ(keeps.describe(c, s.cell(80, 30)).state, CellState::kHasBlock);
}

TEST(ClaimStore, EntityZeroIsABlockOnlyWhenAsked) {
  Scene s(1);
  BeliefGrid& b = s.add(0, 10.1, 6.1).belief();
  CommParams p = fordyca_receive(ClaimLanding::kBelief);
  const CommPolicy refuses(p, s.arena->grid(), controller_named("rcs"));
  p.entity_zero_is_block = true;
  const CommPolicy accepts(p, s.arena->grid(), controller_named("rcs"));
  EXPECT_EQ(refuses.accept(b, block_claim(80, 30, 0, 9)), Acceptance::kMalformed);
  EXPECT_EQ(accepts.accept(b, block_claim(80, 30, 0, 9)), Acceptance::kIntegrated);
  EXPECT_EQ(b.state(s.cell(80, 30)), CellState::kHasBlock);
}

TEST(ClaimWidth, AClaimedBlockIsSkippedWithinItsWidthASightedOneIsNot) {
  Scene s(1);
  s.params.target_exclusion = TargetExclusion::kBlockWidth;
  s.params.claim_width_m = 1.0;
  Forager& f = s.add(0, 10.1, 6.1);  // cell (50, 30); sees x 48..52
  BeliefGrid& b = f.belief();
  // Block 4 claimed at (54, 30), 0.8 m away and out of sight.
  b.set_claimed(s.cell(54, 30), CellState::kHasBlock, 4, 1.0);
  f.tick(0);
  EXPECT_EQ(f.target_cell(), -1) << "a claimed block within 1 m is skipped";
  EXPECT_EQ(f.state(), ForagerState::kExplore);
  // Sighted (its own belief), the same block is chosen (its 0.2 m width).
  Scene t(1);
  t.params.target_exclusion = TargetExclusion::kBlockWidth;
  t.params.claim_width_m = 1.0;
  Forager& g = t.add(0, 10.1, 6.1);
  g.belief().set(t.cell(54, 30), CellState::kHasBlock, 4, 1.0);
  g.tick(0);
  EXPECT_EQ(g.target_cell(), t.cell(54, 30));
  EXPECT_EQ(g.trips().from_sighting, 1u);
  // A claim farther than 1 m is chosen, and the trip counts as from a claim.
  Scene u(1);
  u.params.target_exclusion = TargetExclusion::kBlockWidth;
  u.params.claim_width_m = 1.0;
  Forager& h = u.add(0, 10.1, 6.1);
  h.belief().set_claimed(u.cell(56, 30), CellState::kHasBlock, 4, 1.0);  // 1.2 m
  h.tick(0);
  EXPECT_EQ(h.target_cell(), u.cell(56, 30));
  EXPECT_EQ(h.trips().from_claim, 1u);
}

TEST(ClaimWidth, AStoredClaimIsATargetAndItsPickupEmptiesTheStore) {
  Scene s(1);
  ASSERT_TRUE(s.arena->relocate(1, s.cell(60, 30)));
  s.params.arrival = Arrival::kPoint;
  s.params.pickup_on_way = false;
  Forager& f = s.add(0, 10.1, 6.1);
  const CommPolicy store(fordyca_receive(ClaimLanding::kStore), s.arena->grid(), controller_named("rcs"));
  ASSERT_EQ(store.accept(f.belief(), block_claim(60, 30, 1, 9)), Acceptance::kIntegrated);
  std::int64_t t = 0;
  for (; t < 1000 && f.carrying() == 0; ++t) f.tick(t);
  EXPECT_EQ(f.carrying(), 1);
  EXPECT_EQ(f.trips().from_claim, 1u);
  EXPECT_EQ(f.trips().picked_up, 1u);
  EXPECT_TRUE(f.belief().stored_claims().empty());
}

TEST(Trips, ACommittedRobotDrivesPastANearerBlock) {
  for (const bool on_way : {true, false}) {
    Scene s(2);
    ASSERT_TRUE(s.arena->relocate(1, s.cell(80, 30)));  // on the straight line to the target
    ASSERT_TRUE(s.arena->relocate(2, s.cell(100, 30)));
    s.params.retarget = Retarget::kNever;
    s.params.arrival = Arrival::kPoint;
    s.params.pickup_on_way = on_way;
    Forager& f = s.add(0, 10.1, 6.1);
    f.belief().set(s.cell(100, 30), CellState::kHasBlock, 2, 1.0);
    for (std::int64_t t = 0; t < 1000 && f.carrying() == 0; ++t) {
      f.tick(t);
      if (f.carrying() == 0) {
        ASSERT_EQ(f.target_cell(), s.cell(100, 30)) << "tick " << t;
      }
    }
    EXPECT_EQ(f.carrying(), on_way ? 1 : 2) << "pickup_on_way " << on_way;
    EXPECT_EQ(f.trips().picked_up, 1u);
    EXPECT_EQ(f.trips().picked_on_way, on_way ? 1u : 0u);
  }
}

TEST(Trips, ACommittedRobotArrivesAtAGhostABelievingOneAbandonsIt) {
  for (const Retarget rule : {Retarget::kBelieved, Retarget::kNever}) {
    Scene s(1);
    ASSERT_TRUE(s.arena->relocate(1, s.cell(40, 10)));
    s.params.retarget = rule;
    Forager& f = s.add(0, 6.0, 6.0);
    f.belief().set(s.cell(50, 30), CellState::kHasBlock, 7, 1.0);  // a ghost, 4 m away
    f.tick(0);
    ASSERT_EQ(f.target_cell(), s.cell(50, 30));
    // Until it is about 0.5 m from the ghost, when it sees the cell empty.
    bool reached = false;
    for (std::int64_t t = 1; t < 400; ++t) {
      f.tick(t);
      if (f.belief().state(s.cell(50, 30)) == CellState::kEmpty && !reached) {
        reached = true;
        if (rule == Retarget::kNever) {
          EXPECT_EQ(f.target_cell(), s.cell(50, 30)) << "still committed";
        } else {
          EXPECT_NE(f.target_cell(), s.cell(50, 30)) << "gave up at once";
        }
      }
      if (f.trips().nothing_found + f.trips().abandoned > 0) break;
    }
    ASSERT_TRUE(reached);
    EXPECT_EQ(f.trips().nothing_found, rule == Retarget::kNever ? 1u : 0u);
    EXPECT_EQ(f.trips().abandoned, rule == Retarget::kNever ? 0u : 1u);
  }
}

// A carrier whose nest is a 0.54 m square with a robot standing in its middle:
// avoidance keeps turning it out again while it moves its in-nest ticks.
int drops_outside(NestDrop rule, int trials, int* delivered) {
  int outside = 0;
  *delivered = 0;
  for (int k = 0; k < trials; ++k) {
    world::ArenaParams ap;
    ap.nest_width_m = 0.54;  // the obstacle keeps the carrier about 0.27 m from the centre
    ap.nest_height_m = 0.54;
    Scene s(1, 2, "silent", ap);
    s.params.nest_drop = rule;
    const double y = 5.6 + 0.04 * k;
    EXPECT_TRUE(s.arena->relocate(1, s.cell(17, static_cast<int>(y / 0.2))));
    Forager& f = s.add(0, 3.5, y, 3.14159);
    s.add(1, 2.4, 6.0);  // never ticked: an obstacle at the nest's centre
    for (std::int64_t t = 0; t < 20000 && f.delivered() == 0; ++t) {
      const double x0 = s.swarm->x(0), y0 = s.swarm->y(0);
      f.tick(t);
      if (f.delivered() == 1) {
        ++*delivered;
        // The robot stands still while it waits for the drop.
        if (!s.arena->in_nest(x0, y0)) ++outside;
      }
    }
  }
  return outside;
}

TEST(NestDrop, InsideDropsOnlyWithTheCentreInTheNest) {
  int delivered_anywhere = 0, delivered_inside = 0;
  const int anywhere = drops_outside(NestDrop::kWhereItStands, 20, &delivered_anywhere);
  const int inside = drops_outside(NestDrop::kInside, 20, &delivered_inside);
  EXPECT_EQ(delivered_anywhere, 20);
  EXPECT_EQ(delivered_inside, 20) << "a robot pushed out goes back in and drops";
  EXPECT_GT(anywhere, 0) << "the scene must push some carriers out, or it shows nothing";
  EXPECT_EQ(inside, 0);
}

}  // namespace
}  // namespace waggle::robots
