#pragma once
// Arena: the truth of the foraging world. The cell grid, the nest, the block
// distribution (where blocks may lie), and where every block is.
//
// Blocks have ids 1..N (N <= 255; 0 means "no block"); a cell holds at most one.
// A block is either on a cell or carried (taken by a robot). When a carried
// block is dropped in the nest it respawns at once, with the same id, on a
// uniformly random free candidate cell of the distribution, so the number of
// blocks (on cells plus carried) never changes.
//
// Candidate cells: those of the block distribution named by
// params.distribution, an entry of the registry (world/distribution.h;
// single_source, uniform, two_sources, powerlaw: src/world/distributions/).
// Placement uses the stream "world.placement", respawn "world.respawn".
//
// Not thread-safe; one Arena per run.

#include <cstdint>
#include <string>
#include <vector>

#include "core/param_check.h"
#include "core/rng.h"
#include "world/grid.h"

namespace waggle::world {

struct ArenaParams {
  double width_m = 24.0;
  double height_m = 12.0;
  double cell_m = 0.2;
  double nest_center_x_m = 2.4;
  double nest_center_y_m = 6.0;
  double nest_width_m = 2.4;
  double nest_height_m = 9.6;
  // A name in the distribution registry (world/distribution.h).
  std::string distribution = "single_source";
  // The source rectangle (single_source, two_sources): cells whose centres
  // lie in [x0, x1) x [y0, y1).
  double source_x0_m = 20.0;
  double source_x1_m = 22.4;
  double source_y0_m = 0.4;
  double source_y1_m = 11.6;
  int blocks = 75;  // 1..255 (block ids are one byte)
  // powerlaw: number of clusters and exponent of their size law.
  int powerlaw_clusters = 8;
  double powerlaw_exponent = 2.0;

  // The first field out of range, named as the scenario's [arena] section
  // names it ("width", "nest", "source", ...), or nothing. The Arena's
  // constructor refuses what this refuses (std::invalid_argument).
  core::ParamCheck validate() const;
  bool operator==(const ArenaParams&) const = default;
};

using BlockId = std::uint8_t;
inline constexpr int kMaxBlocks = 255;
// The ranges validate() holds the power-law keys to (the key table reads them).
inline constexpr int kMaxPowerlawClusters = 255;
inline constexpr double kMaxPowerlawExponent = 100;

class Arena {
 public:
  // Throws std::invalid_argument for a bad grid (see GridGeometry), a block
  // count outside 1..255, an unknown distribution, or fewer candidate cells
  // than blocks.
  Arena(const ArenaParams& params, std::uint64_t run_seed);

  const GridGeometry& grid() const { return grid_; }
  const ArenaParams& params() const { return params_; }

  // The block on cell index `i` (0 = none).
  BlockId block_at_index(int i) const { return cells_[static_cast<std::size_t>(i)]; }
  BlockId block_at(int cx, int cy) const { return cells_[static_cast<std::size_t>(grid_.index(cx, cy))]; }
  // Cell index of block `id`, or -1 while it is carried. REQUIRES: 1 <= id <= blocks().
  int block_cell(BlockId id) const { return block_cell_[id]; }

  int blocks() const { return params_.blocks; }
  int blocks_on_cells() const { return on_cells_; }
  std::uint64_t delivered() const { return delivered_; }

  bool in_nest(double x_m, double y_m) const {
    return x_m >= nest_x0_ && x_m < nest_x1_ && y_m >= nest_y0_ && y_m < nest_y1_;
  }
  double nest_x_m() const { return params_.nest_center_x_m; }
  double nest_y_m() const { return params_.nest_center_y_m; }

  // Removes the block on cell index `i` and returns its id (0 if there was none).
  BlockId take(int i);
  // Drops carried block `id` in the nest: counts a delivery and respawns it on
  // a random free candidate cell. REQUIRES: `id` is carried.
  void deliver(BlockId id);

  // Moves block `id` (on a cell) to the free cell index `i`, for hand-built
  // scenes. Returns false, changing nothing, if `i` is taken or outside the grid.
  bool relocate(BlockId id, int i);

  // The candidate cells of the distribution (indices), for tests and outputs.
  const std::vector<int>& candidates() const { return candidates_; }

 private:
  void build_candidates(core::Rng& rng);
  void place(BlockId id, core::Rng& rng);

  ArenaParams params_;
  GridGeometry grid_;
  double nest_x0_, nest_x1_, nest_y0_, nest_y1_;
  std::vector<BlockId> cells_;
  std::vector<int> block_cell_;  // by id; -1 when carried
  std::vector<int> candidates_;
  std::vector<int> scratch_free_;
  core::Rng respawn_rng_;
  int on_cells_ = 0;
  std::uint64_t delivered_ = 0;
};

}  // namespace waggle::world
