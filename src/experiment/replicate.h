#pragma once
// Replications: many runs of one or more scenarios on a Boost.Asio thread
// pool. Each run is pure and its seed is derived from (base seed, scenario
// name, run index), so results are identical, byte for byte, at any --jobs.
// Per-run outputs (series CSV, summary and timing JSON) and per-condition statistics
// (mean, sd, 95% Student-t interval of B, I and P) are written here.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/stats.h"
#include "experiment/runner.h"
#include "scenario/scenario.h"

namespace waggle::experiment {

// The seed of replication `index` of scenario `name` under `base_seed`.
std::uint64_t replication_seed(std::uint64_t base_seed, const std::string& name, int index);

struct RunSpec {
  std::size_t scenario = 0;  // index into the scenario list
  int index = 0;             // replication index, 0-based
  std::uint64_t seed = 0;
  std::string dir;           // where its outputs go ("" = not written)
};

struct RunRecord {
  RunSpec spec;
  RunResult result;
  bool complete = false;  // false: abandoned (interrupt) or never started
};

struct ExecuteOptions {
  int jobs = 1;
  // Called on the calling thread's behalf after each run, serialised (never
  // concurrently): (runs done, runs total). Used for progress lines.
  std::function<void(std::size_t, std::size_t)> on_run_done;
  // Called the same way, before on_run_done, with each finished run's record
  // (for a journal of finished runs). An exception it throws fails execute().
  std::function<void(const RunRecord&)> on_record;
  // Write per-run series.csv, timing.json and summary.json into spec.dir.
  bool write_run_files = true;
  // An interrupt: when it turns true, runs not started are skipped and runs in
  // flight are abandoned (their partial files removed); finished runs keep
  // their files. execute() then returns normally with those records
  // incomplete.
  const std::atomic<bool>* stop = nullptr;
  // > 0: every run carries the crowd probe with this radius (RunResult::crowd).
  double crowd_radius_m = 0.0;
};

// Every run of every scenario, in (scenario, index) order, outputs under
// out_dir/<scenario name>/run_<index>/ (when out_dir is not empty).
std::vector<RunSpec> plan_runs(const std::vector<scenario::Scenario>& scenarios, const std::filesystem::path& out_dir);

// Runs `specs` on `jobs` threads. Results come back in the order of `specs`.
// The first exception a run throws is rethrown after the pool drains. Without
// an interrupt every record is complete.
std::vector<RunRecord> execute(const std::vector<scenario::Scenario>& scenarios, const std::vector<RunSpec>& specs,
                               const ExecuteOptions& options);

// How many of `records` are complete (after an interrupt, fewer than all).
std::size_t complete_runs(const std::vector<RunRecord>& records);

struct ConditionStats {
  std::string name;
  std::string description;
  std::size_t runs = 0;
  core::Summary blocks;
  core::Summary inaccuracies;
  core::Summary performance;     // mean of per-run P (runs with I = 0 excluded)
  double ratio_of_means = 0.0;   // mean B / mean I, as the paper's Table 3 computes P
  // Per sampled interval: mean cumulative blocks and its 95% interval.
  std::vector<std::int64_t> ticks;
  std::vector<core::Summary> cum_blocks;
  robots::CommCounters comm_mean;  // mean per run (integer division), for tables
};

ConditionStats condition_stats(const scenario::Scenario& s, const std::vector<const RunResult*>& runs);
// One ConditionStats per scenario, from the records of execute().
std::vector<ConditionStats> condition_stats(const std::vector<scenario::Scenario>& scenarios,
                                            const std::vector<RunRecord>& records);

// A fingerprint of what a run computes: its resolved scenario and seed. A
// finished run's summary.json carries it, so a resumed sweep can tell its own
// outputs from those of a changed sweep file.
std::string run_fingerprint(const scenario::Scenario& s, std::uint64_t seed);

// Text of the per-run files.
std::string series_csv(const RunResult& r);
// summary.json: what the run computed, byte-identical for equal (scenario,
// seed) at any --jobs; its config holds the resolved keys (run.seed the base
// seed), "seed" the run's derived seed.
std::string run_summary_json(const scenario::Scenario& s, const RunSpec& spec, const RunResult& r);
// timing.json: wall time (the whole run, from building the world to tearing
// it down), events and robot ticks per second. Differs between runs.
std::string run_timing_json(const scenario::Scenario& s, const RunSpec& spec, const RunResult& r);

// Text of the per-condition files.
std::string conditions_csv(const std::vector<ConditionStats>& stats);
std::string conditions_markdown(const std::vector<ConditionStats>& stats);
// One line per run: scenario, index, seed, B, I, P, counters, hash.
std::string runs_csv(const std::vector<scenario::Scenario>& scenarios, const std::vector<RunRecord>& records);
// Per condition and interval: tick, mean cumulative blocks, CI.
std::string blocks_over_time_csv(const std::vector<ConditionStats>& stats);

}  // namespace waggle::experiment
