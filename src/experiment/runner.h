#pragma once
// run_once: one simulated run of a ModelConfig, from the initial placement to
// the last tick, returning its metrics. Pure: no globals, no static mutable
// state; everything a run uses (kernel, world, radio, robots, random streams)
// is made inside the call, so runs may go in parallel on threads and a seed
// gives the same result at any thread count.
//
// Timeline: tick k (k = 0 .. ticks-1) runs at k * tick_ms. In sync mode one
// kTick event per tick updates the radio positions, then every robot in id
// order (perception, communication, motion). In async mode each robot has its
// own kTick event at k * tick_ms + phase, with a phase uniform in [0, tick_ms)
// drawn from the stream "run.phase" (index = robot id); its radio position is
// updated after its move. A kSample event closes each interval of
// sample_every_ticks ticks at (n * sample_every_ticks) * tick_ms - 1 ns, after
// every robot tick of that interval; a last partial interval is closed at the
// end. Frames still in flight at the end are not counted as delivered.

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <functional>
#include <iterator>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/fields.h"
#include "experiment/crowd.h"
#include "experiment/interval.h"
#include "net/driver.h"
#include "net/medium_counters.h"
#include "robots/comm_policy.h"
#include "robots/forager.h"
#include "scenario/config.h"

namespace waggle::experiment {

struct RunOptions {
  std::string pcap_path;   // empty: no pcap
  std::string trace_path;  // empty: no link-verdict CSV
  // Called after each sampled interval with (ticks done, ticks in the run).
  std::function<void(std::int64_t, std::int64_t)> progress;
  // When set and true (an interrupt), the run stops at its next tick and
  // run_once throws RunAbandoned; its partial trace and pcap files are removed.
  const std::atomic<bool>* stop = nullptr;
  // > 0: run the crowd probe (experiment/crowd.h) with this radius (m) and
  // fill RunResult::crowd. Sync mode only. Results are unchanged by it.
  double crowd_radius_m = 0.0;
  // Sync mode: coalesce per-link deliveries into one kernel event per tick
  // window (net::Medium::coalesce_deliveries). Results are unchanged by it
  // (tests/experiment compare both ways); only events_executed falls.
  bool coalesce_deliveries = true;
  // Non-empty: record the run to this file (experiment/recorder.h) every
  // `record_every` ticks, with the beliefs of the robots `record_beliefs`
  // lists (empty: none; scenario::check_belief_robots' rules).
  // Results are unchanged by it.
  std::string record_path;
  int record_every = 5;
  std::vector<int> record_beliefs;
  // Without record_path: the recording's bytes go to this sink as they are
  // final (a live view), and on_frame is called after each recorded frame's
  // snapshot with its ticks done (where a live view paces the run).
  std::function<void(std::string_view)> record_sink;
  std::function<void(std::int64_t)> on_frame;
  // Not null: this driver joins the radio and runs the kernel (waggle
  // emulate; net/driver.h). The run then has a medium even when its robots
  // are silent (their nodes are not on it), and deliveries are not coalesced
  // (a driver's nodes send off the tick boundaries).
  net::RunDriver* driver = nullptr;
  // run.threads > 1: below twice this many robots a tick senses and decides
  // on the calling thread alone. A thread's share is then too small to pay
  // for handing it over and for moving the robots' data between cores: on a
  // 2-core machine two threads were no faster up to about 3,000 robots, and
  // results/bench/speed.csv has them 1.97x faster at 10,000 (set 9 under
  // run.update = two_phase, 1,000 ticks: 18.55 s against 9.433 s; cases
  // set9_10000_two_phase_t1 and _t2, `waggle bench --threads 2`). Results do
  // not depend on it (tests set 1 to split even a small swarm).
  int min_robots_per_thread = 2048;
};

// A run stopped through RunOptions::stop before its last tick.
struct RunAbandoned : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The robots' counters whose change over an interval is a series column:
// (IntervalRow field, CommCounters field).
inline constexpr std::pair<std::uint64_t IntervalRow::*, std::uint64_t robots::CommCounters::*>
    kIntervalCommDeltas[] = {
        {&IntervalRow::sent, &robots::CommCounters::sent},
        {&IntervalRow::nothing_to_send, &robots::CommCounters::nothing_to_send},
        {&IntervalRow::discarded_receive, &robots::CommCounters::discarded_receive},
        {&IntervalRow::integrated, &robots::CommCounters::integrated},
        {&IntervalRow::rejected_stale, &robots::CommCounters::rejected_stale},
        {&IntervalRow::rejected_malformed, &robots::CommCounters::rejected_malformed},
        {&IntervalRow::rejected_min_tau, &robots::CommCounters::rejected_min_tau},
};

struct RunResult {
  std::uint64_t blocks = 0;        // B: blocks delivered to the nest
  std::uint64_t inaccuracies = 0;  // I
  double performance = 0.0;        // P = B / I; NaN when I == 0
  std::vector<IntervalRow> series;
  robots::CommCounters comm;       // robot side, whole run
  robots::TripCounters trips;      // trip diagnostics, whole run (not hashed)
  net::MediumCounters medium;      // radio side, whole run (all zero without communication)
  std::uint64_t events_executed = 0;
  std::uint64_t robot_ticks = 0;
  double wall_seconds = 0.0;      // the whole run_once call: building, running, tearing down
  double setup_seconds = 0.0;     // of which building, up to the first event
  // FNV-1a over B, I, every series row and the counters: equal for equal
  // outcomes, for determinism tests. Excludes wall time.
  std::uint64_t hash = 0;
  // One row per sampled interval when RunOptions::crowd_radius_m > 0 (not
  // part of the hash).
  std::vector<CrowdRow> crowd;
};

// Runs `config` once with seed config.run.seed. Throws std::invalid_argument
// for a configuration the world, radio or channel refuses (e.g. a grid over
// 256 cells a side, a bad channel spec), and std::runtime_error for trace I/O.
RunResult run_once(const scenario::ModelConfig& config, const RunOptions& options = {});

}  // namespace waggle::experiment
