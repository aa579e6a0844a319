#include "world/grid.h"

#include <stdexcept>
#include <string>

namespace waggle::world {

GridGeometry::GridGeometry(double width_m, double height_m, double cell_m) {
  if (!(cell_m > 0.0) || !(width_m > 0.0) || !(height_m > 0.0)) {
    throw std::invalid_argument("arena: width_m, height_m and cell_m must be positive");
  }
  const double wx = width_m / cell_m;
  const double hy = height_m / cell_m;
  const long w = std::lround(wx);
  const long h = std::lround(hy);
  if (std::fabs(wx - static_cast<double>(w)) > 1e-6 || std::fabs(hy - static_cast<double>(h)) > 1e-6) {
    throw std::invalid_argument("arena: width_m and height_m must be whole multiples of cell_m");
  }
  if (w > kMaxCellsPerSide || h > kMaxCellsPerSide) {
    throw std::invalid_argument("arena: grid of " + std::to_string(w) + " x " + std::to_string(h) +
                                " cells; at most " + std::to_string(kMaxCellsPerSide) +
                                " cells a side are allowed (a packet's X and Y are one byte each)");
  }
  width_ = static_cast<int>(w);
  height_ = static_cast<int>(h);
  cell_m_ = cell_m;
  inv_cell_m_ = 1.0 / cell_m;
}

}  // namespace waggle::world
