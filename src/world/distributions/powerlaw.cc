// powerlaw: `powerlaw_clusters` clusters whose centres are drawn uniformly
// outside the nest; cluster k (1-based) gets a share of the blocks
// proportional to k^-exponent (a Zipf law) and twice that many cells, the
// free cells nearest its centre.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "core/fmath.h"
#include "world/arena.h"
#include "world/distribution.h"

namespace waggle::world {
namespace {

void candidates(const Arena& arena, core::Rng& rng, std::vector<int>& out) {
  const ArenaParams& p = arena.params();
  const GridGeometry& g = arena.grid();
  const int n = g.cells();
  if (p.powerlaw_clusters < 1) throw std::invalid_argument("arena: powerlaw_clusters must be >= 1");
  std::vector<double> w(static_cast<std::size_t>(p.powerlaw_clusters));
  double total = 0.0;
  for (std::size_t k = 0; k < w.size(); ++k)
    total += (w[k] = core::fm::pow(static_cast<double>(k + 1), -p.powerlaw_exponent));
  std::vector<char> taken(static_cast<std::size_t>(n), 0);
  std::vector<std::pair<double, int>> by_distance;
  const std::size_t first = out.size();
  for (std::size_t k = 0; k < w.size(); ++k) {
    double cx, cy;
    do {
      cx = rng.uniform(0.0, g.width_m());
      cy = rng.uniform(0.0, g.height_m());
    } while (arena.in_nest(cx, cy));
    const int want = 2 * static_cast<int>(std::ceil(p.blocks * w[k] / total));
    by_distance.clear();
    for (int i = 0; i < n; ++i) {
      const CellXY c = g.cell_of_index(i);
      const double x = g.center_x_m(c.x), y = g.center_y_m(c.y);
      if (taken[static_cast<std::size_t>(i)] || arena.in_nest(x, y)) continue;
      by_distance.emplace_back((x - cx) * (x - cx) + (y - cy) * (y - cy), i);
    }
    const std::size_t m = std::min(by_distance.size(), static_cast<std::size_t>(want));
    std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(m), by_distance.end());
    for (std::size_t j = 0; j < m; ++j) {
      taken[static_cast<std::size_t>(by_distance[j].second)] = 1;
      out.push_back(by_distance[j].second);
    }
  }
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
}

}  // namespace

extern const DistributionEntry kDistribution_powerlaw{
    "powerlaw", "arena.powerlaw_clusters clusters with Zipf-law shares of arena.powerlaw_exponent", candidates};

}  // namespace waggle::world
