#pragma once
// CommPolicy: what a robot says and what it believes of what it hears (the
// paper's Algorithm 1), separate from the foraging state machine.
//
// One CommPolicy serves every robot of a run: it holds only the parameters and
// a per-cell table of 1 / (distance from the cell centre to the nest centre);
// each robot passes its own belief grid, random stream and counters. Immutable
// after construction, so it may be shared read-only.
//
// Which cell a robot describes when it sends, and which packets it refuses
// before the accept rule, are its Controller's (robots/controller.h; the
// controllers are robots/controllers/*.cc).
//
// Accept rule, for a packet about cell c with pheromone tau_s (the byte decoded
// by the run's tau_encoding: byte / 255, or byte / 10 for tenths):
//   malformed: fails decode (state, reserved byte), cell outside the grid, or
//              HasBlock with entity 0 (unless entity_zero = block: FORDYCA's
//              ids start at 0, so a claim about block 0 is a claim);
//   filtered:  refused by the controller's admits() (FORDYCA's x != 0 && y != 0);
//   state:     accept_states kHasBlock (FORDYCA's receive path, which keeps only
//              state > 2) and the packet is not HasBlock;
//   min_tau:   tau_s < min_tau;
//   stale:     tau_s <= tau_own(c) (ties reject; Unknown has tau 0). Note the
//              rounding: a sender's tau within two ticks of an observation
//              (>= 254.5 / 255) goes out as 1.0 and beats any receiver's own
//              decayed tau, so two robots in range can refresh a belief to 1.0
//              back and forth. Option stale_quantized compares in bytes
//              (byte_s <= round(255 tau_own)), which removes that refresh;
//
//   else accepted: state, block id, and tau = min(tau_s, 1) (accept_tau =
//   received) or 1 (reset), written where comm.claims says: into the belief
//   grid like an own observation, flagged as claimed until the robot sees the
//   cell (belief; the branch's ace84533), or, for a block claim, into the
//   robot's claim store only (store; FORDYCA's 65f9cedf: robots/belief_grid.h).
//   The stale test reads the grid's cell either way.
//
// Relaying (comm.relay): with false, a cell the robot knows only from a claim
// is described as Unknown (tau 0), so claims are never passed on; a store-only
// claim is never described in any case (a sender describes grid cells).

#include <array>
#include <cstdint>
#include <iterator>
#include <optional>
#include <span>
#include <vector>

#include "core/fields.h"
#include "core/param_check.h"
#include "core/rng.h"
#include "net/radio_port.h"
#include "robots/belief_grid.h"
#include "robots/controller.h"
#include "robots/message.h"

namespace waggle::robots {

// The tau an accepted cell is stored with (comm.accept_tau): kReceived, the
// packet's tau_s; kReset, 1.0 (FORDYCA).
enum class AcceptTau : std::uint8_t { kReceived, kReset };
// Which packets are integrated (comm.accept_states): kAny, every state;
// kHasBlock, block claims only (FORDYCA's receive path).
enum class AcceptStates : std::uint8_t { kAny, kHasBlock };
// Where an accepted claim lands (comm.claims): kBelief, the grid cell, as an own
// sighting (FORDYCA ace84533); kStore, a block claim goes into the robot's claim
// store only (FORDYCA 65f9cedf; robots/belief_grid.h).
enum class ClaimLanding : std::uint8_t { kBelief, kStore };

// The scenario's [comm] settings the policy reads, with the model's
// defaults; the scenario composes them (experiment::CommConfig adds the
// controller's name) and validate() is their one check.
struct CommSettings {
  double beta_send = 0.9;     // probability of sending in a tick
  double beta_receive = 0.9;  // probability of reading a received frame
  // tau given to an accepted cell: the packet's, or 1.0 (FORDYCA).
  AcceptTau accept_tau = AcceptTau::kReceived;
  double min_tau = 0.0;  // packets with tau below this are rejected (FORDYCA used 0.1)
  // Compare tau_s with the receiver's tau at the packet's resolution
  // (byte_s <= round(tau_own * 255)) instead of exactly (see the accept rule).
  bool stale_quantized = false;
  // Byte 5's encoding (TauEncoding): round(255 tau), floor(255 tau), or
  // FORDYCA's uint8(10 tau) read back as byte / 10 (robots/message.h); what
  // describe() writes and how accept() reads it.
  TauEncoding tau_encoding = TauEncoding::kRound;
  // any: integrate packets of every state; has_block: block claims only
  // (FORDYCA's receive path).
  AcceptStates accept_states = AcceptStates::kAny;
  ClaimLanding claims = ClaimLanding::kBelief;
  // false: a cell known only from a claim is sent as Unknown (never relayed).
  bool relay = true;
  // true: a HasBlock claim with entity 0 is a claim about block 0 (FORDYCA's
  // ids start at 0); false: it is malformed (waggle's ids start at 1, 0 = none).
  bool entity_zero_is_block = false;

