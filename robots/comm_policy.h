#pragma once
// CommPolicy: what a robot says and what it believes of what it hears (the
// paper's Algorithm 1), separate from the foraging state machine.
//
// One CommPolicy serves every robot of a run: it holds only the parameters and
// a per-cell table of 1 / (distance from the cell centre to the nest centre);
// each robot passes its own belief grid, random stream and counters. Immutable
// after construction, so it may be shared read-only.
//
// Selections (which cell a robot describes when it sends):
//   kUtility: among cells believed HasBlock, the one maximising
//             num / dist * tau (num = 1, one block per cell; dist in metres from
//             the cell centre to the nest centre); ties go to the lower cell
//             index. No believed block: nothing to send.
//   kRandom:  a uniformly random cell of the whole grid, whatever its state
//             (the paper's RCS); an Unknown cell goes out as state 1, tau 0.
//   kFordyca: the selection exactly as FORDYCA's communication_subsystem
//             computes it, for testing whether it explains the paper's
//             near-identical utility sets. Its cell value is
//               int((1 / ((((i - nx) ^ 2) + ((j - ny) ^ 2)) ^ (1 / 2))) * count * tau)
//             in C++ int arithmetic: `^` is XOR, 1 / 2 == 0, so the "square
//             root" is XOR 0, and 1 / d is integer division, non-zero only for
//             d = +-1; (nx, ny) is the nest centre in metres truncated to int
//             and used as a cell index, as there. A cell wins only with value
//             > 0, i.e. d = 1 and tau >= 1, which never holds after a tick's
//             decay, so the choice stays at the initial cell (0, 0). Where
//             FORDYCA divides by zero (d = 0, undefined behaviour there) the
//             value is taken as 0. Receivers in this mode also apply FORDYCA's
//             validate_messages filter (X = 0 or Y = 0 is dropped, counted as
//             malformed), so in effect nothing is integrated.
//
// Accept rule, for a packet about cell c with pheromone tau_s (the byte decoded
// by the run's tau_encoding: byte / 255, or byte / 10 for tenths):
//   malformed: fails decode (state, reserved byte), cell outside the grid, or
//              HasBlock with entity 0;
//   state:     block_claims_only (FORDYCA's receive path, which keeps only
//              state > 2) and the packet is not HasBlock;
//   min_tau:   tau_s < min_tau;
//   stale:     tau_s <= tau_own(c) (ties reject; Unknown has tau 0). Note the
//              rounding: a sender's tau within two ticks of an observation
//              (>= 254.5 / 255) goes out as 1.0 and beats any receiver's own
//              decayed tau, so two robots in range can refresh a belief to 1.0
//              back and forth. Option stale_quantized compares in bytes
//              (byte_s <= round(255 tau_own)), which removes that refresh;
//
//   else accepted as the robot's own observation: state, block id, and
//   tau = min(tau_s, 1) (accept_tau = received) or 1 (reset).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/rng.h"
#include "net/packet.h"
#include "net/radio_port.h"
#include "robots/belief_grid.h"

namespace waggle::robots {

enum class Selection { kUtility, kRandom, kFordyca };

struct CommParams {
  Selection selection = Selection::kUtility;
  double beta_send = 0.9;
  double beta_receive = 0.9;
  bool accept_tau_reset = false;
  double min_tau = 0.0;
  // Compare tau_s with the receiver's tau at the packet's resolution
  // (byte_s <= round(tau_own * 255)) instead of exactly (see the accept rule).
  bool stale_quantized = false;
  // Byte 5's encoding (net::TauEncoding): what describe() writes and how
  // accept() reads it.
  net::TauEncoding tau_encoding = net::TauEncoding::kRound;
  // Integrate HasBlock packets only (comm.accept_states = has_block).
  bool block_claims_only = false;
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
  std::uint64_t rejected_state = 0;     // not a block claim, under block_claims_only

  CommCounters& operator+=(const CommCounters& o);
  friend bool operator==(const CommCounters&, const CommCounters&) = default;
};

enum class Acceptance : std::uint8_t { kIntegrated, kStale, kMalformed, kMinTau, kState };

class CommPolicy {
 public:
  CommPolicy(const CommParams& params, const world::GridGeometry& grid);

  const CommParams& params() const { return params_; }

  // The cell (index) to describe, or nullopt if there is nothing to send.
  // Draws from `rng` only for kRandom.
  std::optional<int> select(BeliefGrid& belief, core::Rng& rng) const;

  // The packet describing the robot's belief about cell `i`.
  net::Packet describe(const BeliefGrid& belief, int i) const;

  // Decodes, validates and applies one received frame.
  Acceptance receive(BeliefGrid& belief, std::span<const std::uint8_t> bytes) const;
  // Applies the accept rule to a decoded packet.
  Acceptance accept(BeliefGrid& belief, const net::Packet& p) const;

  // One tick of Algorithm 1: one receive draw for the whole inbox (integrate
  // every frame, or discard them all), then one send draw. Returns the frame to
  // broadcast, if any. Exactly two draws from `rng` per call (plus one for a
  // kRandom selection).
  std::optional<net::Frame> step(BeliefGrid& belief, std::span<const net::Received> inbox, core::Rng& rng,
                                 CommCounters& counters) const;

  // 1 / distance (m) from cell i's centre to the nest centre.
  double inv_nest_distance(int i) const { return inv_dist_[static_cast<std::size_t>(i)]; }

 private:
  std::optional<int> select_fordyca(BeliefGrid& belief) const;

  CommParams params_;
  world::GridGeometry grid_;
  std::vector<double> inv_dist_;
  std::array<double, 256> tau_of_byte_{};
};

}  // namespace waggle::robots
