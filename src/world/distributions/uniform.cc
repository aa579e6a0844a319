// uniform: the whole arena outside the nest.

#include "world/arena.h"
#include "world/distribution.h"

namespace waggle::world {
namespace {

void candidates(const Arena& arena, core::Rng&, std::vector<int>& out) {
  const GridGeometry& g = arena.grid();
  for (int i = 0; i < g.cells(); ++i) {
    if (cell_in_region(arena, i, 0.0, g.width_m(), 0.0, g.height_m())) out.push_back(i);
  }
}

}  // namespace

extern const DistributionEntry kDistribution_uniform{"uniform", "the whole arena outside the nest", candidates};

}  // namespace waggle::world
