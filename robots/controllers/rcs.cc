// rcs: random cell selection (the paper's RCS): send a uniformly random cell
// of the whole grid, whatever the robot believes of it; an Unknown cell goes
// out as state 1, tau 0. One draw from the robot's comm stream per send.

#include "robots/comm_policy.h"
#include "robots/controller.h"

namespace waggle::robots {
namespace {

class Rcs final : public Controller {
 public:
  std::optional<int> select(const CommPolicy& policy, BeliefGrid&, core::Rng& rng) const override {
    return static_cast<int>(rng.below(static_cast<std::uint64_t>(policy.grid().cells())));
  }
};

}  // namespace

extern const ControllerEntry kController_rcs{
    "rcs", "random cell selection, sends a uniformly random cell (the paper's RCS)", instance_of<Rcs>};

}  // namespace waggle::robots
