// The distribution registry: every entry of src/world/distributions/list.h.

#include "world/arena.h"
#include "world/distribution.h"

namespace waggle::world {

#define WAGGLE_DISTRIBUTION(id) extern const DistributionEntry kDistribution_##id;
#include "world/distributions/list.h"
#undef WAGGLE_DISTRIBUTION

namespace {
const DistributionEntry* const kEntries[] = {
#define WAGGLE_DISTRIBUTION(id) &kDistribution_##id,
#include "world/distributions/list.h"
#undef WAGGLE_DISTRIBUTION
};
}  // namespace

std::span<const DistributionEntry* const> distribution_registry() { return kEntries; }

const DistributionEntry* find_distribution(std::string_view name) {
  for (const DistributionEntry* e : kEntries) {
    if (e->name == name) return e;
  }
  return nullptr;
}

std::string distribution_names() {
  std::string out;
  for (const DistributionEntry* e : kEntries) {
    if (!out.empty()) out += ", ";
    out += e->name;
  }
  return out;
}

bool cell_in_region(const Arena& arena, int i, double x0_m, double x1_m, double y0_m, double y1_m) {
  const GridGeometry& g = arena.grid();
  const CellXY c = g.cell_of_index(i);
  const double x = g.center_x_m(c.x), y = g.center_y_m(c.y);
  return x >= x0_m && x < x1_m && y >= y0_m && y < y1_m && !arena.in_nest(x, y);
}

}  // namespace waggle::world
