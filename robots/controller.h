#pragma once
// Controller: what a robot remembers, what it says and what it accepts; the
// Forager (robots/forager.h) runs the body around it: the line of sight, the
// foraging states, motion and avoidance, and Algorithm 1's draws.
//
// One Controller object serves every robot of every run (it holds no state);
// the robot's own belief grid and random streams are passed in. What a
// controller decides:
//   remembers(): keeps a belief grid (robots/belief_grid.h). A robot that
//     remembers heads for the believed block of best block utility; one that
//     does not heads for the nearest block in its line of sight (crw) and
//     never talks.
//   talks(): runs Algorithm 1 through a radio port every tick (REQUIRES
//     remembers()). Then select() and admits() are called:
//   select(): what to send: the cell to describe this tick, or nullopt for
//     nothing (counted as nothing_to_send). May draw from `rng`, the robot's
//     "robot.comm" stream, after Algorithm 1's two draws.
//   admits(): what to accept: a decoded packet this controller refuses before
//     the common accept rule (CommPolicy::accept), counted as malformed.
//
// Adding a controller: write robots/controllers/NAME.cc with its Controller
// subclass and `extern const ControllerEntry kController_NAME{...}`, and add
// WAGGLE_CONTROLLER(NAME) to robots/controllers/list.h. The scenario key
// comm.controller, `waggle keys` and the readings' [comm:NAME] sections read
// the registry; tests/robots/controller_test.cc runs every entry.

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "core/rng.h"
#include "robots/belief_grid.h"
#include "robots/message.h"

namespace waggle::robots {

class CommPolicy;

class Controller {
 public:
  virtual ~Controller() = default;
  virtual bool remembers() const { return true; }
  virtual bool talks() const { return true; }
  virtual std::optional<int> select(const CommPolicy& policy, BeliefGrid& belief, core::Rng& rng) const;
  virtual bool admits(const CommPolicy& policy, const Packet& p) const;
};

struct ControllerEntry {
  std::string_view name;      // the value of comm.controller
  std::string_view synopsis;  // one line for `waggle keys`
  const Controller& (*instance)();
};

// The one object of controller class C, for ControllerEntry::instance.
template <class C>
const Controller& instance_of() {
  static const C c;
  return c;
}

// Every entry of robots/controllers/list.h, in its order.
std::span<const ControllerEntry* const> controller_registry();
// The entry called `name`, or null.
const ControllerEntry* find_controller(std::string_view name);
// The controller called `name`; throws std::invalid_argument listing the
// registered names when there is none.
const Controller& controller_named(std::string_view name);
// "crw, utility, ..." in registry order.
std::string controller_names();

}  // namespace waggle::robots
