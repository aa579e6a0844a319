// fordyca: the selection exactly as FORDYCA's communication_subsystem
// computes it, for testing whether it explains the paper's near-identical
// utility sets. Its cell value is
//   int((1 / ((((i - nx) ^ 2) + ((j - ny) ^ 2)) ^ (1 / 2))) * count * tau)
// in C++ int arithmetic: `^` is XOR, 1 / 2 == 0, so the "square root" is XOR
// 0, and 1 / d is integer division, non-zero only for d = +-1; (nx, ny) is the
// nest centre in metres truncated to int and used as a cell index, as there.
// A cell wins only with value > 0, i.e. d = 1 and tau >= 1, which never holds
// after a tick's decay, so the choice stays at the initial cell (0, 0). Where
// FORDYCA divides by zero (d = 0, undefined behaviour there) the value is
// taken as 0. Receivers apply FORDYCA's validate_messages filter (X = 0 or
// Y = 0 is dropped, counted as malformed), so in effect nothing is integrated.

#include "robots/comm_policy.h"
#include "robots/controller.h"

namespace waggle::robots {
namespace {

class Fordyca final : public Controller {
 public:
  std::optional<int> select(const CommPolicy& policy, BeliefGrid& belief, core::Rng&) const override {
    const world::GridGeometry& grid = policy.grid();
    const int nx = static_cast<int>(policy.params().nest_x_m);
    const int ny = static_cast<int>(policy.params().nest_y_m);
    // FORDYCA scans i (column) outer, j (row) inner, keeping the first strict
    // maximum above 0. Only HasBlock cells are valued, so visiting the believed
    // blocks in any order and breaking ties towards the smaller (i, j) in that
    // column-major order gives the same cell, without a scan of the grid.
    int best_value = 0, best_x = 0, best_y = 0;
    bool found = false;
    for (int idx : belief.has_block_cells()) {
      const world::CellXY c = grid.cell_of_index(idx);
      const int i = c.x, j = c.y;
      const int d = (((i - nx) ^ 2) + ((j - ny) ^ 2)) ^ (1 / 2);
      const int inv = d == 0 ? 0 : 1 / d;
      const int block_count = 1;
      const int value = static_cast<int>(inv * block_count * belief.tau(idx));
      if (value <= 0) continue;
      const bool earlier = i < best_x || (i == best_x && j < best_y);
      if (!found || value > best_value || (value == best_value && earlier)) {
        found = true;
        best_value = value;
        best_x = i;
        best_y = j;
      }
    }
    return grid.index(best_x, best_y);
  }

  bool admits(const CommPolicy&, const Packet& p) const override { return p.x != 0 && p.y != 0; }
};

}  // namespace

extern const ControllerEntry kController_fordyca{
    "fordyca", "the selection arithmetic and message filter of FORDYCA's code, as it ran", instance_of<Fordyca>};

}  // namespace waggle::robots
