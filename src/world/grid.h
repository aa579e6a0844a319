#pragma once
// GridGeometry: the arena's cell lattice. Cell (cx, cy) covers
// [cx * cell_m, (cx + 1) * cell_m) x [cy * cell_m, (cy + 1) * cell_m); cells
// are numbered row-major, index = cy * width + cx. A packet carries a cell's
// column and row in one byte each, so neither side may exceed kMaxCellsPerSide.

#include <cmath>
#include <cstdint>

namespace waggle::world {

inline constexpr int kMaxCellsPerSide = 256;

struct CellXY {
  int x = 0;
  int y = 0;
  friend bool operator==(const CellXY&, const CellXY&) = default;
};

class GridGeometry {
 public:
  GridGeometry() = default;
  // Throws std::invalid_argument if the arena or cell size is not positive, the
  // arena is not a whole number of cells, or the grid is wider or taller than
  // kMaxCellsPerSide cells (a packet's X and Y are one byte each).
  GridGeometry(double width_m, double height_m, double cell_m);

  int width() const { return width_; }
  int height() const { return height_; }
  int cells() const { return width_ * height_; }
  double cell_m() const { return cell_m_; }
  double width_m() const { return width_ * cell_m_; }
  double height_m() const { return height_ * cell_m_; }

  bool contains(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width_ && cy < height_; }
  int index(int cx, int cy) const { return cy * width_ + cx; }
  CellXY cell_of_index(int i) const { return CellXY{i % width_, i / width_}; }
  // The cell containing point (x, y), clamped into the grid.
  CellXY cell_of(double x_m, double y_m) const {
    int cx = static_cast<int>(std::floor(x_m * inv_cell_m_));
    int cy = static_cast<int>(std::floor(y_m * inv_cell_m_));
    cx = cx < 0 ? 0 : (cx >= width_ ? width_ - 1 : cx);
    cy = cy < 0 ? 0 : (cy >= height_ ? height_ - 1 : cy);
    return CellXY{cx, cy};
  }
  double center_x_m(int cx) const { return (cx + 0.5) * cell_m_; }
  double center_y_m(int cy) const { return (cy + 0.5) * cell_m_; }

 private:
  int width_ = 0;
  int height_ = 0;
  double cell_m_ = 1.0;
  double inv_cell_m_ = 1.0;
};

}  // namespace waggle::world
