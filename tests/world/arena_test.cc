#include "world/arena.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>
#include <set>
#include <stdexcept>
#include <string>

#include "core/rng.h"
#include "world/distribution.h"

namespace waggle::world {
namespace {

int count_blocks_on_grid(const Arena& a) {
  int n = 0;
  for (int i = 0; i < a.grid().cells(); ++i) n += a.block_at_index(i) != 0;
  return n;
}

TEST(Arena, SingleSourceHas672CandidateCellsAnd75DistinctBlocks) {
  const Arena a(ArenaParams{}, 7);
  // x centres 20.1 .. 22.3 (12 columns), y centres 0.5 .. 11.5 (56 rows).
  EXPECT_EQ(a.candidates().size(), 12u * 56u);
  EXPECT_EQ(a.blocks_on_cells(), 75);
  EXPECT_EQ(count_blocks_on_grid(a), 75);
  std::set<int> cells;
  for (int id = 1; id <= 75; ++id) {
    const int c = a.block_cell(static_cast<BlockId>(id));
    ASSERT_GE(c, 0);
    EXPECT_EQ(a.block_at_index(c), id);
    const CellXY xy = a.grid().cell_of_index(c);
    EXPECT_GE(xy.x, 100);
    EXPECT_LE(xy.x, 111);
    EXPECT_GE(xy.y, 2);
    EXPECT_LE(xy.y, 57);
    cells.insert(c);
  }
  EXPECT_EQ(cells.size(), 75u);
}

// cells_in_region scans only around its rectangle and must give exactly the
// cells (and order) of a scan over every cell, for rectangles inside, across
// and beyond the arena, over the nest, on cell edges, empty or unbounded.
TEST(Arena, CellsInRegionEqualsAScanOverEveryCell) {
  ArenaParams p;
  p.width_m = 7.3;
  p.height_m = 4.1;
  p.cell_m = 0.1;
  p.nest_center_x_m = 1.0;
  p.nest_center_y_m = 2.0;
  p.nest_width_m = 1.0;
  p.nest_height_m = 2.0;
  p.source_x0_m = 5.0;
  p.source_x1_m = 6.0;
  p.source_y0_m = 0.5;
  p.source_y1_m = 3.5;
  p.blocks = 10;
  const Arena a(p, 1);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::array<double, 4>> boxes = {
      {0, 7.3, 0, 4.1}, {0.05, 0.15, 0.05, 0.15}, {0.1, 0.2, 0.1, 0.2}, {-5, 2, -1, 9}, {6.9, 99, 3.9, 1e300},
      {-inf, inf, -inf, inf}, {3, 3, 1, 2}, {3, 2, 1, 2}, {1e300, inf, 0, 1}, {-inf, -1e300, 0, 1},
      {0.5, 1.5, 1.0, 3.0}, {std::nan(""), 1, 0, 1}};
  core::Rng rng(3, "test.boxes");
  for (int k = 0; k < 300; ++k) {
    const double x0 = rng.uniform(-1.0, 8.0), y0 = rng.uniform(-1.0, 5.0);
    boxes.push_back({x0, x0 + rng.uniform(0.0, 4.0), y0, y0 + rng.uniform(0.0, 3.0)});
  }
  for (const auto& b : boxes) {
    std::vector<int> scan, fast;
    for (int i = 0; i < a.grid().cells(); ++i) {
      if (cell_in_region(a, i, b[0], b[1], b[2], b[3])) scan.push_back(i);
    }
    cells_in_region(a, b[0], b[1], b[2], b[3], fast);
    EXPECT_EQ(fast, scan) << b[0] << ' ' << b[1] << ' ' << b[2] << ' ' << b[3];
  }
}

TEST(Arena, RespawnKeepsTheCountAndTheId) {
  Arena a(ArenaParams{}, 3);
  std::set<int> candidates(a.candidates().begin(), a.candidates().end());
  for (int round = 0; round < 2000; ++round) {
    const BlockId id = static_cast<BlockId>(1 + round % 75);
    const int from = a.block_cell(id);
    ASSERT_EQ(a.take(from), id);
    EXPECT_EQ(a.block_cell(id), -1);
    EXPECT_EQ(a.blocks_on_cells(), 74);
    EXPECT_EQ(a.take(from), 0);  // nothing left there
    a.deliver(id);
    const int to = a.block_cell(id);
    ASSERT_GE(to, 0);
    EXPECT_EQ(a.block_at_index(to), id);
    EXPECT_TRUE(candidates.count(to));
    EXPECT_EQ(a.blocks_on_cells(), 75);
  }
  EXPECT_EQ(a.delivered(), 2000u);
  EXPECT_EQ(count_blocks_on_grid(a), 75);
}

TEST(Arena, SameSeedSamePlacementOtherSeedOther) {
  const Arena a(ArenaParams{}, 11), b(ArenaParams{}, 11), c(ArenaParams{}, 12);
  int same = 0, differ = 0;
  for (int id = 1; id <= 75; ++id) {
    same += a.block_cell(static_cast<BlockId>(id)) == b.block_cell(static_cast<BlockId>(id));
    differ += a.block_cell(static_cast<BlockId>(id)) != c.block_cell(static_cast<BlockId>(id));
  }
  EXPECT_EQ(same, 75);
  EXPECT_GT(differ, 60);
}

TEST(Arena, OtherDistributions) {
  ArenaParams p;
  p.distribution = "uniform";
  const Arena u(p, 1);
  EXPECT_EQ(u.candidates().size(), 7200u - 12u * 48u);  // nest: 12 x 48 cells
  for (int c : u.candidates()) {
    const CellXY xy = u.grid().cell_of_index(c);
    EXPECT_FALSE(u.in_nest(u.grid().center_x_m(xy.x), u.grid().center_y_m(xy.y)));
  }
  p.distribution = "two_sources";
  const Arena t(p, 1);
  // 12 columns x (22 lower + 22 upper rows): y centres 0.5..4.7 and 7.3..11.5.
  EXPECT_EQ(t.candidates().size(), 12u * 44u);
  EXPECT_EQ(t.blocks_on_cells(), 75);
  p.distribution = "powerlaw";
  const Arena w(p, 1);
  EXPECT_GE(w.candidates().size(), 150u);
  EXPECT_EQ(w.blocks_on_cells(), 75);
  for (int id = 1; id <= 75; ++id) {
    const int c = w.block_cell(static_cast<BlockId>(id));
    EXPECT_TRUE(std::binary_search(w.candidates().begin(), w.candidates().end(), c));
  }
}

// Every registered distribution builds an arena whose candidates are
// ascending, outside the nest and hold every block; an unknown name is
// refused with the registered ones.
TEST(DistributionRegistry, EveryEntryBuildsAnArena) {
  std::set<std::string> names;
  for (const DistributionEntry* e : distribution_registry()) {
    const std::string name(e->name);
    SCOPED_TRACE(name);
    EXPECT_TRUE(names.insert(name).second) << "registered twice";
    EXPECT_FALSE(e->synopsis.empty());
    EXPECT_EQ(find_distribution(name), e);
    ArenaParams p;
    p.distribution = name;
    const Arena a(p, 3);
    EXPECT_TRUE(std::is_sorted(a.candidates().begin(), a.candidates().end()));
    EXPECT_EQ(std::adjacent_find(a.candidates().begin(), a.candidates().end()), a.candidates().end());
    EXPECT_GE(a.candidates().size(), 75u);
    EXPECT_EQ(a.blocks_on_cells(), 75);
    for (int c : a.candidates()) {
      const CellXY xy = a.grid().cell_of_index(c);
      EXPECT_FALSE(a.in_nest(a.grid().center_x_m(xy.x), a.grid().center_y_m(xy.y)));
    }
  }
  EXPECT_EQ(distribution_names(), "single_source, uniform, two_sources, powerlaw");
  ArenaParams p;
  p.distribution = "ring";
  try {
    const Arena a(p, 1);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'ring'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(distribution_names()), std::string::npos) << e.what();
  }
}

TEST(Arena, RefusesBadBlockCounts) {
  ArenaParams p;
  p.blocks = 0;
  EXPECT_THROW(Arena(p, 1), std::invalid_argument);
  p.blocks = 256;
  EXPECT_THROW(Arena(p, 1), std::invalid_argument);
  p.blocks = 255;
  p.source_y1_m = 2.0;  // 12 x 8 = 96 candidate cells < 255
  EXPECT_THROW(Arena(p, 1), std::invalid_argument);
}

TEST(Arena, NestRectangle) {
  const Arena a(ArenaParams{}, 1);
  EXPECT_TRUE(a.in_nest(2.4, 6.0));
  EXPECT_TRUE(a.in_nest(1.21, 1.21));
  EXPECT_FALSE(a.in_nest(3.6, 6.0));
  EXPECT_FALSE(a.in_nest(2.4, 10.81));
}

TEST(Arena, RelocateForHandBuiltScenes) {
  Arena a(ArenaParams{}, 1);
  const int target = a.grid().index(50, 30);
  EXPECT_TRUE(a.relocate(5, target));
  EXPECT_EQ(a.block_at(50, 30), 5);
  EXPECT_EQ(a.block_cell(5), target);
  EXPECT_FALSE(a.relocate(6, target));  // taken
  EXPECT_EQ(a.blocks_on_cells(), 75);
}

}  // namespace
}  // namespace waggle::world
