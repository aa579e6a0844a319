#include "cli/run_support.h"

#include <cstdio>
#include <iostream>

#include <unistd.h>

#include <spdlog/spdlog.h>

#include "cli/command.h"

namespace waggle::cli {

std::vector<experiment::Scenario> load_scenarios(const std::vector<std::string>& paths,
                                                 const std::vector<std::string>& overrides) {
  std::vector<experiment::Scenario> out;
  try {
    for (const std::string& p : paths) {
      std::vector<std::string> members = experiment::suite_members(p);
      if (members.empty()) members.push_back(p);
      for (const std::string& m : members) {
        experiment::Scenario s = experiment::load_scenario(m);
        experiment::apply_overrides(s, overrides);
        experiment::finalize(s);
        for (const auto& other : out) {
          if (other.name == s.name) {
            throw experiment::ScenarioError(m + ": scenario name '" + s.name + "' is used twice (also by " +
                                            other.source + ")");
          }
        }
        out.push_back(std::move(s));
      }
    }
  } catch (const experiment::ScenarioError& e) {
    throw UsageError(e.what());
  }
  return out;
}

std::string format_duration(double seconds) {
  if (seconds < 0) seconds = 0;
  const auto s = static_cast<long long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm%02llds", s / 3600, (s / 60) % 60, s % 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%llds", s);
  }
  return buf;
}

void quiet_logs() {
  if (spdlog::get_level() < spdlog::level::warn) spdlog::set_level(spdlog::level::warn);
}

Progress::Progress(std::string what, bool quiet)
    : what_(std::move(what)),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

void Progress::update(std::size_t done, std::size_t total) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = done > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
  const bool last = done == total;
  if (!tty_ && !last && now - last_print_ < std::chrono::seconds(10)) return;
  last_print_ = now;
  char line[160];
  std::snprintf(line, sizeof line, "%s: %zu/%zu runs, elapsed %s, ETA %s", what_.c_str(), done, total,
                format_duration(elapsed).c_str(), format_duration(eta).c_str());
  if (tty_) {
    std::cerr << "\r" << line << "\033[K" << (last ? "\n" : "") << std::flush;
  } else {
    std::cerr << line << "\n";
  }
}

}  // namespace waggle::cli
