#include "cli/run_support.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include <unistd.h>

#include <boost/program_options.hpp>
#include <spdlog/spdlog.h>

#include "cli/command.h"
#include "cli/interrupt.h"
#include "core/text.h"
#include "experiment/output.h"
#include "experiment/runner.h"
#include "scenario/feasibility.h"

namespace waggle::cli {

namespace po = boost::program_options;

std::vector<scenario::Override> ticks_seed_and_sets(const po::variables_map& vm) {
  std::vector<scenario::Override> overrides;
  const std::vector<std::string> sets =
      vm.count("set") ? vm["set"].as<std::vector<std::string>>() : std::vector<std::string>{};
  std::string unused_command;
  take_run_options(vm, {"ticks", "seed"}, sets, overrides, unused_command);
  return overrides;
}

po::variables_map parse_with_positional(const std::vector<std::string>& args, const po::options_description& opts,
                                        const char* name, const po::value_semantic* value, int max) {
  po::options_description hidden;
  hidden.add_options()(name, value);
  po::options_description all;
  all.add(opts).add(hidden);
  po::positional_options_description pos;
  pos.add(name, max);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
  po::notify(vm);
  return vm;
}

void check_each_key_once(const std::vector<scenario::Override>& overrides) {
  std::map<std::string, std::string> seen;  // key -> as typed
  for (const scenario::Override& o : overrides) {
    const auto eq = o.assignment.find('=');
    if (eq == std::string::npos) continue;  // reported as malformed when applied
    const std::string key = core::trim(o.assignment.substr(0, eq));
    const std::string typed =
        o.where.empty() ? "--set " + o.assignment : o.where + " " + core::trim(o.assignment.substr(eq + 1));
    if (const auto [it, fresh] = seen.emplace(key, typed); !fresh) {
      throw UsageError(key + " is given twice on the command line (" + it->second + ", then " + typed +
                       "); give it once");
    }
  }
}

std::vector<scenario::Scenario> load_scenarios(const std::vector<std::string>& paths,
                                                 const std::vector<scenario::Override>& overrides,
                                                 const std::string& reading) {
  check_each_key_once(overrides);
  std::vector<scenario::Scenario> out;
  try {
    scenario::ReadingCache cache;
    const scenario::Reading* chosen = nullptr;
    if (!reading.empty()) {
      const std::string file = scenario::resolve_reading(reading, paths.empty() ? "" : paths.front());
      chosen = &cache.emplace(file, scenario::load_reading(file)).first->second;
    }
    for (const std::string& p : paths) {
      std::vector<std::string> members = scenario::suite_members(p);
      if (members.empty()) members.push_back(p);
      for (const std::string& m : members) {
        scenario::Scenario s = scenario::load_scenario(m);
        scenario::apply_run_reading(s, chosen, overrides, cache);
        scenario::finalize(s);
        for (const auto& other : out) {
          if (other.name == s.name) {
            throw scenario::ScenarioError(m + ": scenario name '" + s.name + "' is used twice (also by " +
                                            other.source + ")");
          }
        }
        out.push_back(std::move(s));
      }
    }
  } catch (const scenario::ScenarioError& e) {
    throw UsageError(e.what());
  }
  return out;
}

void add_shorthand(std::vector<scenario::Override>& out, const std::string& option, const std::string& key,
                   const std::string& value) {
  out.emplace_back(key + "=" + value, option);
}

std::string take_run_options(const boost::program_options::variables_map& vm,
                             std::initializer_list<const char*> options, const std::vector<std::string>& sets,
                             std::vector<scenario::Override>& overrides, std::string& command) {
  for (const std::string option : options) {
    if (!vm.count(option)) continue;
    const std::string value = core::trim(vm[option].as<std::string>());
    add_shorthand(overrides, "--" + option, "run." + option, value);
    command += " --" + option + " " + value;
  }
  const std::string reading = reading_option(vm);
  if (!reading.empty()) command += " --reading " + reading;
  for (const std::string& s : sets) command += " --set " + s;
  overrides.insert(overrides.end(), sets.begin(), sets.end());
  return reading;
}

std::string reading_folder_name(const std::string& reading) {
  const std::filesystem::path p(reading);
  return p.has_extension() || p.has_parent_path() ? p.stem().string() : reading;
}

std::uint64_t parse_memory_limit(const std::string& text) {
  const std::string t = core::trim(text);
  if (t == "none") return std::numeric_limits<std::uint64_t>::max();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  std::string unit = core::trim(end == nullptr ? "" : end);
  for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (unit.size() == 3 && unit.substr(1) == "IB") unit = unit.substr(0, 1);
  if (unit.size() == 2 && unit[1] == 'B') unit = unit.substr(0, 1);
  double scale = 0;
  if (unit.empty() || unit == "B") scale = 1;
  else if (unit == "K") scale = 1024.0;
  else if (unit == "M") scale = 1024.0 * 1024;
  else if (unit == "G") scale = 1024.0 * 1024 * 1024;
  else if (unit == "T") scale = 1024.0 * 1024 * 1024 * 1024;
  if (end == t.c_str() || errno == ERANGE || scale == 0 || !(v > 0) || !(v * scale < 1.8e19)) {
    throw UsageError("--max-memory " + scenario::excerpt(t) + ": expected a size such as 8G, 512M or none");
  }
  return static_cast<std::uint64_t>(v * scale);
}

std::uint64_t default_memory_limit() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return std::uint64_t{4} << 30;
  return static_cast<std::uint64_t>(static_cast<double>(pages) * static_cast<double>(page) * 0.8);
}

