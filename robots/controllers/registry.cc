// The controller registry: every entry of robots/controllers/list.h.

#include <array>
#include <stdexcept>

#include "robots/controller.h"

namespace waggle::robots {

#define WAGGLE_CONTROLLER(id) extern const ControllerEntry kController_##id;
#include "robots/controllers/list.h"
#undef WAGGLE_CONTROLLER

namespace {
const ControllerEntry* const kEntries[] = {
#define WAGGLE_CONTROLLER(id) &kController_##id,
#include "robots/controllers/list.h"
#undef WAGGLE_CONTROLLER
};
}  // namespace

std::optional<int> Controller::select(const CommPolicy&, BeliefGrid&, core::Rng&) const { return std::nullopt; }
bool Controller::admits(const CommPolicy&, const Packet&) const { return true; }

std::span<const ControllerEntry* const> controller_registry() { return kEntries; }

const ControllerEntry* find_controller(std::string_view name) {
  for (const ControllerEntry* e : kEntries) {
    if (e->name == name) return e;
  }
  return nullptr;
}

const Controller& controller_named(std::string_view name) {
  if (const ControllerEntry* e = find_controller(name)) return e->instance();
  throw std::invalid_argument("unknown controller '" + std::string(name) + "' (known: " + controller_names() + ")");
}

std::string controller_names() {
  std::string out;
  for (const ControllerEntry* e : kEntries) {
    if (!out.empty()) out += ", ";
    out += e->name;
  }
  return out;
}

}  // namespace waggle::robots
