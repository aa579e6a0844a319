#pragma once
// RunDriver: an owner that joins a run's radio with nodes of its own and
// paces the run's kernel (net/bridge: external programs over UDP, paced to
// the wall clock). The runner calls attach() once the simulated robots' nodes
// exist and before the first event, then run_until() instead of running the
// kernel itself; everything else about the run is unchanged.

#include "core/simulator.h"
#include "core/time.h"

namespace waggle::net {

class Medium;

class RunDriver {
 public:
  virtual ~RunDriver() = default;
  // The run's kernel and radio; both outlive the driver's use of them.
  virtual void attach(core::Simulator& sim, Medium& medium) = 0;
  // Runs every event up to `stop` (inclusive) in the kernel's order, as
  // sim.run_until(stop) does, however it paces them; it may add events of
  // its own. Returns early once sim.stopped().
  virtual void run_until(core::Simulator& sim, core::Time stop) = 0;
};

}  // namespace waggle::net
