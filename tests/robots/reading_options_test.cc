// The options that distinguish the readings of the paper (docs/model.md,
// section Readings): each test builds a scene by hand and fails if its switch does
// nothing.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "robots/comm_policy.h"
#include "robots/forager.h"
#include "tests/robots/scene.h"

namespace waggle::robots {
namespace {

const world::GridGeometry kGrid(24.0, 12.0, 0.2);

Packet claim(int x, int y, CellState s, int entity, int byte) {
  Packet p;
  p.x = static_cast<std::uint8_t>(x);
  p.y = static_cast<std::uint8_t>(y);
  p.state = s;
  p.entity = static_cast<std::uint8_t>(entity);
  p.pheromone = static_cast<std::uint8_t>(byte);
  return p;
}

TEST(TauEncoding, FloorNeverEncodesADecayedRelayBackToTheSendersByte) {
  for (const double rho : {0.001, 1e-5}) {
    for (int b = 1; b <= 255; ++b) {
      const double relayed = decode_tau(static_cast<std::uint8_t>(b), TauEncoding::kFloor) * (1.0 - rho);
      EXPECT_LT(encode_tau(relayed, TauEncoding::kFloor), b) << "byte " << b << " rho " << rho;
    }
  }
  // Rounding refreshes it: a claim relayed a tick later goes out as fresh.
  EXPECT_EQ(encode_tau(decode_tau(255, TauEncoding::kRound) * 0.999, TauEncoding::kRound), 255);
  EXPECT_EQ(encode_tau(decode_tau(128, TauEncoding::kRound) * 0.999, TauEncoding::kRound), 128);
  EXPECT_EQ(encode_tau(1.0, TauEncoding::kFloor), 255);
  EXPECT_EQ(encode_tau(0.999, TauEncoding::kFloor), 254);  // floor(254.745)
  EXPECT_EQ(encode_tau(0.999, TauEncoding::kRound), 255);  // round(254.745)
  EXPECT_EQ(encode_tau(0.5, TauEncoding::kFloor), 127);
  EXPECT_EQ(encode_tau(-1.0, TauEncoding::kFloor), 0);
  EXPECT_EQ(encode_tau(std::nan(""), TauEncoding::kFloor), 0);
}

TEST(TauEncoding, TenthsIsFordycasUint8OfTenTau) {
  EXPECT_EQ(encode_tau(1.0, TauEncoding::kTenths), 10);
  EXPECT_EQ(encode_tau(0.999, TauEncoding::kTenths), 9);  // truncation, not rounding
  EXPECT_EQ(encode_tau(0.5, TauEncoding::kTenths), 5);
  EXPECT_EQ(encode_tau(0.1, TauEncoding::kTenths), 1);
  EXPECT_EQ(encode_tau(0.0999, TauEncoding::kTenths), 0);
  EXPECT_EQ(encode_tau(0.0, TauEncoding::kTenths), 0);
  EXPECT_EQ(encode_tau(-3.0, TauEncoding::kTenths), 0);
  EXPECT_EQ(encode_tau(7.0, TauEncoding::kTenths), 10);  // tau clamps to 1
  EXPECT_EQ(encode_tau(std::nan(""), TauEncoding::kTenths), 0);
  EXPECT_DOUBLE_EQ(decode_tau(9, TauEncoding::kTenths), 0.9);
  EXPECT_DOUBLE_EQ(decode_tau(200, TauEncoding::kTenths), 20.0);

  // On the wire: cell (17, 42), HasBlock, block 7, tau 0.5 -> 11 2a 03 00 07 05.
  DecayTable decay{0.001, 1e-4};
  BeliefGrid b{kGrid, decay, EmptyTau::kZero};
  b.set(kGrid.index(17, 42), CellState::kHasBlock, 7, 0.5);
  CommParams p;
  p.tau_encoding = TauEncoding::kTenths;
  const CommPolicy tenths(p, kGrid);
  EXPECT_EQ(net::to_hex(encode(tenths.describe(b, kGrid.index(17, 42)))), "112a03000705");
  const CommPolicy round(CommParams{}, kGrid);
  EXPECT_EQ(net::to_hex(encode(round.describe(b, kGrid.index(17, 42)))), "112a03000780");
}

TEST(TauEncoding, TenthsReceiverReadsTenthsAndStoresAtMostOne) {
  DecayTable decay{0.001, 1e-4};
  BeliefGrid b{kGrid, decay, EmptyTau::kZero};
  CommParams p;
  p.tau_encoding = TauEncoding::kTenths;
  p.min_tau = 0.11;  // the fordyca reading: FORDYCA rejects tau <= 0.1
  const CommPolicy policy(p, kGrid);
  EXPECT_EQ(policy.accept(b, claim(5, 6, CellState::kHasBlock, 9, 1)), Acceptance::kMinTau);  // 0.1
  EXPECT_EQ(policy.accept(b, claim(5, 6, CellState::kHasBlock, 9, 2)), Acceptance::kIntegrated);
  EXPECT_DOUBLE_EQ(b.tau(kGrid.index(5, 6)), 0.2);
  EXPECT_EQ(policy.accept(b, claim(5, 6, CellState::kHasBlock, 9, 2)), Acceptance::kStale);
  EXPECT_EQ(policy.accept(b, claim(5, 7, CellState::kHasBlock, 8, 200)), Acceptance::kIntegrated);  // reads 20
  EXPECT_EQ(b.tau(kGrid.index(5, 7)), 1.0);
  // The same byte under the default encoding is 2 / 255, below min_tau.
  p.tau_encoding = TauEncoding::kRound;
  EXPECT_EQ(CommPolicy(p, kGrid).accept(b, claim(9, 9, CellState::kHasBlock, 4, 2)), Acceptance::kMinTau);
}

TEST(AcceptStates, HasBlockIntegratesBlockClaimsOnly) {
  DecayTable decay{0.001, 1e-4};
  BeliefGrid b{kGrid, decay, EmptyTau::kZero};
  CommParams p;
  p.accept_states = AcceptStates::kHasBlock;
  const CommPolicy blocks_only(p, kGrid);
  const CommPolicy any(CommParams{}, kGrid);
  EXPECT_EQ(blocks_only.accept(b, claim(5, 6, CellState::kEmpty, 0, 200)), Acceptance::kState);
  EXPECT_EQ(blocks_only.accept(b, claim(5, 6, CellState::kUnknown, 0, 200)), Acceptance::kState);
  EXPECT_EQ(b.state(kGrid.index(5, 6)), CellState::kUnknown);
  EXPECT_EQ(any.accept(b, claim(5, 6, CellState::kEmpty, 0, 200)), Acceptance::kIntegrated);
  EXPECT_EQ(blocks_only.accept(b, claim(5, 7, CellState::kHasBlock, 3, 200)), Acceptance::kIntegrated);

  // step() counts the state rejections, and every frame adds up.
  const std::vector<net::Received> inbox = {
      net::Received{
          .bytes = encode(claim(8, 8, CellState::kEmpty, 0, 250)), .corrupted = false, .sender = 0, .arrived = {}},
      net::Received{
          .bytes = encode(claim(8, 9, CellState::kHasBlock, 4, 250)), .corrupted = false, .sender = 0, .arrived = {}},
  };
  p.beta_receive = 1.0;
  p.beta_send = 0.0;
  const CommPolicy listener(p, kGrid);
  core::Rng rng{1, "test.comm"};
  CommCounters c;
  (void)listener.step(b, inbox, rng, c);
  EXPECT_EQ(c.received, 2u);
  EXPECT_EQ(c.rejected_state, 1u);
  EXPECT_EQ(c.integrated, 1u);
}

TEST(Deposit, AfterDecayLeavesACellInViewAtExactlyOneWhenTheRobotTalks) {
  for (const bool after : {false, true}) {
    Scene s(1);
    s.params.memory.deposit = after ? Deposit::kAfterDecay : Deposit::kBeforeDecay;
    s.params.memory.empty_tau = EmptyTau::kObserved;
    ASSERT_TRUE(s.arena->relocate(1, s.cell(51, 30)));
    Forager& f = s.add(0, 10.1, 6.1);  // cell (50, 30)
    for (int t = 0; t < 3; ++t) f.perceive();
    for (const int c : {s.cell(51, 30), s.cell(50, 31)}) {  // the block, an empty cell
      if (after) EXPECT_EQ(f.belief().tau(c), 1.0);
      else EXPECT_DOUBLE_EQ(f.belief().tau(c), 0.999);
    }
    EXPECT_EQ(f.belief().now(), 3);
  }
}

TEST(Inaccuracy, OnEntryCountsACellOnceWhileInViewAndAgainWhenItReenters) {
  for (const InaccuracyCount mode : {InaccuracyCount::kPerTick, InaccuracyCount::kOnEntry}) {
    Scene s(1);
    s.params.inaccuracy.count = mode;
    ASSERT_TRUE(s.arena->relocate(1, s.cell(70, 30)));
    Forager& f = s.add(0, 10.1, 6.1);  // cell (50, 30); line of sight x 48..52
    const int ghost = s.cell(51, 30);   // truth: empty
    // A wrong block claim arrives before each of three ticks in view.
    for (int t = 0; t < 3; ++t) {
      f.belief().set(ghost, CellState::kHasBlock, 9, 0.5);
      f.perceive();
    }
    const bool entry = mode == InaccuracyCount::kOnEntry;
    EXPECT_EQ(f.inaccuracies(), entry ? 1u : 3u);
    // Leave (1 m east: x 53..57), then come back: the cell enters again.
    ASSERT_EQ(s.swarm->move(0, 1.0, 0.0), 1.0);
    f.belief().set(ghost, CellState::kHasBlock, 9, 0.5);
    f.perceive();
    EXPECT_EQ(f.inaccuracies(), entry ? 1u : 3u);  // out of sight: never counts
    ASSERT_EQ(s.swarm->move(0, -1.0, 0.0), 1.0);
    f.perceive();
    EXPECT_EQ(f.inaccuracies(), entry ? 2u : 4u);
  }
}

TEST(TargetExclusion, BlockWidthSkipsABelievedBlockNextToTheRobot) {
  for (const TargetExclusion mode : {TargetExclusion::kNone, TargetExclusion::kBlockWidth}) {
    Scene s(1);
    s.params.target_exclusion = mode;
    s.params.block_width_m = 0.2;
    Forager& f = s.add(0, 10.15, 6.1);                             // in cell (50, 30)
    f.belief().set(s.cell(51, 30), CellState::kHasBlock, 3, 1.0);  // centre 0.15 m away
    f.belief().set(s.cell(52, 31), CellState::kHasBlock, 4, 1.0);  // 0.40 m away
    f.act(0);
    EXPECT_EQ(f.target_cell(), mode == TargetExclusion::kNone ? s.cell(51, 30) : s.cell(52, 31));
  }
}

// A carrier at (10, 6) on its way to the nest (to the west) meets a wall of
// nine robots, 1.4 m long, standing 0.22 m ahead of it, square across its way.
double carrier_x_after(CarryAvoidance mode, int ticks) {
  Scene s(1, 10);
  s.params.carry_avoidance = mode;
  EXPECT_TRUE(s.arena->relocate(1, s.cell(50, 30)));  // under the carrier
  Forager& f = s.add(0, 10.1, 6.1, 3.14159);
  for (int k = 0; k < 9; ++k) EXPECT_TRUE(s.swarm->place(1 + k, 9.88, 5.4 + 0.175 * k, 0.0));
  f.perceive();
  f.act(0);  // sees the block under it and picks it up
  EXPECT_EQ(f.carrying(), 1);
  EXPECT_EQ(f.state(), ForagerState::kToNest);
  for (int t = 1; t < ticks; ++t) f.act(t);
  EXPECT_EQ(s.swarm->count_overlaps(), 0);
  return s.swarm->x(0);
}

TEST(CarryAvoidance, SlideLeavesACrowdThatBlendKeepsTheCarrierBehind) {
  const double blend = carrier_x_after(CarryAvoidance::kBlend, 400);
  const double slide = carrier_x_after(CarryAvoidance::kSlide, 400);
  // Slide: ~0.8 m along the wall at 0.0126 m a tick, then on to the nest.
  EXPECT_LT(slide, 9.5);
  EXPECT_GT(blend, 9.88);  // still east of the wall
}

// The readings side by side on one scene. A receiver saw cell C empty one tick
// ago (it has moved on since); a neighbour relays a block claim about C that it
// accepted one tick ago as fresh (tau 1, now 1 - rho). spec keeps the empty
// cell at tau 0 and rounds the relay up to 255: accepted. text keeps the
// sighting at 1 - rho (observed, deposited after the decay) and floors the
// relay to 254: rejected as stale.
Acceptance relay_verdict(bool text) {
  Scene s(1);
  s.params.memory.deposit = text ? Deposit::kAfterDecay : Deposit::kBeforeDecay;
  s.params.memory.empty_tau = text ? EmptyTau::kObserved : EmptyTau::kZero;
  EXPECT_TRUE(s.arena->relocate(1, s.cell(70, 30)));
  Forager& receiver = s.add(0, 10.1, 6.1);
  const int c = s.cell(51, 30);
  receiver.perceive();  // sees C empty
  EXPECT_EQ(s.swarm->move(0, 1.0, 0.0), 1.0);
  receiver.perceive();  // one tick later, C out of sight
  EXPECT_EQ(receiver.belief().state(c), CellState::kEmpty);

  CommParams p;
  p.tau_encoding = text ? TauEncoding::kFloor : TauEncoding::kRound;
  const CommPolicy policy(p, kGrid);
  BeliefGrid neighbour{kGrid, s.decay, text ? EmptyTau::kObserved : EmptyTau::kZero};
  neighbour.set(c, CellState::kHasBlock, 1, 1.0);
  neighbour.decay();
  const Packet relay = policy.describe(neighbour, c);
  EXPECT_EQ(relay.pheromone, text ? 254 : 255);
  return policy.accept(receiver.belief(), relay);
}

TEST(Readings, ARecentEmptySightingRejectsARelayedClaimUnderTextNotSpec) {
  EXPECT_EQ(relay_verdict(false), Acceptance::kIntegrated);
  EXPECT_EQ(relay_verdict(true), Acceptance::kStale);
}

}  // namespace
}  // namespace waggle::robots
