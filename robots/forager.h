#pragma once
// Forager: one robot around its Controller: perception of its line of sight, the
// foraging state machine, motion with avoidance, and (for communicating
// controllers) one step of its CommPolicy per tick through its radio port.
//
// Order within a tick (docs/model.md): count inaccuracies, observe the line of
// sight, decay, communicate, then move.
//
// States: explore -> to_block -> pickup_wait -> to_nest -> in_nest (moves on
// `nest_drop_ticks` ticks inside) -> drop_wait -> (drop: the block respawns) ->
// explore or to_block. The pickup takes the block from the world when the robot
// reaches its cell and then waits the manipulation penalty; the drop waits the
// penalty and then hands the block to the world. A robot heading for a block
// that finds itself on another block's cell picks that one up instead (docs/model.md:
// "a robot that reaches a block's cell picks it up"), which keeps a robot that
// is stuck in a crowd on its way to a believed block from ignoring the blocks
// under it.
//
// Controllers (robots/controller.h): one that remembers keeps a belief grid;
// one that talks also runs its CommPolicy each tick. A robot that remembers
// and is idle (exploring or just dropped) and believes in a block heads for
// the best one by FORDYCA's block utility (|b - nest| / |b - robot|) *
// exp(tau_b); arriving where the block is gone, its line of sight has already
// corrected the belief and it picks the next target. One that does not
// remember (crw) heads for the nearest block in its line of sight.
//
// Inaccuracies: a line-of-sight cell whose belief is known (Empty or HasBlock)
// and whose state differs from the truth counts one, before the observation
// corrects it (a HasBlock belief with the right state but another block id does
// not count). Unknown never counts; crw has no beliefs and counts none.
// InaccuracyCount::kPerTick (default) counts such a cell on every tick it is in
// view; kOnEntry only on the tick it enters the line of sight (the paper: "when
// cell (i,j) enters robot k's line of sight"), i.e. it was not in the previous
// tick's line of sight (every cell enters on a robot's first tick).
//
// Deposit and decay: by default a tick observes (tau 1) and then decays, so a
// cell in view carries 1 - rho when the robot communicates; Deposit::kAfterDecay
// decays first and then observes (the paper's Eq. 1, tau(t+1) = (1 - rho) tau(t)
// + delta tau), so a cell in view is at exactly 1 when it communicates.
//
// Target choice: TargetExclusion::kBlockWidth skips believed blocks whose cell
// centre is within one block width (block_width_m) of the robot, as FORDYCA's
// block selector does; kNone (default) considers every believed block. A block
// known only from a claim (a claimed grid cell, or a stored claim) is skipped
// within claim_width_m instead (FORDYCA makes a claim's block a 1 m cube; 0:
// the block width). Under comm.claims = store the candidates are the grid's
// believed blocks and the stored claims, one per block id (a stored claim
// supersedes the grid's belief about the same id).
//
// Trips (the settings FORDYCA's versions differ in; defaults are waggle's own):
//   retarget  kBelieved: a robot heading for a block checks every tick that it
//             still believes in it (the grid cell reads HasBlock, or a claim
//             about that cell is stored) and chooses again if not; kNever: it
//             commits to the trip until it arrives (FORDYCA ace84533).
//   arrival   kCell: it arrives when it is in the target's cell; kPoint: when
//             its centre is within arrival_tolerance_m of the target cell's
//             centre (FORDYCA's vector controller, 2 cm). Arriving where no
//             block is counts as nothing found: the robot chooses again (the
//             grid cell is seen empty, a stored claim stays).
//   pickup_on_way  true: a block in the robot's cell on the way is picked up
//             (docs/model.md: "a robot that reaches a block's cell picks it up");
//             false: only the target is (FORDYCA).
// Nest drop (nest_drop): kWhereItStands drops after the in-nest ticks wherever
// the robot stands then; kInside requires the centre to be in the nest when
// the drop begins: a robot pushed out steers back in first.
//
// Trip diagnostics (TripCounters): trips started from an own sighting or from
// a claim, ended by a pickup (of the target or, on the way, of another block),
// by arriving at nothing, or abandoned when the target stopped being believed.
//
// Carry avoidance (a robot carrying a block, steering to the nest):
//   kBlend (default, every robot): blend the heading with twice the unit
//     escape direction from what is sensed ahead, plus jitter. In a crowd in
//     front this turns the robot back, and next tick it faces the nest again:
//     a carrier can oscillate at a crowd's edge for a long time.
//   kSlide: remove from the goal direction its component into the obstacles
//     (the projection onto the free half-plane), so the carrier slides along
//     the crowd's edge towards the nest instead of turning back. Head-on (the
//     remainder under sin 15 deg, FORDYCA's spin-in-place threshold) it moves
//     along the edge on its current side, which it keeps while it slides and
//     flips when a step is refused outright. Same jitter and speed cap as
//     kBlend; no extra random draws. Robots not carrying use kBlend always.
//
// Random streams: "robot.motion" (index = id) for the heading walk and
// avoidance, "robot.comm" (index = id) for Algorithm 1's draws and RCS.

