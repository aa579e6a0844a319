#pragma once
// Shared by the commands that run replications (run, paper, bench): loading
// scenario arguments (files or suites) with overrides, and progress lines;
// and by the two that show a run as it runs (view --live, emulate --view).

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <boost/program_options/options_description.hpp>
#include <boost/program_options/variables_map.hpp>

#include "experiment/runner.h"
#include "scenario/scenario.h"
#include "view/server.h"

namespace waggle::cli {

// Parses a command's `args` against `opts` and one hidden positional option
// `name` (`value` its type and storage) taking up to `max` words (-1: any
// number): the FILE, SCENARIO... or DIR of `waggle run`, `sweep`, `view` ...
boost::program_options::variables_map parse_with_positional(const std::vector<std::string>& args,
                                                            const boost::program_options::options_description& opts,
                                                            const char* name,
                                                            const boost::program_options::value_semantic* value,
                                                            int max);

// The overrides of a command that runs one scenario (view --live, emulate):
// its --ticks and --seed shorthands and its --set values, in that order.
std::vector<scenario::Override> ticks_seed_and_sets(const boost::program_options::variables_map& vm);

// Expands suites, loads each scenario, applies `overrides` (key=value) and
// finalises. Throws UsageError with the scenario error's message.
// Every scenario is loaded and finalised before any runs, so a bad second file
// stops the command before the first file's runs start.
// `reading` (`--reading NAME`, resolved by scenario::resolve_reading near the
// first path) is laid over every scenario after its file and before
// `overrides`; "" leaves each scenario under the reading its files name
// (scenario::apply_run_reading; base.ini names text).
std::vector<scenario::Scenario> load_scenarios(const std::vector<std::string>& paths,
                                                 const std::vector<scenario::Override>& overrides,
                                                 const std::string& reading = "");

// One key, one value on a command line: `--ticks 100 --set run.ticks=150`
// (or two --set of one key) is a UsageError naming both, rather than the last
// silently winning. load_scenarios() checks its overrides with it.
void check_each_key_once(const std::vector<scenario::Override>& overrides);

// The shorthand options shared by run and paper (--seed, --runs, --ticks,
// --channel, --pcap, --trace), as overrides labelled with the option, so a bad
// value is reported as that option's (`--seed -1` is refused like `seed = -1`).
void add_shorthand(std::vector<scenario::Override>& out, const std::string& option, const std::string& key,
                   const std::string& value);

// For a command that records its own command line (paper, crowd): the
// shorthands in `options` that were given (each of "runs", "ticks", "seed",
// for run.runs, run.ticks, run.seed), then --reading, then every --set, each
// added to `overrides` and, as typed, to `command`. Returns --reading's value
// ("" when not given: the files' own reading).
std::string take_run_options(const boost::program_options::variables_map& vm,
                             std::initializer_list<const char*> options, const std::vector<std::string>& sets,
                             std::vector<scenario::Override>& overrides, std::string& command);

// The folder name a reading's results go to by default: the preset's name, or
// a reading file's stem ("path/to/mine.ini" -> "mine").
std::string reading_folder_name(const std::string& reading);

// --max-memory: "8G", "512M", "64k", "1.5G" (powers of 1024), or "none". The
// default is 80% of the machine's physical memory.
std::uint64_t parse_memory_limit(const std::string& text);
std::uint64_t default_memory_limit();
std::string format_bytes(std::uint64_t bytes);
// Refuses (UsageError) when the runs that can be in memory at once, the
// `jobs` largest, would need more than `limit` bytes by estimate_run_bytes.
void check_memory(const std::vector<scenario::Scenario>& scenarios, int jobs, std::uint64_t limit);

// Progress on stderr: a rewritten line on a terminal, a plain log line at most
// every 10 s (and at the end) otherwise, nothing when quiet.
class Progress {
 public:
  // `already`: runs complete before this process started (a resumed paper),
  // counted in `done` but not in the rate the ETA is estimated from.
  Progress(std::string what, bool quiet, std::size_t already = 0);
  void update(std::size_t done, std::size_t total);

 private:
  std::string what_;
  bool quiet_;
  bool tty_;
  std::size_t already_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

std::string format_duration(double seconds);

// --quiet: informational log lines off (warnings and errors still print).
void quiet_logs();

// The options every command that runs replications shares (run, paper,
// sweep, crowd), declared once: --jobs, --max-memory, --reading, --quiet.
// `reading_help` says what a reading replaces in that command. --out and
// --force stay with each command: their defaults and what they replace differ.
void add_replication_options(boost::program_options::options_description& opts, const char* reading_help);
// --reading alone, for the commands that run one scenario (bench, view --live,
// emulate); `prefix` names the mode it applies to ("--live: ").
void add_reading_option(boost::program_options::options_description& opts, const char* prefix = "");
// --jobs, checked: 1..1024.
int jobs_option(const boost::program_options::variables_map& vm);
// --max-memory, or 80% of RAM.
std::uint64_t memory_limit_option(const boost::program_options::variables_map& vm);
// --reading, trimmed; "" when not given (the files' own reading).
std::string reading_option(const boost::program_options::variables_map& vm);

// A run shown as it runs (waggle view --live, waggle emulate --view): the
// run goes on a thread of its own, started once the page's server listens,
// recording into a live feed; the page is served until serve.stop (the
// interrupt flag), after the run's end too, so that a page opened later
// replays it from the start. When the run ends by itself, on_end is called
// on its thread, then "<who>: the run ended; ..." is printed and an
// interrupt from then on says notice_after_end instead of that the run is
// stopped.
struct LiveServing {
  std::string who;     // "waggle view", "waggle emulate": the lines' prefix
  double speed = 1.0;  // the run's pace, told to the page (view::live_message)
  // > 0: the run is paced here, on its recorded frames, at the feed's speed
  // (the page may pause, step and change it); 0: its driver paces it.
  std::int64_t pace_tick_ms = 0;
  view::ServeOptions serve;
  // Runs the run with `o` (the recording's sink, on_frame and stop set):
  // experiment::RunAbandoned when stopped, another exception when it fails.
  std::function<void(experiment::RunOptions& o)> run;
  std::function<void()> on_end;  // may be empty; must not throw
  const std::string_view* notice_after_end = nullptr;  // a constant
};
struct LiveOutcome {
  bool ended = false;  // the run ran to its end
  std::string error;   // the run failed: why ("" otherwise)
};
// Serves `live` with the run's options `o` (recording settings filled in);
// `halt` is set when the server stops, which ends a run still going (the
// run's stop flag; a driver may poll it too). Throws UsageError when the
// server cannot listen (the run never starts).
LiveOutcome serve_live(const LiveServing& live, experiment::RunOptions o, std::atomic<bool>& halt);

}  // namespace waggle::cli