  // The first field out of range (its [comm] key), or nothing.
  core::ParamCheck validate() const;
};

// What a policy is built with: its settings and where the nest is (the
// arena's, for the utility's distance term).
struct CommParams : CommSettings {
  double nest_x_m = 2.4;
  double nest_y_m = 6.0;
};

// Per-robot (or summed) counters of the robot side of communication.
struct CommCounters {
  std::uint64_t sent = 0;               // packets handed to the radio
  std::uint64_t refused_same_slot = 0;  // the port refused a second send in one slot
  std::uint64_t nothing_to_send = 0;    // send draw passed, but no cell to describe
  std::uint64_t received = 0;           // frames found in the inbox
  std::uint64_t discarded_receive = 0;  // frames dropped by a failed receive draw
  std::uint64_t integrated = 0;
  std::uint64_t rejected_stale = 0;
  std::uint64_t rejected_malformed = 0;
  std::uint64_t rejected_min_tau = 0;
  std::uint64_t rejected_state = 0;     // not a block claim, under AcceptStates::kHasBlock
  std::uint64_t rejected_filter = 0;    // refused by the controller's admits() (once counted as malformed)

  CommCounters& operator+=(const CommCounters& o);
  friend bool operator==(const CommCounters&, const CommCounters&) = default;
};

// Every CommCounters field in the order files list them (core/fields.h).
inline constexpr core::U64Field<CommCounters> kCommCounterFields[] = {
    {"sent", &CommCounters::sent, core::kInRunsCsv},
    {"refused_same_slot", &CommCounters::refused_same_slot},
    {"nothing_to_send", &CommCounters::nothing_to_send, core::kInRunsCsv},
    {"received", &CommCounters::received, core::kInRunsCsv},
    {"discarded_receive", &CommCounters::discarded_receive, core::kInRunsCsv},
    {"integrated", &CommCounters::integrated, core::kInRunsCsv},
    {"rejected_stale", &CommCounters::rejected_stale, core::kInRunsCsv},
    {"rejected_malformed", &CommCounters::rejected_malformed, core::kInRunsCsv},
    {"rejected_min_tau", &CommCounters::rejected_min_tau, core::kInRunsCsv},
    {"rejected_state", &CommCounters::rejected_state, core::kHashedIfNonZero},
    {"rejected_filter", &CommCounters::rejected_filter, core::kHashedIfNonZero | core::kInRunsCsv},
};
static_assert(std::size(kCommCounterFields) * sizeof(std::uint64_t) == sizeof(CommCounters),
              "every CommCounters field is listed in kCommCounterFields");

enum class Acceptance : std::uint8_t { kIntegrated, kStale, kMalformed, kMinTau, kState, kFiltered };

class CommPolicy {
 public:
  // `controller` (the paper's utility unless given) must outlive the policy.
  CommPolicy(const CommParams& params, const world::GridGeometry& grid,
             const Controller& controller = controller_named("utility"));

  const CommParams& params() const { return params_; }
  const world::GridGeometry& grid() const { return grid_; }
  const Controller& controller() const { return *controller_; }

  // The cell (index) to describe, or nullopt if there is nothing to send: the
  // controller's select().
  std::optional<int> select(BeliefGrid& belief, core::Rng& rng) const {
    return controller_->select(*this, belief, rng);
  }

  // The packet describing the robot's belief about cell `i`.
  Packet describe(const BeliefGrid& belief, int i) const;

  // Decodes, validates and applies one received frame.
  Acceptance receive(BeliefGrid& belief, std::span<const std::uint8_t> bytes) const;
  // Applies the accept rule to a decoded packet.
  Acceptance accept(BeliefGrid& belief, const Packet& p) const;

  // One tick of Algorithm 1: one receive draw for the whole inbox (integrate
  // every frame, or discard them all), then one send draw. Returns the frame to
  // broadcast, if any. Exactly two draws from `rng` per call, plus what the
  // controller's select() draws. With `verdicts`, it is cleared and given one
  // Acceptance per inbox frame in inbox order when the draw integrates them,
  // and left empty when it discards them (for recorders; results are the same).
  std::optional<net::Frame> step(BeliefGrid& belief, std::span<const net::Received> inbox, core::Rng& rng,
                                 CommCounters& counters, std::vector<Acceptance>* verdicts = nullptr) const;

  // 1 / distance (m) from cell i's centre to the nest centre.
  double inv_nest_distance(int i) const { return inv_dist_[static_cast<std::size_t>(i)]; }

 private:
  CommParams params_;
  world::GridGeometry grid_;
  const Controller* controller_;
  std::vector<double> inv_dist_;
  std::array<double, 256> tau_of_byte_{};
};

}  // namespace waggle::robots