#include <cstdint>
#include <iterator>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/fields.h"
#include "core/param_check.h"
#include "core/rng.h"
#include "net/radio_port.h"
#include "robots/belief_grid.h"
#include "robots/comm_policy.h"
#include "robots/controller.h"
#include "world/arena.h"
#include "world/footbot_physics.h"
#include "world/swarm.h"

namespace waggle::robots {

enum class PenaltyKind { kSine, kConstant, kNone };
enum class InaccuracyCount { kPerTick, kOnEntry };
enum class TargetExclusion { kNone, kBlockWidth };
// When a tick's observation deposits pheromone (memory.deposit, see above).
enum class Deposit { kBeforeDecay, kAfterDecay };
enum class CarryAvoidance { kBlend, kSlide };
// Motion on foot-bot bodies (robots.physics = chipmunk):
//   kBlend (default): the disc model's avoidance (robots ahead within sense,
//     walls) and headings, turned into wheel speeds (drive_wheels);
//   kFordyca: FORDYCA's motion as its code has it (2019: rcppsw's forces and
//     FSM drive, fordyca's vector, transport and exploration states) on the
//     foot-bot's 24 proximity sensors (world/footbot_proximity.h): exploring
//     sums wander and avoidance; carrying sums phototaxis (to the nest
//     centre) and avoidance, with soft turns only; to a block, the vector
//     state machine (collision avoidance, 10 ticks' recovery, a new
//     direction for a threat within 300 ticks of the last, threats ignored
//     within 0.2 m of the block); inside the nest, wander heeding nothing.
//     Its forces set the speeds; robots.max_speed and explore_speed are not
//     read (docs/model.md, "Foot-bot dynamics").
enum class FootbotAvoidance { kBlend, kFordyca };
enum class Retarget { kBelieved, kNever };
enum class Arrival { kCell, kPoint };
enum class NestDrop { kWhereItStands, kInside };

// The upper bounds ForagerSettings::validate() holds its keys to, declared
// once: the key table (scenario/scenario_keys.cc) reads them.
inline constexpr double kMaxSpeedMps = 100;          // max_speed, explore_speed
inline constexpr double kMaxHeadingNoiseDeg = 180;   // heading_noise
inline constexpr double kMaxSenseM = 10;             // sense
inline constexpr int kMaxLosCells = 51;              // los_cells
inline constexpr int kMaxNestDropTicks = 1'000'000;  // nest_drop_ticks
inline constexpr double kMaxClaimWidthM = 1000;      // claim_width
inline constexpr double kMaxArrivalToleranceM = 1000;  // arrival_tolerance

// The [robots] keys a forager reads, with the model's defaults (the scenario
// adds the swarm's size, body radius and start region). validate() is their
// one check; fields are named as in the [robots] section.
struct ForagerSettings {
  double max_speed_mps = 0.1;        // carrying, and steering to a block
  double explore_speed_mps = 0.063;  // the exploring random walk
  double heading_noise_deg = 5.0;    // bound of the per-tick heading change while exploring
  double sense_m = 0.1;              // obstacle sensing beyond the body
  int los_cells = 5;                 // line of sight: los_cells x los_cells centred on the robot's cell
  PenaltyKind penalty = PenaltyKind::kSine;
  int penalty_constant_ticks = 50;   // used when penalty == kConstant
  int nest_drop_ticks = 25;          // ticks moved inside the nest before the drop
  TargetExclusion target_exclusion = TargetExclusion::kNone;
  CarryAvoidance carry_avoidance = CarryAvoidance::kBlend;
  FootbotAvoidance footbot_avoidance = FootbotAvoidance::kBlend;
  double claim_width_m = 0.0;        // exclusion of a claimed block (0: the block width)
  Retarget retarget = Retarget::kBelieved;
  Arrival arrival = Arrival::kCell;
  double arrival_tolerance_m = 0.02; // kPoint
  bool pickup_on_way = true;
  NestDrop nest_drop = NestDrop::kWhereItStands;

