#include "robots/comm_policy.h"

#include <gtest/gtest.h>

#include <vector>

namespace waggle::robots {
namespace {

const world::GridGeometry kGrid(24.0, 12.0, 0.2);

struct Fixture : ::testing::Test {
  DecayTable decay{0.001, 1e-4};
  BeliefGrid belief{kGrid, decay, EmptyTau::kZero};
  core::Rng rng{1, "test.comm"};
};

Packet packet(int x, int y, CellState s, int entity, int byte) {
  Packet p;
  p.x = static_cast<std::uint8_t>(x);
  p.y = static_cast<std::uint8_t>(y);
  p.state = s;
  p.entity = static_cast<std::uint8_t>(entity);
  p.pheromone = static_cast<std::uint8_t>(byte);
  return p;
}

using AcceptRule = Fixture;

TEST_F(AcceptRule, StaleWhenNotStrictlyFresherTiesReject) {
  const CommPolicy policy(CommParams{}, kGrid);
  const int c = kGrid.index(30, 20);
  belief.set(c, CellState::kHasBlock, 3, 100.0 / 255.0);
  EXPECT_EQ(policy.accept(belief, packet(30, 20, CellState::kEmpty, 0, 100)), Acceptance::kStale);  // tie
  EXPECT_EQ(policy.accept(belief, packet(30, 20, CellState::kEmpty, 0, 99)), Acceptance::kStale);
  EXPECT_EQ(belief.state(c), CellState::kHasBlock);
  EXPECT_EQ(policy.accept(belief, packet(30, 20, CellState::kEmpty, 0, 101)), Acceptance::kIntegrated);
  EXPECT_EQ(belief.state(c), CellState::kEmpty);
  EXPECT_DOUBLE_EQ(belief.tau(c), 101.0 / 255.0);  // accept_tau = received
}

TEST_F(AcceptRule, UnknownReceiverTakesAnyPositiveTauAndZeroIsStale) {
  const CommPolicy policy(CommParams{}, kGrid);
  EXPECT_EQ(policy.accept(belief, packet(5, 6, CellState::kHasBlock, 9, 0)), Acceptance::kStale);
  EXPECT_EQ(policy.accept(belief, packet(5, 6, CellState::kHasBlock, 9, 1)), Acceptance::kIntegrated);
  EXPECT_EQ(belief.block(kGrid.index(5, 6)), 9);
  EXPECT_EQ(belief.has_block_cells().size(), 1u);
}

TEST_F(AcceptRule, ResetMinTauAndMalformed) {
  CommParams p;
  p.accept_tau = AcceptTau::kReset;
  p.min_tau = 0.1;
  const CommPolicy policy(p, kGrid);
  EXPECT_EQ(policy.accept(belief, packet(5, 6, CellState::kHasBlock, 9, 25)), Acceptance::kMinTau);  // 0.098
  EXPECT_EQ(policy.accept(belief, packet(5, 6, CellState::kHasBlock, 9, 26)), Acceptance::kIntegrated);
  EXPECT_EQ(belief.tau(kGrid.index(5, 6)), 1.0);  // reset
  EXPECT_EQ(policy.accept(belief, packet(120, 6, CellState::kHasBlock, 9, 200)), Acceptance::kMalformed);
  EXPECT_EQ(policy.accept(belief, packet(5, 60, CellState::kHasBlock, 9, 200)), Acceptance::kMalformed);
  EXPECT_EQ(policy.accept(belief, packet(5, 7, CellState::kHasBlock, 0, 200)), Acceptance::kMalformed);
  const std::vector<std::uint8_t> bad_state{5, 6, 0, 0, 9, 200}, bad_reserved{5, 6, 3, 1, 9, 200}, short_frame{5, 6, 3};
  EXPECT_EQ(policy.receive(belief, bad_state), Acceptance::kMalformed);
  EXPECT_EQ(policy.receive(belief, bad_reserved), Acceptance::kMalformed);
  EXPECT_EQ(policy.receive(belief, short_frame), Acceptance::kMalformed);
}

TEST_F(AcceptRule, QuantizedStaleTestStopsTheRoundingRefresh) {
  CommParams p;
  const CommPolicy exact(p, kGrid);
  p.stale_quantized = true;
  const CommPolicy quantized(p, kGrid);
  const int c = kGrid.index(8, 8);
  belief.set(c, CellState::kEmpty, 0, 0.999);  // round(254.745) = 255
  EXPECT_EQ(quantized.accept(belief, packet(8, 8, CellState::kHasBlock, 2, 255)), Acceptance::kStale);
  EXPECT_EQ(exact.accept(belief, packet(8, 8, CellState::kHasBlock, 2, 255)), Acceptance::kIntegrated);
}

using Selection_ = Fixture;

TEST_F(Selection_, UtilityMaximisesTauOverNestDistance) {
  const CommPolicy policy(CommParams{}, kGrid);
  EXPECT_FALSE(policy.select(belief, rng).has_value());  // nothing believed
  const int near = kGrid.index(20, 30);  // centre (4.1, 6.1): 1.70294 m from the nest centre
  const int far = kGrid.index(110, 30);  // centre (22.1, 6.1): 19.70025 m
  EXPECT_NEAR(1.0 / policy.inv_nest_distance(near), 1.702939, 1e-6);
  EXPECT_NEAR(1.0 / policy.inv_nest_distance(far), 19.700254, 1e-6);
  belief.set(far, CellState::kHasBlock, 2, 1.0);  // 1 / 19.70 = 0.0508
  belief.set(near, CellState::kHasBlock, 1, 0.3);  // 0.3 / 1.703 = 0.176
  EXPECT_EQ(policy.select(belief, rng), near);
  belief.set(near, CellState::kHasBlock, 1, 0.05);  // 0.05 / 1.703 = 0.0294: the closer block loses
  EXPECT_EQ(policy.select(belief, rng), far);
  const Packet p = policy.describe(belief, far);
  EXPECT_EQ(p.x, 110);
  EXPECT_EQ(p.y, 30);
  EXPECT_EQ(p.state, CellState::kHasBlock);
  EXPECT_EQ(p.entity, 2);
  EXPECT_EQ(p.pheromone, 255);
}

TEST_F(Selection_, RandomIsUniformOverTheWholeGrid) {
  const world::GridGeometry small(2.0, 2.0, 0.2);  // 10 x 10 = 100 cells
  CommParams params;
  const CommPolicy policy(params, small, controller_named("rcs"));
  BeliefGrid b(small, decay, EmptyTau::kZero);
  constexpr int kDraws = 100000;
  std::vector<int> count(100, 0);
  for (int k = 0; k < kDraws; ++k) ++count[static_cast<std::size_t>(*policy.select(b, rng))];
  double chi2 = 0.0;
  for (int n : count) chi2 += (n - 1000.0) * (n - 1000.0) / 1000.0;
  // 99 degrees of freedom: mean 99, sd 14; 99 + 5 sd = 169.
  EXPECT_LT(chi2, 169.0);
  // An Unknown cell goes out as state 1, tau 0, entity 0.
  const Packet p = policy.describe(b, 37);
  EXPECT_EQ(p.state, CellState::kUnknown);
  EXPECT_EQ(p.pheromone, 0);
  EXPECT_EQ(p.x, 7);
  EXPECT_EQ(p.y, 3);
}

TEST_F(Selection_, FordycaArithmeticLeavesCellZeroZero) {
  CommParams params;
  const CommPolicy policy(params, kGrid, controller_named("fordyca"));
  // Nest (2.4, 6.0) -> (nx, ny) = (2, 6). Cell (5, 8): (3 ^ 2) + (2 ^ 2) = 1 + 0 = 1,
  // so its value is int(1 * 1 * tau): 1 only at tau = 1.
  belief.set(kGrid.index(5, 8), CellState::kHasBlock, 1, 1.0);
  belief.set(kGrid.index(105, 30), CellState::kHasBlock, 2, 1.0);
  EXPECT_EQ(policy.select(belief, rng), kGrid.index(5, 8));
  belief.decay();  // tau 0.999: value int(0.999) = 0 everywhere
  EXPECT_EQ(policy.select(belief, rng), kGrid.index(0, 0));
  // Cell (3, 5): (1 ^ 2) + (-1 ^ 2) = 3 + -3 = 0, where FORDYCA divides by zero: value 0.
  belief.set(kGrid.index(3, 5), CellState::kHasBlock, 3, 1.0);
  EXPECT_EQ(policy.select(belief, rng), kGrid.index(0, 0));
  // Receivers drop X = 0 or Y = 0, as FORDYCA's validate_messages does:
  // counted as filtered, not malformed (the packet is well formed).
  EXPECT_EQ(policy.accept(belief, packet(0, 0, CellState::kEmpty, 0, 255)), Acceptance::kFiltered);
  CommCounters counters;
  const net::Frame f = encode(packet(0, 0, CellState::kHasBlock, 4, 255));
  std::vector<net::Received> inbox{net::Received{}};
  inbox[0].bytes = f;
  CommParams listen;
  listen.beta_receive = 1.0;
  listen.beta_send = 0.0;
  const CommPolicy receiver(listen, kGrid, controller_named("fordyca"));
  (void)receiver.step(belief, inbox, rng, counters);
  EXPECT_EQ(counters.rejected_filter, 1u);
  EXPECT_EQ(counters.rejected_malformed, 0u);
}

TEST_F(Selection_, StepDrawsOnceForTheWholeBatchThenOnceToSend) {
  CommParams params;
  params.beta_receive = 0.5;
  params.beta_send = 0.5;
  const CommPolicy policy(params, kGrid);
  int integrated_batches = 0, discarded_batches = 0;
  for (int round = 0; round < 200; ++round) {
    std::vector<net::Received> inbox;
    for (int k = 0; k < 4; ++k) {
      net::Received r;
      r.bytes = encode(packet(40 + k, round % 50, CellState::kHasBlock, 1 + k + 4 * (round % 50), 200));
      inbox.push_back(r);
    }
    core::Rng probe = rng;  // the same stream position
    const double p_receive = probe.uniform01();
    const double p_send = probe.uniform01();
    CommCounters c;
    const auto frame = policy.step(belief, inbox, rng, c);
    if (p_receive < 0.5) {
      EXPECT_EQ(c.integrated + c.rejected_stale, 4u);
      EXPECT_EQ(c.discarded_receive, 0u);
      ++integrated_batches;
    } else {
      EXPECT_EQ(c.discarded_receive, 4u);
      EXPECT_EQ(c.integrated, 0u);
      ++discarded_batches;
    }
    EXPECT_EQ(frame.has_value(), p_send < 0.5 && !belief.has_block_cells().empty());
    // Exactly two draws were used: the streams agree again.
    EXPECT_EQ(rng.next_u64(), probe.next_u64());
  }
  EXPECT_GT(integrated_batches, 60);
  EXPECT_GT(discarded_batches, 60);
}

// step() gives a copy of the frame just judged, at the same belief
// generation, that frame's verdict without decoding it again: its verdicts, counters and the
// belief it leaves must be those of receiving every frame one by one. Inboxes
// mix runs of copies, copies split by other frames that change the belief,
// claims about one cell at rising tau, malformed and over-long frames, under
// both Empty-tau rules and both claim landings.
TEST(StepCopies, VerdictsEqualReceivingEachFrameInTurn) {
  core::Rng pick(7, "test.comm.copies");
  for (const EmptyTau et : {EmptyTau::kZero, EmptyTau::kObserved}) {
    for (const ClaimLanding landing : {ClaimLanding::kBelief, ClaimLanding::kStore}) {
      DecayTable decay(0.001, 1e-4);
      BeliefGrid fast(kGrid, decay, et), slow(kGrid, decay, et);
      CommParams params;
      params.beta_receive = 1.0;
      params.beta_send = 0.0;
      params.claims = landing;
      const CommPolicy policy(params, kGrid);
      std::uint64_t integrated = 0, stale = 0;
      for (int round = 0; round < 300; ++round) {
        std::vector<net::Received> inbox;
        for (int k = 0; k < 24; ++k) {
          net::Received r;
          const int kind = static_cast<int>(pick.below(10));
          if (kind == 0) {
            r.bytes = net::Frame{0x01, 0x02, 0x03};  // too short
          } else if (kind == 1) {
            r.bytes = net::Frame{1, 2, 3, 4, 5, 6, 7, 8, 9};  // longer than the cache's key
          } else if (kind < 5 && !inbox.empty()) {
            r.bytes = inbox[static_cast<std::size_t>(pick.below(inbox.size()))].bytes;
          } else {
            const int x = 10 + static_cast<int>(pick.below(4)), y = 10 + static_cast<int>(pick.below(3));
            const bool block = pick.uniform01() < 0.6;
            r.bytes = encode(packet(x, y, block ? CellState::kHasBlock : CellState::kEmpty,
                                    block ? 1 + static_cast<int>(pick.below(4)) : 0,
                                    1 + static_cast<int>(pick.below(255))));
          }
          inbox.push_back(r);
        }
        core::Rng rng_fast(static_cast<std::uint64_t>(round), "test.comm.copies.step"), rng_slow = rng_fast;
        CommCounters c;
        std::vector<Acceptance> verdicts;
        (void)policy.step(fast, inbox, rng_fast, c, &verdicts);
        (void)rng_slow.uniform01();
        ASSERT_EQ(verdicts.size(), inbox.size());
        for (std::size_t k = 0; k < inbox.size(); ++k) {
          ASSERT_EQ(verdicts[k], policy.receive(slow, inbox[k].bytes)) << "round " << round << ", frame " << k;
        }
        integrated += c.integrated;
        stale += c.rejected_stale;
        for (int y = 10; y <= 12; ++y) {
          for (int x = 10; x <= 13; ++x) {
            const int i = kGrid.index(x, y);
            ASSERT_EQ(fast.state(i), slow.state(i));
            ASSERT_EQ(fast.tau(i), slow.tau(i));
            ASSERT_EQ(fast.block(i), slow.block(i));
          }
        }
        ASSERT_EQ(fast.has_block_cells(), slow.has_block_cells());
        ASSERT_EQ(fast.stored_claims().size(), slow.stored_claims().size());
        fast.decay();
        slow.decay();
      }
      EXPECT_GT(integrated, 100u);
      EXPECT_GT(stale, 1000u);
    }
  }
}

TEST_F(Selection_, NothingToSendIsCounted) {
  CommParams params;
  params.beta_send = 1.0;
  const CommPolicy policy(params, kGrid);
  CommCounters c;
  EXPECT_FALSE(policy.step(belief, {}, rng, c).has_value());
  EXPECT_EQ(c.nothing_to_send, 1u);
}

}  // namespace
}  // namespace waggle::robots
