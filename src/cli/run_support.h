#pragma once
// Shared by the commands that run replications (run, paper, bench): loading
// scenario arguments (files or suites) with overrides, and progress lines.

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

#include "experiment/scenario.h"

namespace waggle::cli {

// Expands suites, loads each scenario, applies `overrides` (key=value) and
// finalises. Throws UsageError with the scenario error's message.
std::vector<experiment::Scenario> load_scenarios(const std::vector<std::string>& paths,
                                                 const std::vector<std::string>& overrides);

// Progress on stderr: a rewritten line on a terminal, a plain log line at most
// every 10 s (and at the end) otherwise, nothing when quiet.
class Progress {
 public:
  Progress(std::string what, bool quiet);
  void update(std::size_t done, std::size_t total);

 private:
  std::string what_;
  bool quiet_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

std::string format_duration(double seconds);

// --quiet: informational log lines off (warnings and errors still print).
void quiet_logs();

}  // namespace waggle::cli
