#include "world/grid.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace waggle::world {
namespace {

TEST(GridGeometry, PaperArenaIs120By60Cells) {
  const GridGeometry g(24.0, 12.0, 0.2);
  EXPECT_EQ(g.width(), 120);
  EXPECT_EQ(g.height(), 60);
  EXPECT_EQ(g.cells(), 7200);
  EXPECT_EQ(g.cell_of(0.0, 0.0), (CellXY{0, 0}));
  EXPECT_EQ(g.cell_of(3.41, 8.39), (CellXY{17, 41}));
  EXPECT_EQ(g.cell_of(23.999, 11.999), (CellXY{119, 59}));
  EXPECT_EQ(g.cell_of(-1.0, 50.0), (CellXY{0, 59}));  // clamped
  EXPECT_DOUBLE_EQ(g.center_x_m(17), 3.5);
  EXPECT_EQ(g.index(17, 42), 42 * 120 + 17);
  EXPECT_EQ(g.cell_of_index(42 * 120 + 17), (CellXY{17, 42}));
}

TEST(GridGeometry, RefusesMoreThan256CellsASide) {
  EXPECT_NO_THROW(GridGeometry(51.2, 1.0, 0.2));  // exactly 256
  try {
    GridGeometry(51.4, 1.0, 0.2);  // 257
    FAIL() << "a 257-cell-wide grid was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("257"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("256"), std::string::npos) << e.what();
  }
  EXPECT_THROW(GridGeometry(10.0, 60.0, 0.2), std::invalid_argument);  // 300 rows
  EXPECT_THROW(GridGeometry(24.1, 12.0, 0.2), std::invalid_argument);  // not whole cells
  EXPECT_THROW(GridGeometry(24.0, 12.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace waggle::world
