// two_sources: the lower and upper 40% of the single source's y range (same
// x range), leaving a gap in the middle.

#include "world/arena.h"
#include "world/distribution.h"

namespace waggle::world {
namespace {

void candidates(const Arena& arena, core::Rng&, std::vector<int>& out) {
  const ArenaParams& p = arena.params();
  const double span = p.source_y1_m - p.source_y0_m;
  // The two bands are disjoint in y and the lower comes first in index order.
  cells_in_region(arena, p.source_x0_m, p.source_x1_m, p.source_y0_m, p.source_y0_m + 0.4 * span, out);
  cells_in_region(arena, p.source_x0_m, p.source_x1_m, p.source_y1_m - 0.4 * span, p.source_y1_m, out);
}

}  // namespace

extern const DistributionEntry kDistribution_two_sources{
    "two_sources", "the lower and upper 40% of the source rectangle, a gap between", candidates, true};

}  // namespace waggle::world
