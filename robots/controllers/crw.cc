// crw: a correlated random walk without memory: a block seen becomes the
// target; nothing is remembered, sent or received (the paper's CRW).

#include "robots/controller.h"

namespace waggle::robots {
namespace {

class Crw final : public Controller {
 public:
  bool remembers() const override { return false; }
  bool talks() const override { return false; }
};

}  // namespace

extern const ControllerEntry kController_crw{
    "crw", "no memory and no radio, heads for the nearest block in view (the paper's CRW)", instance_of<Crw>};

}  // namespace waggle::robots
