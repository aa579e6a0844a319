#include "world/arena.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "world/distribution.h"

namespace waggle::world {

Arena::Arena(const ArenaParams& params, std::uint64_t run_seed)
    : params_(params),
      grid_(params.width_m, params.height_m, params.cell_m),
      nest_x0_(params.nest_center_x_m - 0.5 * params.nest_width_m),
      nest_x1_(params.nest_center_x_m + 0.5 * params.nest_width_m),
      nest_y0_(params.nest_center_y_m - 0.5 * params.nest_height_m),
      nest_y1_(params.nest_center_y_m + 0.5 * params.nest_height_m),
      respawn_rng_(run_seed, "world.respawn") {
  if (params.blocks < 1 || params.blocks > kMaxBlocks) {
    throw std::invalid_argument("arena: blocks must be in 1..255 (block ids are one byte), got " +
                                std::to_string(params.blocks));
  }
  cells_.assign(static_cast<std::size_t>(grid_.cells()), 0);
  block_cell_.assign(static_cast<std::size_t>(params.blocks) + 1, -1);
  core::Rng placement(run_seed, "world.placement");
  build_candidates(placement);
  if (static_cast<int>(candidates_.size()) < params.blocks) {
    throw std::invalid_argument("arena: the block distribution has " + std::to_string(candidates_.size()) +
                                " candidate cells, fewer than the " + std::to_string(params.blocks) +
                                " blocks");
  }
  scratch_free_.reserve(candidates_.size());
  for (int id = 1; id <= params.blocks; ++id) place(static_cast<BlockId>(id), placement);
}

void Arena::build_candidates(core::Rng& rng) {
  const DistributionEntry* d = find_distribution(params_.distribution);
  if (d == nullptr) {
    throw std::invalid_argument("arena: unknown block distribution '" + params_.distribution +
                                "' (known: " + distribution_names() + ")");
  }
  d->candidates(*this, rng, candidates_);
}

void Arena::place(BlockId id, core::Rng& rng) {
  int cell = -1;
  // Rejection first: candidates are mostly free. Fall back to an exact draw
  // over the free candidates when the distribution is nearly full.
  for (int attempt = 0; attempt < 64; ++attempt) {
    const int c = candidates_[rng.below(candidates_.size())];
    if (cells_[static_cast<std::size_t>(c)] == 0) {
      cell = c;
      break;
    }
  }
  if (cell < 0) {
    scratch_free_.clear();
    for (int c : candidates_)
      if (cells_[static_cast<std::size_t>(c)] == 0) scratch_free_.push_back(c);
    cell = scratch_free_[rng.below(scratch_free_.size())];
  }
  cells_[static_cast<std::size_t>(cell)] = id;
  block_cell_[id] = cell;
  ++on_cells_;
}

BlockId Arena::take(int i) {
  const BlockId id = cells_[static_cast<std::size_t>(i)];
  if (id == 0) return 0;
  cells_[static_cast<std::size_t>(i)] = 0;
  block_cell_[id] = -1;
  --on_cells_;
  return id;
}

bool Arena::relocate(BlockId id, int i) {
  if (i < 0 || i >= grid_.cells() || cells_[static_cast<std::size_t>(i)] != 0) return false;
  if (id < 1 || id > params_.blocks || block_cell_[id] < 0) return false;
  cells_[static_cast<std::size_t>(block_cell_[id])] = 0;
  cells_[static_cast<std::size_t>(i)] = id;
  block_cell_[id] = i;
  return true;
}

void Arena::deliver(BlockId id) {
  ++delivered_;
  place(id, respawn_rng_);
}

}  // namespace waggle::world
