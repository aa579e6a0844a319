// utility: the paper's goal-based selection. Among cells believed HasBlock,
// send the one maximising num / dist * tau (num = 1, one block per cell; dist
// in metres from the cell centre to the nest centre); ties go to the lower
// cell index. No believed block: nothing to send.

#include "robots/comm_policy.h"
#include "robots/controller.h"

namespace waggle::robots {
namespace {

class Utility final : public Controller {
 public:
  std::optional<int> select(const CommPolicy& policy, BeliefGrid& belief, core::Rng&) const override {
    int best = -1;
    double best_value = -1.0;
    for (int i : belief.has_block_cells()) {
      const double v = policy.inv_nest_distance(i) * belief.tau(i);  // num = 1
      if (v > best_value || (v == best_value && i < best)) {
        best_value = v;
        best = i;
      }
    }
    if (best < 0) return std::nullopt;
    return best;
  }
};

}  // namespace

extern const ControllerEntry kController_utility{
    "utility", "the paper's method, sends the believed block of largest tau / distance to the nest",
    instance_of<Utility>};

}  // namespace waggle::robots
