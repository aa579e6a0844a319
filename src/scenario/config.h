#pragma once
// ModelConfig: every parameter of one simulated run, with the defaults of the
// model reference (the paper, and FORDYCA/ARGoS where the paper is silent).
// A settings struct in the Box2D manner: callers change only what they mean to.
// Scenario files and --set overrides fill it; validate() refuses values out of
// range with a message naming the field.

#include <cstdint>
#include <string>

#include "core/fmath.h"
#include "robots/comm_policy.h"
#include "robots/forager.h"
#include "robots/message.h"
#include "world/arena.h"

namespace waggle::scenario {

enum class TickMode { kSync, kAsync };
// How a sync tick orders its robots. kSequential: each robot perceives,
// communicates and acts in turn, seeing what the robots before it did this
// tick. kTwoPhase: every robot senses and decides on the state the tick began
// with (in parallel with run.threads > 1), then each applies in id order.
enum class UpdateMode { kSequential, kTwoPhase };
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

// The [robots] section: the foragers' own settings (robots/forager.h, which
// validates them) and the swarm's size, bodies and start region.
// How bodies move: discs (waggle's kinematic discs, world/swarm.h) or
// chipmunk (ARGoS's foot-bot dynamics on Chipmunk 7, world/footbot_physics.h).
enum class Physics { kDiscs, kChipmunk };

struct RobotConfig : robots::ForagerSettings {
  int count = 128;
  double radius_m = 0.085;
  Physics physics = Physics::kDiscs;
  double start_x0_m = 2.0;
  double start_x1_m = 22.0;
  double start_y0_m = 2.0;
  double start_y1_m = 10.0;
};

// The [memory] and [inaccuracy] sections are the robots' own (robots/forager.h).
using MemoryConfig = robots::MemorySettings;
using InaccuracyConfig = robots::InaccuracySettings;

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

inline constexpr int kMaxThreads = 256;
// The ranges validate() holds the scenario's own model keys to, declared once
// (the key table reads them).
inline constexpr int kMaxRobots = 100'000;
inline constexpr double kMaxRadiusM = 10;
inline constexpr std::int64_t kMaxTicks = 100'000'000;
inline constexpr std::int64_t kMaxTickMs = 3'600'000;  // one hour
inline constexpr std::int64_t kMaxSampleEvery = kMaxTicks;

struct RunConfig {
  std::int64_t ticks = 50'000;
  std::int64_t tick_ms = 200;
  std::int64_t sample_every_ticks = 1'000;
  TickMode mode = TickMode::kSync;
  UpdateMode update = UpdateMode::kSequential;
  // Threads inside one run (two-phase update only). Not part of the model:
  // results are byte-identical at any count.
  int threads = 1;
  // Where the model's transcendental functions come from (core/fmath.h):
  // portable gives the same bits on every IEEE-754 machine.
  core::fm::Mode math = core::fm::Mode::kPortable;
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

}  // namespace waggle::scenario
