#include "world/arena.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "world/distribution.h"

namespace waggle::world {

core::ParamCheck ArenaParams::validate() const {
  using core::param_error;
  using core::param_text;
  for (const auto& [field, v] : {std::pair{"width", width_m}, {"height", height_m}, {"cell", cell_m}}) {
    if (auto e = core::check_positive(field, v)) return e;
  }
  const double cols = std::ceil(width_m / cell_m - 1e-9);
  const double rows = std::ceil(height_m / cell_m - 1e-9);
  if (cols > 256 || rows > 256) {
    return param_error("cell", "grid of " + param_text(cols) + " x " + param_text(rows) +
                                   " cells exceeds 256 cells a side (packet coordinates are one byte each)");
  }
  if (auto e = core::check_positive("nest_width", nest_width_m)) return e;
  if (auto e = core::check_positive("nest_height", nest_height_m)) return e;
  if (nest_center_x_m - nest_width_m / 2 < 0 || nest_center_x_m + nest_width_m / 2 > width_m ||
      nest_center_y_m - nest_height_m / 2 < 0 || nest_center_y_m + nest_height_m / 2 > height_m) {
    return param_error("nest", "the nest rectangle must lie inside the arena");
  }
  const DistributionEntry* d = find_distribution(distribution);
  if (d == nullptr) return param_error("distribution", "'" + distribution + "' is not one of: " + distribution_names());
  if (d->uses_source) {
    if (!(source_x0_m < source_x1_m) || !(source_y0_m < source_y1_m)) {
      return param_error("source", "source rectangle is empty (need x0 < x1 and y0 < y1)");
    }
    if (source_x0_m < 0 || source_x1_m > width_m || source_y0_m < 0 || source_y1_m > height_m) {
      return param_error("source", "source rectangle must lie inside the arena");
    }
  }
  if (blocks < 1 || blocks > kMaxBlocks) {
    return param_error("blocks", "must be in 1..255 (block ids are one byte), got " + param_text(blocks));
  }
  if (powerlaw_clusters < 1 || powerlaw_clusters > kMaxPowerlawClusters) {
    return param_error("powerlaw_clusters", "must be in 1.." + param_text(kMaxPowerlawClusters) + ", got " +
                                                param_text(powerlaw_clusters));
  }
  if (auto e = core::check_positive("powerlaw_exponent", powerlaw_exponent)) return e;
  return core::check_at_most("powerlaw_exponent", powerlaw_exponent, kMaxPowerlawExponent);
}

namespace {

const ArenaParams& checked(const ArenaParams& p) {
  if (const core::ParamCheck e = p.validate()) throw std::invalid_argument("arena." + e->field + ": " + e->message);
  return p;
}

}  // namespace

Arena::Arena(const ArenaParams& params, std::uint64_t run_seed)
    : params_(checked(params)),
      grid_(params.width_m, params.height_m, params.cell_m),
      nest_x0_(params.nest_center_x_m - 0.5 * params.nest_width_m),
      nest_x1_(params.nest_center_x_m + 0.5 * params.nest_width_m),
      nest_y0_(params.nest_center_y_m - 0.5 * params.nest_height_m),
      nest_y1_(params.nest_center_y_m + 0.5 * params.nest_height_m),
      respawn_rng_(run_seed, "world.respawn") {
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
  const DistributionEntry* d = find_distribution(params_.distribution);  // validate() found it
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
