// The distribution registry: every entry of src/world/distributions/list.h.

#include "world/arena.h"
#include "world/distribution.h"

#include <algorithm>
#include <cmath>
#include <utility>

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

void cells_in_region(const Arena& arena, double x0_m, double x1_m, double y0_m, double y1_m, std::vector<int>& out) {
  const GridGeometry& g = arena.grid();
  // Cells whose centres may lie in [x0, x1) x [y0, y1), one cell of margin
  // each side; cell_in_region decides each.
  auto span = [&g](double lo, double hi, int n) {
    const double c = g.cell_m();
    // Clamped to [0, n] and [-1, n - 1] before the casts (bounds may be huge).
    const double a = std::clamp(std::floor(lo / c - 0.5) - 1.0, 0.0, static_cast<double>(n));
    const double b = std::clamp(std::ceil(hi / c) + 1.0, -1.0, n - 1.0);
    return std::pair<int, int>(static_cast<int>(a), static_cast<int>(b));
  };
  if (!(x0_m < x1_m && y0_m < y1_m)) return;  // empty (or NaN) rectangle: no centre inside
  const auto [cx0, cx1] = span(x0_m, x1_m, g.width());
  const auto [cy0, cy1] = span(y0_m, y1_m, g.height());
  for (int cy = cy0; cy <= cy1; ++cy) {
    for (int cx = cx0; cx <= cx1; ++cx) {
      const int i = g.index(cx, cy);
      if (cell_in_region(arena, i, x0_m, x1_m, y0_m, y1_m)) out.push_back(i);
    }
  }
}

}  // namespace waggle::world
