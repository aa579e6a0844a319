#pragma once
// Forager: one robot's controller: perception of its line of sight, the
// foraging state machine, motion with avoidance, and (for communicating
// controllers) one step of its CommPolicy per tick through its radio port.
//
// Order within a tick (MODEL.md): count inaccuracies, observe the line of
// sight, decay, communicate, then move.
//
// States: explore -> to_block -> pickup_wait -> to_nest -> in_nest (moves on
// `nest_drop_ticks` ticks inside) -> drop_wait -> (drop: the block respawns) ->
// explore or to_block. The pickup takes the block from the world when the robot
// reaches its cell and then waits the manipulation penalty; the drop waits the
// penalty and then hands the block to the world. A robot heading for a block
// that finds itself on another block's cell picks that one up instead (MODEL:
// "a robot that reaches a block's cell picks it up"), which keeps a robot that
// is stuck in a crowd on its way to a believed block from ignoring the blocks
// under it.
//
// Controllers: crw (no memory: a block seen becomes the target), utility / rcs
// / fordyca (memory and communication, selection by CommPolicy), silent (memory
// only). A memory robot that is idle (exploring or just dropped) and believes
// in a block heads for the best one by FORDYCA's block utility
// (|b - nest| / |b - robot|) * exp(tau_b); arriving where the block is gone, its
// line of sight has already corrected the belief and it picks the next target.
//
// Inaccuracies: a line-of-sight cell whose belief is known (Empty or HasBlock)
// and whose state differs from the truth counts one, before the observation
// corrects it (a HasBlock belief with the right state but another block id does
// not count). Unknown never counts; crw has no beliefs and counts none.
//
// Random streams: "robot.motion" (index = id) for the heading walk and
// avoidance, "robot.comm" (index = id) for Algorithm 1's draws and RCS.

#include <cstdint>
#include <memory>
#include <optional>

#include "core/rng.h"
#include "net/radio_port.h"
#include "robots/belief_grid.h"
#include "robots/comm_policy.h"
#include "world/arena.h"
#include "world/swarm.h"

namespace waggle::robots {

enum class ControllerKind { kCrw, kUtility, kRcs, kSilent, kFordyca };
enum class PenaltyKind { kSine, kConstant, kNone };

struct ForagerParams {
  ControllerKind controller = ControllerKind::kUtility;
  double tick_s = 0.2;
  double max_speed_mps = 0.1;
  double explore_speed_mps = 0.063;
  double heading_noise_rad = 5.0 * 3.14159265358979323846 / 180.0;
  double sense_m = 0.1;
  int los_cells = 5;
  PenaltyKind penalty = PenaltyKind::kSine;
  int penalty_constant_ticks = 50;
  int nest_drop_ticks = 25;
};

// The manipulation penalty (ticks) of a wait that starts at `tick`:
// sine: max(1, floor(50 sin(2 pi 0.01 tick) + 50)); constant: max(1, n); none: 0.
int manipulation_penalty(PenaltyKind kind, int constant_ticks, std::int64_t tick);

bool uses_memory(ControllerKind k);
bool communicates(ControllerKind k);

enum class ForagerState : std::uint8_t { kExplore, kToBlock, kPickupWait, kToNest, kInNest, kDropWait };

// What a run shares among its foragers. Everything must outlive them.
struct ForagerContext {
  world::Arena* arena = nullptr;
  world::Swarm* swarm = nullptr;
  const DecayTable* decay = nullptr;     // memory controllers
  const CommPolicy* policy = nullptr;    // communicating controllers
  bool empty_tau_observed = false;
};

class Forager {
 public:
  // `port` may be null (then the robot neither sends nor receives).
  Forager(int id, const ForagerParams& params, const ForagerContext& ctx, std::uint64_t run_seed,
          net::RadioPort* port);

  // One tick of this robot at tick number `tick` (its own count in async mode).
  void tick(std::int64_t tick);

  // The phases of tick(), public for tests; tick() runs them in this order.
  void perceive();
  void communicate();
  void act(std::int64_t tick);

  int id() const { return id_; }
  ForagerState state() const { return state_; }
  std::uint8_t carrying() const { return carrying_; }
  int target_cell() const { return target_; }
  std::uint64_t inaccuracies() const { return inaccuracies_; }
  std::uint64_t delivered() const { return delivered_; }
  const CommCounters& comm() const { return comm_; }
  // REQUIRES: a memory controller.
  BeliefGrid& belief() { return *belief_; }
  const BeliefGrid& belief() const { return *belief_; }
  bool has_memory() const { return belief_ != nullptr; }

 private:
  void choose_target();
  bool target_valid() const;
  void steer_and_move(double goal_x, double goal_y, double speed_mps);
  void wander(double speed_mps);
  void move_along_heading(double speed_mps);

  int id_;
  ForagerParams params_;
  ForagerContext ctx_;
  net::RadioPort* port_;
  core::Rng motion_rng_;
  core::Rng comm_rng_;
  std::unique_ptr<BeliefGrid> belief_;
  ForagerState state_ = ForagerState::kExplore;
  int target_ = -1;        // target cell index (to_block)
  std::uint8_t carrying_ = 0;
  int wait_left_ = 0;
  int nest_ticks_ = 0;
  int crw_seen_ = -1;      // crw: nearest block cell seen this tick
  std::uint64_t inaccuracies_ = 0;
  std::uint64_t delivered_ = 0;
  CommCounters comm_;
};

}  // namespace waggle::robots
