#include "robots/belief_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <cstdint>
#include <vector>

#include "core/rng.h"

namespace waggle::robots {
namespace {

const world::GridGeometry kGrid(24.0, 12.0, 0.2);

TEST(DecayTable, EqualsRepeatedMultiplication) {
  // Over the whole horizon in which a tau <= 1 can still be read (after it, the
  // cell is forgotten); beyond the table, factor() continues by pow().
  const DecayTable t(0.001, 1e-4);
  double v = 1.0;
  for (int k = 0; k <= t.forget_age(1.0); ++k) {
    ASSERT_EQ(t.factor(k), v) << "step " << k;  // bit-equal inside the table
    v *= 0.999;
  }
}

TEST(BeliefGrid, LazyDecayEqualsPerTickDecay) {
  const DecayTable t(0.001, 1e-4);
  BeliefGrid b(kGrid, t, EmptyTau::kZero);
  const int i = kGrid.index(10, 10), j = kGrid.index(11, 10);
  b.observe_block(i, 4);
  b.set(j, CellState::kHasBlock, 5, 0.73);
  double vi = 1.0, vj = 0.73;
  for (int k = 0; k < 8800; ++k) {  // tau0 = 0.73 is forgotten at step 8892
    ASSERT_EQ(b.tau(i), vi);  // tau0 = 1: exact
    // Otherwise tau0 * prod vs ((tau0 * f) * f)...: a few ulps apart. pow()
    // would differ by more over thousands of steps; the table keeps it tight.
    ASSERT_NEAR(b.tau(j), vj, 1e-13 * vj + 1e-300);
    b.decay();
    vi *= 0.999;
    vj *= 0.999;
  }
  EXPECT_NEAR(b.tau(i), std::pow(0.999, 8800), 1e-12);
}

TEST(BeliefGrid, ForgetsBelow1e4AtTheHandComputedStep) {
  // Smallest k with 0.999^k < 1e-4: k = ceil(ln 1e-4 / ln 0.999) = 9206.
  const DecayTable t(0.001, 1e-4);
  EXPECT_EQ(t.forget_age(1.0), 9206);
  EXPECT_GE(t.factor(9205), 1e-4);
  EXPECT_LT(t.factor(9206), 1e-4);
  BeliefGrid b(kGrid, t, EmptyTau::kZero);
  const int i = kGrid.index(3, 4);
  b.observe_block(i, 9);
  for (int k = 0; k < 9205; ++k) b.decay();
  EXPECT_EQ(b.state(i), CellState::kHasBlock);
  EXPECT_EQ(b.block(i), 9);
  EXPECT_EQ(b.has_block_cells().size(), 1u);
  b.decay();
  EXPECT_EQ(b.state(i), CellState::kUnknown);
  EXPECT_EQ(b.tau(i), 0.0);
  EXPECT_EQ(b.block(i), 0);
  EXPECT_TRUE(b.has_block_cells().empty());
  // tau0 = 0.5: 0.5 * 0.999^k < 1e-4 first at k = 8513.
  EXPECT_EQ(t.forget_age(0.5), 8513);
}

TEST(BeliefGrid, EmptyWithTauZeroIsNeverForgottenButObservedEmptyIs) {
  const DecayTable t(0.001, 1e-4);
  BeliefGrid zero(kGrid, t, EmptyTau::kZero), observed(kGrid, t, EmptyTau::kObserved);
  zero.observe_empty(7);
  observed.observe_empty(7);
  EXPECT_EQ(zero.tau(7), 0.0);
  EXPECT_EQ(observed.tau(7), 1.0);
  for (int k = 0; k < 10000; ++k) {
    zero.decay();
    observed.decay();
  }
  EXPECT_EQ(zero.state(7), CellState::kEmpty);
  EXPECT_EQ(observed.state(7), CellState::kUnknown);
}

TEST(BeliefGrid, ABlockIsBelievedOnOneCellOnly) {
  const DecayTable t(0.001, 1e-4);
  BeliefGrid b(kGrid, t, EmptyTau::kZero);
  b.observe_block(100, 7);
  b.observe_block(200, 8);
  b.set(300, CellState::kHasBlock, 7, 0.5);  // block 7 seen elsewhere
  EXPECT_EQ(b.state(100), CellState::kEmpty);
  EXPECT_EQ(b.block(300), 7);
  EXPECT_EQ(b.has_block_cells().size(), 2u);
  b.observe_empty(300);
  b.observe_empty(200);
  EXPECT_TRUE(b.has_block_cells().empty());
}

TEST(DecayTable, ForgetBelowZeroNeverForgetsAndTerminates) {
  // forget_below = 0 once sent forget_age into an endless loop (log(0), an
  // infinite step count cast to int64).
  const DecayTable d(0.001, 0.0);
  EXPECT_EQ(d.forget_age(1.0), DecayTable::kNever);
  EXPECT_EQ(d.forget_age(0.5), DecayTable::kNever);
  // A rho so small that 1 - rho rounds to 1: no decay, nothing forgotten.
  const DecayTable tiny(1e-300, 1e-4);
  EXPECT_EQ(tiny.forget_age(1.0), DecayTable::kNever);
}

// Tiles are made only where cells are written: a robot that knows a 5 x 5
// patch of the largest grid holds a few tiles, not the arena.
TEST(BeliefGrid, MemoryGrowsWithWhatIsKnownNotWithTheArena) {
  const world::GridGeometry big(51.2, 51.2, 0.2);  // 256 x 256 cells, the largest grid
  const DecayTable t(0.001, 1e-4);
  BeliefGrid b(big, t, EmptyTau::kObserved);
  EXPECT_EQ(b.tiles_made(), 0u);
  const std::size_t fresh = b.bytes_held();
  EXPECT_LT(fresh, 8u * 1024);  // the tile table: 4 bytes per 8 x 8 tile
  for (int y = 98; y <= 102; ++y) {
    for (int x = 98; x <= 102; ++x) b.observe_empty(big.index(x, y));
  }
  b.observe_block(big.index(100, 100), 5);
  EXPECT_LE(b.tiles_made(), 4u);
  EXPECT_LT(b.bytes_held(), BeliefGrid::memory_bytes(big.cells()) / 100);
  EXPECT_EQ(b.state(big.index(100, 100)), CellState::kHasBlock);
  EXPECT_EQ(b.state(big.index(0, 0)), CellState::kUnknown);
  EXPECT_EQ(b.state(big.index(255, 255)), CellState::kUnknown);
  EXPECT_EQ(b.tau(big.index(255, 0)), 0.0);
  // Clearing a cell of a tile never made makes no tile.
  b.set(big.index(200, 200), CellState::kUnknown, 0, 0.0);
  EXPECT_LE(b.tiles_made(), 4u);
}

// Every cell keeps its own belief: random writes over a grid whose sides are
// not multiples of the tile (123 x 61 cells) read back as a plain map has them.
TEST(BeliefGrid, EveryCellHasItsOwnSlotOnAnyGridSize) {
  for (const world::GridGeometry& g : {world::GridGeometry(24.6, 12.2, 0.2), world::GridGeometry(51.2, 51.2, 0.2),
                                       world::GridGeometry(0.2, 0.2, 0.2)}) {
    const DecayTable t(0.001, 1e-4);
    BeliefGrid b(g, t, EmptyTau::kObserved);
    std::vector<CellState> want(static_cast<std::size_t>(g.cells()), CellState::kUnknown);
    std::vector<double> want_tau(want.size(), 0.0);
    std::uint64_t x = 88172645463325252ull;  // xorshift: a fixed, dependency-free sequence
    for (int k = 0; k < 4 * g.cells(); ++k) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      const int i = static_cast<int>(x % static_cast<std::uint64_t>(g.cells()));
      const auto u = static_cast<std::size_t>(i);
      const double tau = 0.25 + 0.5 * static_cast<double>((x >> 20) % 1000) / 1000.0;
      switch ((x >> 40) % 3) {
        case 0: b.set(i, CellState::kEmpty, 0, tau); want[u] = CellState::kEmpty; want_tau[u] = tau; break;
        case 1: b.set(i, CellState::kHasBlock, 0, tau); want[u] = CellState::kHasBlock; want_tau[u] = tau; break;
        default: b.set(i, CellState::kUnknown, 0, 0.0); want[u] = CellState::kUnknown; want_tau[u] = 0.0; break;
      }
    }
    std::size_t blocks = 0;
    for (int i = 0; i < g.cells(); ++i) {
      const auto u = static_cast<std::size_t>(i);
      ASSERT_EQ(b.state(i), want[u]) << "cell " << i << " of " << g.width() << " x " << g.height();
      ASSERT_EQ(b.tau(i), want_tau[u]) << "cell " << i;
      blocks += want[u] == CellState::kHasBlock;
    }
    EXPECT_EQ(b.has_block_cells().size(), blocks);
  }
}

// The reference for the differential test below: the same beliefs kept the
// plain way, one slot per cell of the arena (the dense storage the sparse
// tiles replaced), with the rules of belief_grid.h written out directly.
class DenseBeliefs {
 public:
  DenseBeliefs(int cells, const DecayTable& decay, EmptyTau empty_tau)
      : decay_(decay), empty_tau_(empty_tau), slot_(static_cast<std::size_t>(cells)), where_(256, -1) {}
  void decay() { ++now_; }
  CellState state(int i) const {
    const Slot& c = slot_[static_cast<std::size_t>(i)];
    if (c.state == CellState::kUnknown) return CellState::kUnknown;
    if (!(c.tau0 > 0.0)) return c.state;  // tau 0: never forgotten
    return c.forget_at <= now_ ? CellState::kUnknown : c.state;
  }
  double tau(int i) const {
    const Slot& c = slot_[static_cast<std::size_t>(i)];
    if (state(i) == CellState::kUnknown || !(c.tau0 > 0.0)) return 0.0;
    return c.tau0 * decay_.factor(now_ - c.t0);
  }
  std::uint8_t block(int i) const {
    return state(i) == CellState::kHasBlock ? slot_[static_cast<std::size_t>(i)].id : 0;
  }
  void observe_empty(int i) {
    const Slot& c = slot_[static_cast<std::size_t>(i)];
    if (empty_tau_ == EmptyTau::kZero && c.state == CellState::kEmpty && !(c.tau0 > 0.0)) return;
    set(i, CellState::kEmpty, 0, empty_tau_ == EmptyTau::kObserved ? 1.0 : 0.0);
  }
  void set(int i, CellState s, std::uint8_t id, double tau) {
    if (s == CellState::kHasBlock && id != 0 && where_[id] >= 0 && where_[id] != i) {
      write(where_[id], CellState::kEmpty, 0, empty_tau_ == EmptyTau::kObserved ? tau : 0.0);
    }
    write(i, s, id, tau);
  }
  // Reading the HasBlock cells first clears the forgotten ones (their block
  // ids are then believed nowhere), as belief_grid.h says.
  void prune() {
    for (std::size_t id = 1; id < where_.size(); ++id) {
      const int i = where_[id];
      if (i >= 0 && slot_[static_cast<std::size_t>(i)].state == CellState::kHasBlock &&
          state(i) == CellState::kUnknown) {
        write(i, CellState::kUnknown, 0, 0.0);
      }
    }
  }
  // Every cell reading HasBlock, in cell order.
  std::vector<int> has_block_cells() {
    prune();
    std::vector<int> out;
    for (std::size_t i = 0; i < slot_.size(); ++i) {
      if (state(static_cast<int>(i)) == CellState::kHasBlock) out.push_back(static_cast<int>(i));
    }
    return out;
  }

