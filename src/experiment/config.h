#pragma once
// ModelConfig: every parameter of one simulated run, with the defaults of the
// model reference (the paper, and FORDYCA/ARGoS where the paper is silent).
// A settings struct in the Box2D manner: callers change only what they mean to.
// Scenario files and --set overrides fill it; validate() refuses values out of
// range with a message naming the field.

#include <cstdint>
#include <string>

#include "robots/comm_policy.h"
#include "robots/forager.h"
#include "robots/message.h"
#include "world/arena.h"

namespace waggle::experiment {

enum class TickMode { kSync, kAsync };
// The robots' and the packet's own choices, named here for the key table.
using robots::AcceptStates;
using robots::AcceptTau;
using robots::CarryAvoidance;
using robots::Deposit;
using robots::EmptyTau;
using robots::InaccuracyCount;
using robots::PenaltyKind;
using robots::TargetExclusion;
using robots::TauEncoding;

struct RobotConfig {
  int count = 128;
  double radius_m = 0.085;
  double max_speed_mps = 0.1;
  double explore_speed_mps = 0.063;
  double heading_noise_deg = 5.0;  // bound of the per-tick heading change while exploring
  double sense_m = 0.1;            // obstacle sensing beyond the body
  int los_cells = 5;               // line of sight: los_cells x los_cells centred on the robot's cell
  double start_x0_m = 2.0;
  double start_x1_m = 22.0;
  double start_y0_m = 2.0;
  double start_y1_m = 10.0;
  PenaltyKind penalty = PenaltyKind::kSine;
  int penalty_constant_ticks = 50;  // used when penalty == kConstant
  int nest_drop_ticks = 25;          // ticks moved inside the nest before the drop
  // Skip believed blocks within one block width of the robot when choosing a
  // target (FORDYCA's block selector).
  TargetExclusion target_exclusion = TargetExclusion::kNone;
  // How a robot carrying a block avoids what is ahead (robots/forager.h).
  CarryAvoidance carry_avoidance = CarryAvoidance::kBlend;
};

struct MemoryConfig {
  double rho = 0.001;          // tau <- (1 - rho) tau per tick
  double forget_below = 1e-4;  // 0 < tau < forget_below reverts to Unknown
  EmptyTau empty_tau = EmptyTau::kZero;
  // before_decay: observe, then decay (a cell in view carries 1 - rho when the
  // robot communicates); after_decay: decay, then observe (Eq. 1: exactly 1).
  Deposit deposit = Deposit::kBeforeDecay;
};

struct InaccuracyConfig {
  // per_tick: every tick a wrong known cell is in view; on_entry: when the
  // cell enters the line of sight (the paper's words).
  InaccuracyCount count = InaccuracyCount::kPerTick;
};

// The [comm] section: the policy's own settings (robots/comm_policy.h,
// which validates them) and the controller that uses them.
struct CommConfig : robots::CommSettings {
  // A name in the controller registry (robots/controllers/list.h).
  std::string controller = "utility";
};

// Whether robot bodies block links, whatever the channel model.
enum class Occlusion { kNone, kBodies };

struct ChannelConfig {
  // A channel spec (see net/channel.h), e.g. "ideal" or
  // "range(2) | bernoulli(0.1) | delay(const, 200ms)".
  std::string spec = "ideal";
  double range_m = 2.0;  // the range `ideal` uses
  // kBodies puts an occlude stage in front of `spec` unless it has one, so a
  // reading's occlusion survives a study that sets its own channel.spec.
  Occlusion occlusion = Occlusion::kNone;
  // The spec the run builds: `spec`, with "occlude | " in front when
  // occlusion is kBodies and `spec` (as parsed) has no occlude stage. A spec
  // that does not parse is returned unchanged (its error is reported as is).
  std::string effective_spec() const;
};

struct RunConfig {
  std::int64_t ticks = 50'000;
  std::int64_t tick_ms = 200;
  std::int64_t sample_every_ticks = 1'000;
  TickMode mode = TickMode::kSync;
  std::uint64_t seed = 1;
};

struct ModelConfig {
  world::ArenaParams arena;  // the world's own settings (world/arena.h)
  RobotConfig robots;
  MemoryConfig memory;
  InaccuracyConfig inaccuracy;
  CommConfig comm;
  ChannelConfig channel;
  RunConfig run;

  // Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

}  // namespace waggle::experiment