  core::ParamCheck validate() const;
};

// What became of the trips of one robot (or of a swarm, summed). Not part of a
// run's outcome hash: they describe the outcome, which B and I already fix.
struct TripCounters {
  std::uint64_t from_sighting = 0;   // trips to a block the robot saw itself
  std::uint64_t from_claim = 0;      // trips to a block known only from a claim
  std::uint64_t picked_up = 0;       // trips that ended with a block picked up
  std::uint64_t picked_on_way = 0;   // ... of which a block other than the target
  std::uint64_t nothing_found = 0;   // trips that arrived where no block was
  std::uint64_t abandoned = 0;       // trips given up when the target stopped being believed
  // Sampled at each metrics interval's end (the run fills these): robots
  // heading for a block, and the distinct cells they head for. Their ratio is
  // the mean number of robots sharing one target.
  std::uint64_t sampled_seekers = 0;
  std::uint64_t sampled_targets = 0;

  TripCounters& operator+=(const TripCounters& o);
  friend bool operator==(const TripCounters&, const TripCounters&) = default;
};

inline constexpr core::U64Field<TripCounters> kTripCounterFields[] = {
    {"trips_from_sighting", &TripCounters::from_sighting, core::kNotHashed | core::kInRunsCsv},
    {"trips_from_claim", &TripCounters::from_claim, core::kNotHashed | core::kInRunsCsv},
    {"trips_picked_up", &TripCounters::picked_up, core::kNotHashed | core::kInRunsCsv},
    {"trips_picked_on_way", &TripCounters::picked_on_way, core::kNotHashed | core::kInRunsCsv},
    {"trips_nothing_found", &TripCounters::nothing_found, core::kNotHashed | core::kInRunsCsv},
    {"trips_abandoned", &TripCounters::abandoned, core::kNotHashed | core::kInRunsCsv},
    {"sampled_seekers", &TripCounters::sampled_seekers, core::kNotHashed | core::kInRunsCsv},
    {"sampled_targets", &TripCounters::sampled_targets, core::kNotHashed | core::kInRunsCsv},
};
static_assert(std::size(kTripCounterFields) * sizeof(std::uint64_t) == sizeof(TripCounters),
              "every TripCounters field is listed in kTripCounterFields");

// The [memory] section: the belief grid's decay and forgetting (DecayTable),
// the pheromone of an observed empty cell, and when a tick deposits.
struct MemorySettings {
  double rho = 0.001;          // tau <- (1 - rho) tau per tick
  double forget_below = 1e-4;  // 0 < tau < forget_below reverts to Unknown (0: never)
  EmptyTau empty_tau = EmptyTau::kZero;
  Deposit deposit = Deposit::kBeforeDecay;

  core::ParamCheck validate() const;
};

// The [inaccuracy] section.
struct InaccuracySettings {
  InaccuracyCount count = InaccuracyCount::kPerTick;
};

// What a forager is built with: its settings and what the run adds.
struct ForagerParams : ForagerSettings {
  // REQUIRES: non-null, outliving the forager (see controller_named()).
  const Controller* controller = nullptr;
  double tick_s = 0.2;
  double block_width_m = 0.2;  // blocks fill one cell
  MemorySettings memory;       // a forager reads empty_tau and deposit; the DecayTable the rest
  InaccuracySettings inaccuracy;
};

// The manipulation penalty (ticks) of a wait that starts at `tick`:
// sine: max(1, floor(50 sin(2 pi 0.01 tick) + 50)); constant: max(1, n); none: 0.
int manipulation_penalty(PenaltyKind kind, int constant_ticks, std::int64_t tick);

enum class ForagerState : std::uint8_t { kExplore, kToBlock, kPickupWait, kToNest, kInNest, kDropWait };

// Told what each robot did with the frames it read (a recorder); results do
// not depend on whether one is attached.
class ReadObserver {
 public:
  virtual ~ReadObserver() = default;
  // Robot `robot` read `frames` frames this tick (its whole inbox, in inbox
  // order): `verdicts` holds one Acceptance per frame, or is empty when the
  // receive draw discarded them all. Called only when frames > 0.
  virtual void on_read(int robot, std::size_t frames, std::span<const Acceptance> verdicts) = 0;
};

// What a run shares among its foragers. Everything must outlive them.
struct ForagerContext {
  world::Arena* arena = nullptr;
  world::Swarm* swarm = nullptr;
  const DecayTable* decay = nullptr;     // controllers that remember
  const CommPolicy* policy = nullptr;    // controllers that talk
  ReadObserver* reads = nullptr;         // optional
  // robots.physics = chipmunk: the bodies' dynamics. A robot then steers by
  // its wheel speeds (move_along_heading) and the run steps the bodies once
  // a tick; its pose in `swarm` is what the physics made of the last tick.
  world::FootbotWorld* physics = nullptr;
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