std::string format_bytes(std::uint64_t bytes) {
  char buf[32];
  const double b = static_cast<double>(bytes);
  if (b >= 1024.0 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.1f GiB", b / (1024.0 * 1024 * 1024));
  else if (b >= 1024.0 * 1024) std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
  else std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
  return buf;
}

void check_memory(const std::vector<scenario::Scenario>& scenarios, int jobs, std::uint64_t limit) {
  std::vector<std::pair<std::uint64_t, const scenario::Scenario*>> per_run;
  std::size_t total_runs = 0;
  for (const auto& s : scenarios) {
    per_run.emplace_back(scenario::estimate_run_bytes(s.model), &s);
    total_runs += static_cast<std::size_t>(s.runs);
  }
  std::sort(per_run.begin(), per_run.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  // The `jobs` largest runs may be in memory together.
  std::size_t slots = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, jobs)), total_runs);
  long double need = 0;
  for (const auto& [bytes, s] : per_run) {
    const std::size_t take = std::min<std::size_t>(slots, static_cast<std::size_t>(s->runs));
    need += static_cast<long double>(bytes) * static_cast<long double>(take);
    slots -= take;
    if (slots == 0) break;
  }
  if (need > static_cast<long double>(limit)) {
    const auto& [bytes, s] = per_run.front();
    throw UsageError((s->source.empty() ? s->name : s->source) + ": a run of '" + s->name + "' needs about " +
                     format_bytes(bytes) + " (" + std::to_string(s->model.robots.count) + " robots" +
                     ", a belief grid of " + std::to_string(static_cast<long long>(
                                                 std::ceil(s->model.arena.width_m / s->model.arena.cell_m - 1e-9) *
                                                 std::ceil(s->model.arena.height_m / s->model.arena.cell_m - 1e-9))) +
                     " cells each); the runs in memory at once would need " +
                     format_bytes(static_cast<std::uint64_t>(need)) + ", over the limit of " + format_bytes(limit) +
                     " (raise it with --max-memory, or lower --jobs)");
  }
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

Progress::Progress(std::string what, bool quiet, std::size_t already)
    : what_(std::move(what)),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) == 1),
      already_(already),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

void Progress::update(std::size_t done, std::size_t total) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::size_t made = done > already_ ? done - already_ : 0;  // by this process
  const double eta = made > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(made) : 0.0;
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

namespace {

constexpr const char* kReadingHelp =
    "an overlay scenarios/readings/NAME.ini (spec, text, fordyca, or a file) laid over every scenario after its "
    "files, before --set, in place of the reading the files name (scenarios/base.ini: text)";

}  // namespace

void add_reading_option(boost::program_options::options_description& opts, const char* prefix) {
  opts.add_options()("reading", po::value<std::string>()->value_name("NAME"),
                     (std::string(prefix) + kReadingHelp).c_str());
}

