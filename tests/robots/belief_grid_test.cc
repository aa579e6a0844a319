#include "robots/belief_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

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

}  // namespace
}  // namespace waggle::robots