  // tick() in two halves, for a two-phase update (run.update = two_phase):
  // sense_and_decide() perceives, reads the inbox and picks this tick's frame,
  // touching nothing but this robot (its belief, random streams, counters and
  // port's inbox), so the robots of a run may run it concurrently; apply()
  // then reports the reads, sends the frame and acts, and must run for one
  // robot at a time, in a fixed order. sense_and_decide() then apply() is
  // tick() exactly.
  void sense_and_decide();
  void apply(std::int64_t tick);

  int id() const { return id_; }
  ForagerState state() const { return state_; }
  std::uint8_t carrying() const { return carrying_; }
  int target_cell() const { return target_; }
  // True when this tick's move met an obstacle (a wall or a robot ahead within
  // sensing range) and avoidance changed the heading. Read by probes only.
  bool avoided() const { return avoided_; }
  std::uint64_t inaccuracies() const { return inaccuracies_; }
  std::uint64_t delivered() const { return delivered_; }
  const CommCounters& comm() const { return comm_; }
  const TripCounters& trips() const { return trips_; }
  // REQUIRES: a controller that remembers.
  BeliefGrid& belief() { return *belief_; }
  const BeliefGrid& belief() const { return *belief_; }
  bool has_memory() const { return belief_ != nullptr; }

 private:
  template <bool kOnEntry>
  void observe_los(int x0, int x1, int y0, int y1);
  void choose_target();
  bool target_valid() const;
  void arrive_at(int cell, std::int64_t tick);
  void steer_and_move(double goal_x, double goal_y, double speed_mps);
  void wander(double speed_mps);
  void move_along_heading(double speed_mps);
  // robots.physics = chipmunk: the wheel speeds that turn the body towards
  // heading_rad and drive it at speed_mps (docs/model.md, "Foot-bot
  // dynamics").
  void drive_wheels(double heading_rad, double speed_mps);
  // robots.footbot_avoidance = fordyca: FORDYCA's motion on the foot-bot's
  // proximity ring, heading_rad the goal's (docs/model.md, "Foot-bot dynamics").
  void footbot_move(double heading_rad);
  // wander and goal: FORDYCA's forces in the robot's frame (x ahead), m/s.
  void footbot_vector(double wander_x, double wander_y, double goal_x, double goal_y);
  void fordyca_drive(double speed_mps, double angle_rad, bool hard_turns);
  void fordyca_push(double fx, double fy, bool hard_turns);
  void decide();
  void transmit();

  int id_;
  ForagerParams params_;
  double heading_noise_rad_;  // params_.heading_noise_deg in radians
  ForagerContext ctx_;
  net::RadioPort* port_;
  core::Rng motion_rng_;
  core::Rng comm_rng_;
  std::unique_ptr<BeliefGrid> belief_;
  ForagerState state_ = ForagerState::kExplore;
  int target_ = -1;        // target cell index (to_block)
  bool target_claimed_ = false;  // the target is known only from a claim
  std::uint8_t carrying_ = 0;
  int wait_left_ = 0;
  int nest_ticks_ = 0;
  int crw_seen_ = -1;      // crw: nearest block cell seen this tick
  // kOnEntry: the previous tick's line of sight (empty before the first tick).
  int los_x0_ = 1, los_x1_ = 0, los_y0_ = 1, los_y1_ = 0;
  bool avoided_ = false;   // this tick's move avoided something (avoided())
  int slide_side_ = 1;     // kSlide head-on: +1 moves along the escape direction turned +90 deg, -1 along -90 deg
  // robots.physics = chipmunk only: FORDYCA's collision states (footbot_move).
  enum class Avoid : std::uint8_t { kGo, kAvoid, kNewDirection, kRecover };
  Avoid avoid_ = Avoid::kGo;
  int recover_count_ = 0;           // kRecover: ticks driven straight
  int new_direction_count_ = 0;     // kNewDirection: ticks turned
  std::int64_t now_ = 0;            // the tick act() runs
  std::int64_t last_clear_ = 0;     // when an obstacle last stopped threatening
  double new_heading_rad_ = 0.0;    // kNewDirection: the heading turned to
  double wander_rad_ = 0.0;         // the wander force's angle (random walk)
  double goal_distance_m_ = 0.0;    // to the goal steered to (infinite when wandering)
  bool spinning_ = false;           // the last wheels turned on the spot
  std::uint64_t inaccuracies_ = 0;
  std::uint64_t delivered_ = 0;
  CommCounters comm_;
  TripCounters trips_;
  // Between decide() and transmit(): the frame chosen and, with a
  // ReadObserver, what became of each frame read.
  std::optional<net::Frame> pending_;
  std::size_t read_frames_ = 0;
  std::vector<Acceptance> verdicts_;
  // target_valid() for target valid_for_, read by sense_and_decide() (-2: none).
  int valid_for_ = -2;
  bool valid_ = false;
};

}  // namespace waggle::robots