void add_replication_options(boost::program_options::options_description& opts, const char* reading_help) {
  namespace po = boost::program_options;
  opts.add_options()
      ("jobs,j", po::value<int>()->default_value(1)->value_name("N"), "runs in parallel")
      ("max-memory", po::value<std::string>()->value_name("SIZE"),
       "refuse runs whose estimated memory (all jobs together) exceeds SIZE, e.g. 16G (default: 80% of RAM)")
      ("reading", po::value<std::string>()->value_name("NAME"),
       (std::string(kReadingHelp) + (reading_help[0] == '\0' ? "" : "; ") + reading_help).c_str())
      ("quiet,q", "no progress output and no informational log lines");
}

int jobs_option(const boost::program_options::variables_map& vm) {
  const int jobs = vm["jobs"].as<int>();
  if (jobs < 1 || jobs > 1024) throw UsageError("--jobs must be in 1..1024");
  return jobs;
}

std::uint64_t memory_limit_option(const boost::program_options::variables_map& vm) {
  return vm.count("max-memory") ? parse_memory_limit(vm["max-memory"].as<std::string>()) : default_memory_limit();
}

std::string reading_option(const boost::program_options::variables_map& vm) {
  return vm.count("reading") ? core::trim(vm["reading"].as<std::string>()) : "";
}

LiveOutcome serve_live(const LiveServing& live, experiment::RunOptions o, std::atomic<bool>& halt) {
  view::Feed feed = view::Feed::live(live.speed);
  LiveOutcome out;
  std::mutex m;
  std::string url;
  o.stop = &halt;
  o.record_sink = [&feed](std::string_view bytes) { feed.append(bytes); };
  if (live.pace_tick_ms > 0) {
    // Frame T is let through no earlier than T ticks of simulated time,
    // divided by the speed, after the (resumed) start; a pause holds the
    // run here, a step lets one frame through.
    o.on_frame = [&feed, &halt, tick_ms = live.pace_tick_ms, origin = std::chrono::steady_clock::now(),
                  origin_tick = std::int64_t{0}, origin_speed = feed.speed()](std::int64_t ticks_done) mutable {
      while (!halt.load()) {
        if (feed.paused()) {
          if (feed.take_step()) break;
          feed.wait_command(100);
          origin = std::chrono::steady_clock::now();
          origin_tick = ticks_done;
          continue;
        }
        const double v = feed.speed();
        if (v != origin_speed) {
          origin = std::chrono::steady_clock::now();
          origin_tick = ticks_done;
          origin_speed = v;
        }
        const auto due = origin + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(static_cast<double>(ticks_done - origin_tick) *
                                                                    static_cast<double>(tick_ms) / 1000.0 / v));
        const auto now = std::chrono::steady_clock::now();
        if (now >= due) break;
        feed.wait_command(static_cast<int>(std::min<std::int64_t>(
            100, std::chrono::duration_cast<std::chrono::milliseconds>(due - now).count() + 1)));
      }
    };
  }
  std::thread sim;
  const auto run = [&] {
    bool ended = false;
    try {
      live.run(o);
      ended = true;
    } catch (const experiment::RunAbandoned&) {
    } catch (const std::exception& e) {
      const std::lock_guard lock(m);
      out.error = e.what();
    }
    feed.finish();
    if (!ended) return;
    if (live.on_end) live.on_end();
    {
      const std::lock_guard lock(m);
      out.ended = true;
      std::cout << live.who << ": the run ended; the page stays served at " << url << " (Ctrl-C to stop)"
                << std::endl;
    }
    if (live.notice_after_end != nullptr) (void)install_interrupt_handler(live.notice_after_end);
  };
  view::ServeOptions so = live.serve;
  so.on_listening = [&](const std::string& at) {
    {
      const std::lock_guard lock(m);
      url = at;
    }
    if (live.serve.on_listening) live.serve.on_listening(at);
    sim = std::thread(run);
  };
  try {
    view::serve(feed, so);
  } catch (const std::runtime_error& e) {
    halt = true;
    if (sim.joinable()) sim.join();
    throw UsageError(e.what());
  }
  halt = true;
  if (sim.joinable()) sim.join();
  return out;
}

}  // namespace waggle::cli
