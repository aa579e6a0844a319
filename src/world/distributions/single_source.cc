// single_source: one rectangle, [source_x0, source_x1) x [source_y0,
// source_y1) (the paper's: the far end of the arena).

#include "world/arena.h"
#include "world/distribution.h"

namespace waggle::world {
namespace {

void candidates(const Arena& arena, core::Rng&, std::vector<int>& out) {
  const ArenaParams& p = arena.params();
  cells_in_region(arena, p.source_x0_m, p.source_x1_m, p.source_y0_m, p.source_y1_m, out);
}

}  // namespace

extern const DistributionEntry kDistribution_single_source{
    "single_source", "one rectangle, arena.source_x0..x1 x source_y0..y1 (the paper's)", candidates, true};

}  // namespace waggle::world
