#pragma once
// Shared by the commands that run replications (run, paper, bench): loading
// scenario arguments (files or suites) with overrides, and progress lines.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include <boost/program_options/variables_map.hpp>

#include "experiment/scenario.h"

namespace waggle::cli {

// Expands suites, loads each scenario, applies `overrides` (key=value) and
// finalises. Throws UsageError with the scenario error's message.
// Every scenario is loaded and finalised before any runs, so a bad second file
// stops the command before the first file's runs start.
// `reading` ("" = none) names an overlay (`--reading NAME`, resolved by
// experiment::resolve_reading near the first path), applied to every scenario
// after its file and before `overrides`.
std::vector<experiment::Scenario> load_scenarios(const std::vector<std::string>& paths,
                                                 const std::vector<experiment::Override>& overrides,
                                                 const std::string& reading = "");

// The shorthand options shared by run and paper (--seed, --runs, --ticks,
// --channel, --pcap, --trace), as overrides labelled with the option, so a bad
// value is reported as that option's (`--seed -1` is refused like `seed = -1`).
void add_shorthand(std::vector<experiment::Override>& out, const std::string& option, const std::string& key,
                   const std::string& value);

// For a command that records its own command line (paper, crowd): the
// shorthands in `options` that were given (each of "runs", "ticks", "seed",
// for run.runs, run.ticks, run.seed), then --reading, then every --set, each
// added to `overrides` and, as typed, to `command`. Returns the reading:
// `default_reading` when --reading is not given ("" = none; a default is
// written into `command` too, so the line stays true if the default changes).
std::string take_run_options(const boost::program_options::variables_map& vm,
                             std::initializer_list<const char*> options, const std::vector<std::string>& sets,
                             std::vector<experiment::Override>& overrides, std::string& command,
                             const std::string& default_reading = "");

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
void check_memory(const std::vector<experiment::Scenario>& scenarios, int jobs, std::uint64_t limit);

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

}  // namespace waggle::cli