  // The same, from the cell each block id is believed on (every HasBlock
  // cell of a workload whose blocks have ids 1..255): O(ids).
  std::vector<int> has_block_cells_by_id() {
    prune();
    std::vector<int> out;
    for (std::size_t id = 1; id < where_.size(); ++id) {
      if (where_[id] >= 0 && state(where_[id]) == CellState::kHasBlock) out.push_back(where_[id]);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  struct Slot {
    CellState state = CellState::kUnknown;
    std::uint8_t id = 0;
    double tau0 = 0.0;
    std::int64_t t0 = 0;
    std::int64_t forget_at = 0;
  };
  void write(int i, CellState s, std::uint8_t id, double tau) {
    Slot& c = slot_[static_cast<std::size_t>(i)];
    if (c.state == CellState::kHasBlock && where_[c.id] == i) where_[c.id] = -1;
    if (s == CellState::kUnknown) {
      c = Slot{};
      return;
    }
    c.state = s;
    c.id = s == CellState::kHasBlock ? id : 0;
    c.tau0 = tau;
    c.t0 = now_;
    const std::int64_t age = decay_.forget_age(tau);
    c.forget_at = age == DecayTable::kNever || now_ + age >= std::numeric_limits<std::int32_t>::max()
                      ? std::numeric_limits<std::int32_t>::max()
                      : now_ + age;
    if (s == CellState::kHasBlock) where_[id] = i;
  }
  const DecayTable& decay_;
  EmptyTau empty_tau_;
  std::int64_t now_ = 0;
  std::vector<Slot> slot_;
  std::vector<int> where_;  // cell believed to hold each block id, -1 if none
};

// Sparse tiles against dense slots over a long random workload shaped like a
// run (a robot walking and seeing a 5 x 5 window, relayed claims anywhere,
// blocks moving, decay and forgetting within the run, the HasBlock cells
// read every step as target choice does): every state, tau and block read
// agrees, and so does the set of HasBlock cells, on grids whose sides are and
// are not multiples of the tile, under both Empty-tau rules.
TEST(BeliefGrid, SparseEqualsDenseOverALongRandomWorkload) {
  for (const world::GridGeometry& g : {world::GridGeometry(24.0, 12.0, 0.2), world::GridGeometry(2.6, 1.4, 0.2),
                                       world::GridGeometry(51.2, 51.2, 0.2)}) {
    for (const EmptyTau rule : {EmptyTau::kZero, EmptyTau::kObserved}) {
      SCOPED_TRACE(std::to_string(g.width()) + " x " + std::to_string(g.height()) +
                   (rule == EmptyTau::kZero ? " zero" : " observed"));
      const DecayTable t(0.05, 1e-4);  // forgets tau 1 after 180 steps: often within the workload
      BeliefGrid sparse(g, t, rule);
      DenseBeliefs dense(g.cells(), t, rule);
      std::uint64_t x = 0x9e3779b97f4a7c15ull;
      auto next = [&x] {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        return x;
      };
      int rx = g.width() / 2, ry = g.height() / 2;  // the walking robot's cell
      for (int step = 0; step < 20000; ++step) {
        sparse.decay();
        dense.decay();
        rx = std::clamp(rx + static_cast<int>(next() % 3) - 1, 0, g.width() - 1);
        ry = std::clamp(ry + static_cast<int>(next() % 3) - 1, 0, g.height() - 1);
        for (int cy = std::max(0, ry - 2); cy <= std::min(g.height() - 1, ry + 2); ++cy) {
          for (int cx = std::max(0, rx - 2); cx <= std::min(g.width() - 1, rx + 2); ++cx) {
            const int i = g.index(cx, cy);
            if (next() % 50 == 0) {
              const auto id = static_cast<std::uint8_t>(1 + next() % 200);
              sparse.observe_block(i, id);
              dense.set(i, CellState::kHasBlock, id, 1.0);
            } else {
              sparse.observe_empty(i);
              dense.observe_empty(i);
            }
          }
        }
        // A few relayed claims anywhere: any state, a decayed tau or 0.
        for (int k = static_cast<int>(next() % 3); k > 0; --k) {
          const int i = static_cast<int>(next() % static_cast<std::uint64_t>(g.cells()));
          const auto s = static_cast<CellState>(next() % 3);
          const auto id = static_cast<std::uint8_t>(s == CellState::kHasBlock ? 1 + next() % 200 : 0);
          const double tau = next() % 4 == 0 ? 0.0 : static_cast<double>(next() % 1000) / 999.0;
          sparse.set(i, s, id, s == CellState::kUnknown ? 0.0 : tau);
          dense.set(i, s, id, s == CellState::kUnknown ? 0.0 : tau);
        }
        for (int k = 0; k < 8; ++k) {
          const int i = static_cast<int>(next() % static_cast<std::uint64_t>(g.cells()));
          ASSERT_EQ(sparse.state(i), dense.state(i)) << "step " << step << " cell " << i;
          ASSERT_EQ(sparse.tau(i), dense.tau(i)) << "step " << step << " cell " << i;
          ASSERT_EQ(sparse.block(i), dense.block(i)) << "step " << step << " cell " << i;
        }
        std::vector<int> cells = sparse.has_block_cells();
        std::sort(cells.begin(), cells.end());
        ASSERT_EQ(cells, dense.has_block_cells_by_id()) << "step " << step;
        if (step % 500 == 0 || step == 19999) {
          ASSERT_EQ(cells, dense.has_block_cells()) << "step " << step;
          for (int i = 0; i < g.cells(); ++i) {
            ASSERT_EQ(sparse.state(i), dense.state(i)) << "step " << step << " cell " << i;
            ASSERT_EQ(sparse.tau(i), dense.tau(i)) << "step " << step << " cell " << i;
          }
        }
      }
    }
  }
}

// observe_block(), observe_empty() and observe_at() refresh a cell seen as
// it is believed in place; the grid they leave must be the one set() leaves, the order of
// the HasBlock index included (random cell selection draws from it). Random
// sightings, moves of blocks, claims and forgetting over a small patch.
TEST(BeliefGrid, ObservingInPlaceEqualsSet) {
  core::Rng pick(3, "test.belief.observe");
  for (const EmptyTau et : {EmptyTau::kZero, EmptyTau::kObserved}) {
    const DecayTable t(0.05, 1e-4);  // forgets within 180 steps
    BeliefGrid fast(kGrid, t, et), slow(kGrid, t, et), at(kGrid, t, et);
    for (int step = 0; step < 3000; ++step) {
      for (int k = 0; k < 12; ++k) {
        const int cx = 20 + static_cast<int>(pick.below(10)), cy = 20 + static_cast<int>(pick.below(6));
        const int i = kGrid.index(cx, cy);
        const auto what = pick.below(10);
        if (what < 5) {
          const auto id = static_cast<std::uint8_t>(1 + pick.below(6));
          fast.observe_block(i, id);
          ASSERT_EQ(at.observe_at(static_cast<unsigned>(cx), static_cast<unsigned>(cy), i, id), slow.state(i));
          slow.set(i, CellState::kHasBlock, id, 1.0);
        } else if (what < 9) {
          fast.observe_empty(i);
          ASSERT_EQ(at.observe_at(static_cast<unsigned>(cx), static_cast<unsigned>(cy), i, 0), slow.state(i));
          const bool zero_empty = et == EmptyTau::kZero && slow.state(i) == CellState::kEmpty && slow.tau(i) == 0.0;
          if (!zero_empty) slow.set(i, CellState::kEmpty, 0, et == EmptyTau::kObserved ? 1.0 : 0.0);
        } else {
          const auto id = static_cast<std::uint8_t>(1 + pick.below(6));
          const double tau = 0.2 + 0.5 * pick.uniform01();
          fast.set_claimed(i, CellState::kHasBlock, id, tau);
          slow.set_claimed(i, CellState::kHasBlock, id, tau);
          at.set_claimed(i, CellState::kHasBlock, id, tau);
        }
      }
      for (int y = 20; y < 26; ++y) {
        for (int x = 20; x < 30; ++x) {
          const int i = kGrid.index(x, y);
          ASSERT_EQ(fast.state(i), slow.state(i)) << "step " << step;
          ASSERT_EQ(fast.tau(i), slow.tau(i)) << "step " << step;
          ASSERT_EQ(fast.block(i), slow.block(i)) << "step " << step;
          ASSERT_EQ(fast.claimed(i), slow.claimed(i)) << "step " << step;
          ASSERT_EQ(at.state(i), slow.state(i)) << "step " << step;
          ASSERT_EQ(at.tau(i), slow.tau(i)) << "step " << step;
          ASSERT_EQ(at.block(i), slow.block(i)) << "step " << step;
          ASSERT_EQ(at.claimed(i), slow.claimed(i)) << "step " << step;
        }
      }
      ASSERT_EQ(fast.has_block_cells(), slow.has_block_cells()) << "step " << step;
      ASSERT_EQ(at.has_block_cells(), slow.has_block_cells()) << "step " << step;
      if (step % 3 == 0) {
        fast.decay();
        slow.decay();
        at.decay();
      }
    }
  }
}

}  // namespace
}  // namespace waggle::robots
