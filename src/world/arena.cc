#include "world/arena.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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
  const auto in_rect = [&](int i, double x0, double x1, double y0, double y1) {
    const CellXY c = grid_.cell_of_index(i);
    const double x = grid_.center_x_m(c.x), y = grid_.center_y_m(c.y);
    return x >= x0 && x < x1 && y >= y0 && y < y1 && !in_nest(x, y);
  };
  const int n = grid_.cells();
  const ArenaParams& p = params_;
  switch (p.distribution) {
    case Distribution::kSingleSource:
      for (int i = 0; i < n; ++i)
        if (in_rect(i, p.source_x0_m, p.source_x1_m, p.source_y0_m, p.source_y1_m)) candidates_.push_back(i);
      break;
    case Distribution::kUniform:
      for (int i = 0; i < n; ++i)
        if (in_rect(i, 0.0, grid_.width_m(), 0.0, grid_.height_m())) candidates_.push_back(i);
      break;
    case Distribution::kTwoSources: {
      const double span = p.source_y1_m - p.source_y0_m;
      for (int i = 0; i < n; ++i) {
        if (in_rect(i, p.source_x0_m, p.source_x1_m, p.source_y0_m, p.source_y0_m + 0.4 * span) ||
            in_rect(i, p.source_x0_m, p.source_x1_m, p.source_y1_m - 0.4 * span, p.source_y1_m))
          candidates_.push_back(i);
      }
      break;
    }
    case Distribution::kPowerLaw: {
      if (p.powerlaw_clusters < 1) throw std::invalid_argument("arena: powerlaw_clusters must be >= 1");
      std::vector<double> w(static_cast<std::size_t>(p.powerlaw_clusters));
      double total = 0.0;
      for (std::size_t k = 0; k < w.size(); ++k) total += (w[k] = std::pow(static_cast<double>(k + 1), -p.powerlaw_exponent));
      std::vector<char> taken(static_cast<std::size_t>(n), 0);
      std::vector<std::pair<double, int>> by_distance;
      for (std::size_t k = 0; k < w.size(); ++k) {
        double cx, cy;
        do {
          cx = rng.uniform(0.0, grid_.width_m());
          cy = rng.uniform(0.0, grid_.height_m());
        } while (in_nest(cx, cy));
        const int want = 2 * static_cast<int>(std::ceil(p.blocks * w[k] / total));
        by_distance.clear();
        for (int i = 0; i < n; ++i) {
          const CellXY c = grid_.cell_of_index(i);
          const double x = grid_.center_x_m(c.x), y = grid_.center_y_m(c.y);
          if (taken[static_cast<std::size_t>(i)] || in_nest(x, y)) continue;
          by_distance.emplace_back((x - cx) * (x - cx) + (y - cy) * (y - cy), i);
        }
        const std::size_t m = std::min(by_distance.size(), static_cast<std::size_t>(want));
        std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(m), by_distance.end());
        for (std::size_t j = 0; j < m; ++j) {
          taken[static_cast<std::size_t>(by_distance[j].second)] = 1;
          candidates_.push_back(by_distance[j].second);
        }
      }
      std::sort(candidates_.begin(), candidates_.end());
      break;
    }
  }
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
