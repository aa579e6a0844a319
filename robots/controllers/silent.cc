// silent: the memory of the communicating controllers without their radio,
// which isolates what communication adds.

#include "robots/controller.h"

namespace waggle::robots {
namespace {

class Silent final : public Controller {
 public:
  bool talks() const override { return false; }
};

}  // namespace

extern const ControllerEntry kController_silent{
    "silent", "memory without radio, to isolate what communication adds", instance_of<Silent>};

}  // namespace waggle::robots
