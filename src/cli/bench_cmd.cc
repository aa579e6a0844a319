// waggle bench: speed of a fixed paper condition (set 9, the busiest talker),
// on one thread, against the radio-free `silent` condition run in the same
// process as a baseline. `--scale` times both at several swarm sizes at the
// paper's density, each size in a child process of its own so that its peak
// memory is its own. `--threads N` times one condition under the two-phase
// update on 1 and on N threads at those sizes.
// About 400 lines: the three modes share the row timer and the table printer.

#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <boost/program_options.hpp>

#include "cli/command.h"
#include "cli/run_support.h"
#include "experiment/output.h"
#include "experiment/replicate.h"
#include "experiment/runner.h"
#include "scenario/config.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
using namespace experiment;
using namespace scenario;

struct Timing {
  double median_wall = 0.0;
  double median_setup = 0.0;
  double robot_ticks_per_s = 0.0;
  double events_per_s = 0.0;
  std::uint64_t events_per_run = 0;
};

Timing time_runs(const Scenario& s, int runs) {
  std::vector<double> walls, setups;
  double robot_ticks = 0, events = 0, wall_sum = 0;
  std::uint64_t events_last = 0;
  for (int i = 0; i < runs; ++i) {
    ModelConfig cfg = s.model;
    cfg.run.seed = replication_seed(s.model.run.seed, s.name, i);
    const RunResult r = run_once(cfg);
    walls.push_back(r.wall_seconds);
    setups.push_back(r.setup_seconds);
    wall_sum += r.wall_seconds;
    robot_ticks += static_cast<double>(r.robot_ticks);
    events += static_cast<double>(r.events_executed);
    events_last = r.events_executed;
  }
  std::sort(walls.begin(), walls.end());
  std::sort(setups.begin(), setups.end());
  Timing t;
  t.median_wall = walls[walls.size() / 2];
  t.median_setup = setups[setups.size() / 2];
  t.robot_ticks_per_s = robot_ticks / wall_sum;
  t.events_per_s = events / wall_sum;
  t.events_per_run = events_last;
  return t;
}

// The condition's own arena (base.ini's: 24 x 12 m for 128 robots, 0.44
// robots per m^2) scaled to `robots` at the same density: lengths by
// sqrt(robots / its robots), cells kept, or coarsened in steps of 0.1 m until
// the arena is at most 256 cells wide (the packet's limit), the arena a
// whole number of cells, and blocks at the condition's share of source cells
// holding one (75 of 672 in base.ini), at most 255. Nest, source and start
// region keep their places relative to the arena.
struct Scaled {
  int robots = 0;
  double width = 0, height = 0, cell = 0;
  int blocks = 0;
  std::vector<Override> keys;
};

Scaled scaled_arena(const scenario::ModelConfig& base, int robots) {
  const world::ArenaParams& b = base.arena;
  const RobotConfig& br = base.robots;
  Scaled a;
  a.robots = robots;
  const double k = std::sqrt(static_cast<double>(robots) / static_cast<double>(br.count));
  const double w = b.width_m * k;
  a.cell = b.cell_m;
  for (int tenths = static_cast<int>(std::lround(b.cell_m * 10.0)) + 1; w / a.cell > 256.0; ++tenths)
    a.cell = 0.1 * tenths;
  const auto cells_w = static_cast<int>(std::lround(w / a.cell));
  const auto cells_h = static_cast<int>(std::floor(cells_w * b.height_m / b.width_m + 1e-9));
  a.width = cells_w * a.cell;
  a.height = cells_h * a.cell;
  const double sx = a.width / b.width_m, sy = a.height / b.height_m;
  const auto source_cells = [](double w_m, double h_m, double cell) {
    return std::floor(w_m / cell + 1e-9) * std::floor(h_m / cell + 1e-9);
  };
  const double src_w = b.source_x1_m - b.source_x0_m, src_h = b.source_y1_m - b.source_y0_m;
  const double share = b.blocks / source_cells(src_w, src_h, b.cell_m);
  // A block's id is one byte of the packet: at most 255 blocks.
  a.blocks = std::clamp(static_cast<int>(std::lround(source_cells(src_w * sx, src_h * sy, a.cell) * share)), 1,
                        world::kMaxBlocks);
  auto key = [&a](const char* name, double v) {
    std::ostringstream os;
    os.precision(12);
    os << name << '=' << v;
    a.keys.emplace_back(os.str(), "--scale");
  };
  key("arena.width", a.width);
  key("arena.height", a.height);
  key("arena.cell", a.cell);
  key("arena.nest_center_x", b.nest_center_x_m * sx);
  key("arena.nest_center_y", b.nest_center_y_m * sy);
  key("arena.nest_width", b.nest_width_m * sx);
  key("arena.nest_height", b.nest_height_m * sy);
  key("arena.source_x0", b.source_x0_m * sx);
  key("arena.source_x1", b.source_x1_m * sx);
  key("arena.source_y0", b.source_y0_m * sy);
  key("arena.source_y1", b.source_y1_m * sy);
  key("arena.blocks", a.blocks);
  key("robots.count", robots);
  key("robots.start_x0", br.start_x0_m * sx);
  key("robots.start_x1", br.start_x1_m * sx);
  key("robots.start_y0", br.start_y0_m * sy);
  key("robots.start_y1", br.start_y1_m * sy);
  return a;
}

// What a child process sends back: its timing and its peak resident memory.
struct ScaleReport {
  Timing timing;
  double peak_rss_mb = 0;
  char error[240] = {};
};

// Runs `runs` runs of `file` scaled to `a` in a child process.
ScaleReport time_in_child(const std::string& file, const Scaled& a, const std::vector<Override>& base, int runs,
                          const std::string& reading) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("bench: pipe: ") + std::strerror(errno));
  std::cout.flush();
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("bench: fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(fds[0]);
    ScaleReport r;
    try {
      std::vector<Override> keys = base;
      keys.insert(keys.end(), a.keys.begin(), a.keys.end());
      const auto sc = load_scenarios({file}, keys, reading);
      r.timing = time_runs(sc[0], runs);
      rusage u{};
      ::getrusage(RUSAGE_SELF, &u);
      r.peak_rss_mb = static_cast<double>(u.ru_maxrss) / 1024.0;
    } catch (const std::exception& e) {
      std::snprintf(r.error, sizeof r.error, "%s", e.what());
    }
    const ssize_t n = ::write(fds[1], &r, sizeof r);
    ::_exit(n == static_cast<ssize_t>(sizeof r) ? 0 : 1);
  }
  ::close(fds[1]);
  ScaleReport r;
  std::size_t got = 0;
  while (got < sizeof r) {
    const ssize_t n = ::read(fds[0], reinterpret_cast<char*>(&r) + got, sizeof r - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (got != sizeof r || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("bench --scale: the run of " + std::to_string(a.robots) + " robots failed" +
                             (WIFSIGNALED(status) ? " (signal " + std::to_string(WTERMSIG(status)) + ")" : ""));
  }
  if (r.error[0] != '\0') throw std::runtime_error(std::string("bench --scale: ") + r.error);
  return r;
}

std::vector<int> parse_counts(const std::string& text) {
  std::vector<int> counts;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    int n = 0;
    try {
      n = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || n < 1 || n > 100000) {
      throw UsageError("--counts: '" + item + "' is not a robot count in 1..100000");
    }
    counts.push_back(n);
  }
  if (counts.empty()) throw UsageError("--counts: give at least one robot count");
  return counts;
}

// One line of the scale table and of `--record`'s speed.csv.
struct SpeedRow {
  std::string case_name, condition, reading;
  Scaled arena;
  long long ticks = 0;
  int runs = 0;
  ScaleReport report;
  double cost_vs_first = 1.0;
};

// ARGoS (the paper's platform) ran 128 foot-bots with range-and-bearing at
// 5.0 k robot-steps/s on the 2-core machine the README's table was made on.
constexpr double kArgosRobotStepsPerS = 5000.0;

// A reading as the tables print it: spec, the files' settings with no overlay,
// is "files" (in the CSVs) or "(files)" (on screen), the name of every earlier table.
std::string reading_label(const std::string& reading, bool screen) {
  if (reading.empty() || reading == "spec") return screen ? "(files)" : "files";
  return reading;
}

void print_header() {
  std::printf("%-14s %-8s %7s %16s %5s %6s %8s %10s %11s %13s %11s %8s %8s\n", "case", "reading", "robots", "arena m",
              "cell", "blocks", "setup s", "wall/run s", "per 50k s", "robot-ticks/s", "events/s", "peak MB",
              "cost/1st");
}

void print_row(const SpeedRow& r) {
  {
    char arena[32];
    std::snprintf(arena, sizeof arena, "%.1f x %.1f", r.arena.width, r.arena.height);
    const Timing& t = r.report.timing;
    std::printf("%-14s %-8s %7d %16s %5.1f %6d %8.3f %10.3f %11.3f %13.3e %11.3e %8.1f %8.2f\n", r.case_name.c_str(),
                reading_label(r.reading, true).c_str(), r.arena.robots, arena, r.arena.cell, r.arena.blocks,
                t.median_setup, t.median_wall, t.median_wall * 50'000.0 / static_cast<double>(r.ticks),
                t.robot_ticks_per_s, t.events_per_s, r.report.peak_rss_mb, r.cost_vs_first);
  }
  std::fflush(stdout);
}

std::string stem_of(const std::string& file) { return std::filesystem::path(file).stem().string(); }

// One timed row: `file` with `keys` in the paper's arena scaled to `robots`,
// `runs` runs in a child process.
SpeedRow timed_row(const std::string& case_name, const std::string& file, int robots,
                   const std::vector<Override>& keys, const std::string& reading, int runs) {
  SpeedRow r;
  r.condition = stem_of(file);
  r.case_name = case_name;
  const Scenario loaded = load_scenarios({file}, keys, reading)[0];
  r.reading = loaded.reading;  // what it runs under: --reading, else the files' own
  r.arena = scaled_arena(loaded.model, robots);
  r.ticks = static_cast<long long>(loaded.model.run.ticks);
  r.runs = runs;
  r.report = time_in_child(file, r.arena, keys, runs, reading);
  return r;
}

// The scale rows of `file`: each count in a child, cost against the first.
void scale_rows(const std::string& file, const std::vector<int>& counts, const std::vector<Override>& base, int runs,
                const std::string& reading, std::vector<SpeedRow>& out) {
  double first_cost = 0.0;
  for (int n : counts) {
    SpeedRow r = timed_row(stem_of(file) + "_" + std::to_string(n), file, n, base, reading, runs);
    const double cost = 1.0 / r.report.timing.robot_ticks_per_s;  // seconds per robot-tick
    if (first_cost == 0.0) first_cost = cost;
    r.cost_vs_first = cost / first_cost;
    out.push_back(r);
    print_row(r);
  }
}

std::string speed_csv(const std::vector<SpeedRow>& rows) {
  std::ostringstream os;
  os << "case,condition,reading,robots,arena_width_m,arena_height_m,cell_m,blocks,ticks,runs,setup_s,wall_s,"
        "per_50k_s,robot_ticks_per_s,events_per_s,peak_mb,cost_vs_first,vs_argos\n";
  char buf[512];
  for (const SpeedRow& r : rows) {
    const Timing& t = r.report.timing;
    std::snprintf(buf, sizeof buf, "%s,%s,%s,%d,%.6g,%.6g,%.6g,%d,%lld,%d,%.4g,%.4g,%.4g,%.4g,%.4g,%.4g,%.3g,%.4g\n",
                  r.case_name.c_str(), r.condition.c_str(), reading_label(r.reading, false).c_str(),
                  r.arena.robots, r.arena.width, r.arena.height, r.arena.cell, r.arena.blocks, r.ticks, r.runs,
                  t.median_setup, t.median_wall, t.median_wall * 50'000.0 / static_cast<double>(r.ticks),
                  t.robot_ticks_per_s, t.events_per_s, r.report.peak_rss_mb, r.cost_vs_first,
                  t.robot_ticks_per_s / kArgosRobotStepsPerS);
    os << buf;
  }
  return os.str();
}

// --instructions: instructions executed (valgrind's callgrind, which counts
// them exactly and the same on a busy machine as on an idle one) per
// robot-tick, for fixed short workloads. Each case is run as `waggle run` to
// two tick counts under callgrind; the difference of the two totals, over
// the robot-ticks between them, leaves set-up, start-up and output out.
struct InstrCase {
  std::string name, file, reading;
};

// Runs `exe run FILE ... --ticks T` under callgrind; its total instruction count.
std::uint64_t callgrind_total(const std::string& exe, const InstrCase& c, long long ticks,
                              const std::vector<std::string>& sets) {
  std::string dir_template = (std::filesystem::temp_directory_path() / "waggle-instr-XXXXXX").string();
  if (::mkdtemp(dir_template.data()) == nullptr)
    throw std::runtime_error(std::string("bench --instructions: cannot make a scratch folder: ") +
                             std::strerror(errno));
  const std::filesystem::path dir = dir_template;
  const std::string out_file = (dir / "callgrind.out").string();
  std::vector<std::string> argv = {"valgrind", "--tool=callgrind", "--callgrind-out-file=" + out_file,
                                   exe, "run", c.file, "--runs", "1", "--jobs", "1", "--quiet",
                                   "--ticks", std::to_string(ticks), "--out", (dir / "out").string()};
  if (!c.reading.empty()) {
    argv.emplace_back("--reading");
    argv.push_back(c.reading);
  }
  for (const std::string& kv : sets) {
    argv.emplace_back("--set");
    argv.push_back(kv);
  }
  std::cout.flush();
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("bench: fork: ") + std::strerror(errno));
  if (pid == 0) {
    std::vector<char*> cargv;
    for (std::string& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    // The run's own output and valgrind's banner are not the bench's.
    if (std::FILE* devnull = std::fopen("/dev/null", "w")) {
      ::dup2(::fileno(devnull), 1);
      ::dup2(::fileno(devnull), 2);
    }
    ::execvp("valgrind", cargv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::uint64_t total = 0;
  bool found = false;
  if (std::FILE* f = std::fopen(out_file.c_str(), "r")) {
    char line[256];
    unsigned long long v = 0;
    while (std::fgets(line, sizeof line, f) != nullptr) {
      if (std::sscanf(line, "totals: %llu", &v) == 1) {
        total = v;
        found = true;
      }
    }
    std::fclose(f);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) == 127) {
    throw std::runtime_error("bench --instructions: cannot run valgrind (Debian package valgrind; "
                             "apt-get install valgrind)");
  }
  if (WEXITSTATUS(status) != 0 || !found) {
    throw std::runtime_error("bench --instructions: `" + exe + " run " + c.file + "` failed under valgrind (exit " +
                             std::to_string(WEXITSTATUS(status)) + ")");
  }
  return total;
}

int instructions_mode(const std::vector<std::string>& sets, const std::string& against, long long t0, long long t1,
                      const std::string& record) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::vector<InstrCase> cases = {
      {"set9_text", "scenarios/set9.ini", "text"},   {"rcs_text", "scenarios/rcs.ini", "text"},
      {"silent_text", "scenarios/silent.ini", "text"}, {"set9", "scenarios/set9.ini", "spec"},
      {"rcs", "scenarios/rcs.ini", "spec"},           {"silent", "scenarios/silent.ini", "spec"}};
  std::vector<Override> overrides(sets.begin(), sets.end());
  std::printf("instructions per robot-tick, ticks %lld to %lld (valgrind --tool=callgrind)\n", t0, t1);
  std::printf("%-12s %-8s %14s", "case", "reading", "this build");
  if (!against.empty()) std::printf(" %14s %8s", "against", "ratio");
  std::printf("\n");
  std::ostringstream csv;
  csv << "case,condition,reading,robots,tick_from,tick_to,instructions_per_robot_tick";
  if (!against.empty()) csv << ",against_per_robot_tick,against_over_this";
  csv << "\n";
  for (const InstrCase& c : cases) {
    const auto sc = load_scenarios({c.file}, overrides, c.reading);
    const int robots = sc[0].model.robots.count;
    const double robot_ticks = static_cast<double>(t1 - t0) * robots;
    const auto per = [&](const std::string& exe) {
      const std::uint64_t a = callgrind_total(exe, c, t0, sets), b = callgrind_total(exe, c, t1, sets);
      return (static_cast<double>(b) - static_cast<double>(a)) / robot_ticks;
    };
    const double mine = per(self);
    std::printf("%-12s %-8s %14.0f", c.name.c_str(), reading_label(c.reading, true).c_str(), mine);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s,%s,%s,%d,%lld,%lld,%.1f", c.name.c_str(), stem_of(c.file).c_str(),
                  reading_label(c.reading, false).c_str(), robots, t0, t1, mine);
    csv << buf;
    if (!against.empty()) {
      const double theirs = per(against);
      std::printf(" %14.0f %8.2f", theirs, theirs / mine);
      std::snprintf(buf, sizeof buf, ",%.1f,%.3f", theirs, theirs / mine);
      csv << buf;
    }
    csv << "\n";
    std::printf("\n");
    std::fflush(stdout);
  }
  if (!against.empty())
    std::printf("ratio: instructions of %s over this build's (> 1: this build does less)\n", against.c_str());
  if (!record.empty()) {
    const std::filesystem::path dir = record;
    std::filesystem::create_directories(dir);
    experiment::write_file_atomic(dir / "instructions.csv", csv.str());
    std::printf("wrote %s\n", (dir / "instructions.csv").string().c_str());
  }
  return 0;
}

// "A,B": two tick counts 0 <= A < B.
std::pair<long long, long long> parse_window(const std::string& text) {
  long long a = -1, b = -1;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lld,%lld%c", &a, &b, &tail) != 2 || a < 0 || b <= a || b > 1'000'000) {
    throw UsageError("--window: '" + text + "' is not two tick counts A,B with 0 <= A < B <= 1000000");
  }
  return {a, b};
}

// What every mode of `waggle bench` reads from its options.
struct BenchArgs {
  std::vector<Override> overrides;  // --set and --ticks
  bool ticks_given = false;         // --ticks (else each mode's own default)
  std::string main_file, base_file, reading;
  std::vector<int> counts;
  int runs = 3;
};

// The options of every mode; --set values go to `sets`.
po::options_description bench_options(std::vector<std::string>& sets) {
  po::options_description opts("waggle bench [options]");
  opts.add_options()
      ("help,h", "show this help")
      ("scenario", po::value<std::string>()->default_value("scenarios/set9.ini")->value_name("FILE"),
       "the condition to time")
      ("baseline", po::value<std::string>()->default_value("scenarios/silent.ini")->value_name("FILE"),
       "the condition it is compared with, in the same process")
      ("runs", po::value<int>()->default_value(3)->value_name("N"), "runs of each (the median is reported)")
      ("ticks", po::value<std::string>()->value_name("N"), "ticks per run (default: the file's, 50000)")
      ("set", po::value<std::vector<std::string>>(&sets)->composing()->value_name("KEY=VALUE"), "override a key")
      ("scale", po::bool_switch(), "time both conditions at several swarm sizes at the paper's density "
       "(arena, nest, source and blocks scaled; default 1,000 ticks a run)")
      ("counts", po::value<std::string>()->default_value("128,1024,10000")->value_name("N,N,..."),
       "robot counts for --scale and --threads, the first the reference of the cost column")
      ("threads", po::value<int>()->value_name("N"),
       "time the scenario under run.update = two_phase on 1 thread and on N threads at each --counts size "
       "(default 1,000 ticks a run) and print the speed-up")
      ("record", po::value<std::string>()->value_name("DIR"),
       "time both conditions in the paper's arena (files' settings and --reading text), set 9 with per-link "
       "exponential jitter against the ideal channel (5,000 ticks), both at --counts, and set 9 under "
       "run.update = two_phase on 1 and 2 threads at the largest count; write DIR/speed.csv (the README's speed "
       "table)")
      ("instructions", po::bool_switch(),
       "count instructions per robot-tick (valgrind's callgrind) for set 9, RCS and silent under `text` and the "
       "files' settings, between the two tick counts of --window; with --record DIR, write DIR/instructions.csv")
      ("window", po::value<std::string>()->default_value("1000,3000")->value_name("A,B"),
       "for --instructions: count the instructions of ticks A to B")
      ("against", po::value<std::string>()->value_name("WAGGLE"),
       "for --instructions: count the same workloads with another waggle executable too, and print the ratio");
  add_reading_option(opts, "the conditions timed: ");
  return opts;
}

// --record DIR: the paper's arena under the files' settings and under
// `text`, then the scale rows; every row in a child process.
int record_mode(const BenchArgs& a, const std::filesystem::path& dir) {
  const std::vector<Override>& overrides = a.overrides;
  const std::string &main_file = a.main_file, &base_file = a.base_file;
  const int runs = a.runs;
  std::vector<SpeedRow> rows;
  print_header();
  for (const std::string& rd : {std::string("spec"), std::string("text")}) {
    for (const std::string& file : {main_file, base_file}) {
      rows.push_back(timed_row(stem_of(file) + (rd == "spec" ? "" : "_" + rd), file, 128, overrides, rd, runs));
      print_row(rows.back());
    }
  }
  // Per-link jitter against the ideal channel (5,000 ticks of set 9): the
  // cost of one kernel event per tick window instead of per delivery.
  for (const char* spec : {"ideal", "range(2) | delay(exp, 1s)"}) {
    std::vector<Override> keys = overrides;
    keys.emplace_back(std::string("channel.spec=") + spec, "--record");
    if (!a.ticks_given) keys.emplace_back("run.ticks=5000", "--record");
    const char* suffix = std::string_view(spec) == "ideal" ? "_ideal" : "_exp1s";
    rows.push_back(timed_row(stem_of(main_file) + suffix, main_file, 128, keys, "spec", runs));
    print_row(rows.back());
  }
  std::vector<Override> scale_keys = overrides;
  if (!a.ticks_given) add_shorthand(scale_keys, "--ticks", "run.ticks", "1000");
  const std::string scale_reading = a.reading.empty() ? "spec" : a.reading;  // the table's rows: the files' settings
  scale_rows(main_file, a.counts, scale_keys, runs, scale_reading, rows);
  scale_rows(base_file, a.counts, scale_keys, runs, scale_reading, rows);
  // The two-phase update on 1 and 2 threads at the largest count.
  for (int t : {1, 2}) {
    std::vector<Override> keys = scale_keys;
    keys.emplace_back("run.update=two_phase", "--record");
    keys.emplace_back("run.threads=" + std::to_string(t), "--record");
    rows.push_back(timed_row(stem_of(main_file) + "_" + std::to_string(a.counts.back()) + "_two_phase_t" +
                                 std::to_string(t),
                             main_file, a.counts.back(), keys, scale_reading, runs));
    print_row(rows.back());
  }
  std::filesystem::create_directories(dir);
  experiment::write_file_atomic(dir / "speed.csv", speed_csv(rows));
  std::printf("wrote %s\n", (dir / "speed.csv").string().c_str());
  return 0;
}

// --threads N: the scenario under run.update = two_phase on 1 and N threads.
int threads_mode(BenchArgs a, int n) {
  std::vector<Override>& overrides = a.overrides;
  if (!a.ticks_given) add_shorthand(overrides, "--ticks", "run.ticks", "1000");
  overrides.emplace_back("run.update=two_phase", "--threads");
  print_header();
  std::vector<std::string> speedups;
  for (int count : a.counts) {
    std::vector<SpeedRow> pair;
    for (int t : {1, n}) {
      std::vector<Override> keys = overrides;
      keys.emplace_back("run.threads=" + std::to_string(t), "--threads");
      pair.push_back(timed_row(stem_of(a.main_file) + "_" + std::to_string(count) + "_t" + std::to_string(t),
                               a.main_file, count, keys, a.reading, a.runs));
      print_row(pair.back());
    }
    char line[160];
    std::snprintf(line, sizeof line, "%d robots: %.2fx at %d threads (wall per run %.3f s on 1, %.3f s on %d)",
                  count, pair[0].report.timing.median_wall / pair[1].report.timing.median_wall, n,
                  pair[0].report.timing.median_wall, pair[1].report.timing.median_wall, n);
    speedups.emplace_back(line);
  }
  std::printf("speed-up of run.threads = %d over 1, both run.update = two_phase (results identical):\n", n);
  for (const std::string& s : speedups) std::printf("  %s\n", s.c_str());
  return 0;
}

// --scale: both conditions at each count, the cost against the first.
int scale_mode(BenchArgs a) {
  if (!a.ticks_given) add_shorthand(a.overrides, "--ticks", "run.ticks", "1000");
  std::vector<SpeedRow> rows;
  print_header();
  scale_rows(a.main_file, a.counts, a.overrides, a.runs, a.reading, rows);
  scale_rows(a.base_file, a.counts, a.overrides, a.runs, a.reading, rows);
  std::printf("cost/1st: seconds per robot-tick against the first count's, same condition (1.00 = linear)\n");
  return 0;
}

// The plain bench: the scenario and its baseline timed in this process.
int pair_mode(const BenchArgs& a) {
  const int runs = a.runs;
  const auto scenarios = load_scenarios({a.main_file, a.base_file}, a.overrides, a.reading);

  const Timing main = time_runs(scenarios[0], runs);
  const Timing base = time_runs(scenarios[1], runs);
  const Scenario& s = scenarios[0];
  std::printf("reading: %s\n", reading_label(s.reading, true).c_str());
  std::printf("%-10s %8s %12s %14s %12s %14s\n", "condition", "ticks", "wall/run s", "robot-ticks/s", "events/s",
              "events/run");
  for (const auto* p : {&main, &base}) {
    const Scenario& sc = p == &main ? scenarios[0] : scenarios[1];
    std::printf("%-10s %8lld %12.3f %14.3e %12.3e %14llu\n", sc.name.c_str(),
                static_cast<long long>(sc.model.run.ticks), p->median_wall, p->robot_ticks_per_s, p->events_per_s,
                static_cast<unsigned long long>(p->events_per_run));
  }
  std::printf("ratio %s / %s wall time: %.2f\n", s.name.c_str(), scenarios[1].name.c_str(),
              main.median_wall / base.median_wall);
  // The target: a 50,000-tick run of 128 robots in under 1.5 s on one core.
  const double per_50k = main.median_wall * 50'000.0 / static_cast<double>(s.model.run.ticks);
  std::printf("%s wall per 50,000-tick run: %.3f s (target 1.5 s: %.2fx of target)\n", s.name.c_str(), per_50k,
              per_50k / 1.5);
  return 0;
}

int bench_command(const std::vector<std::string>& args) {
  std::vector<std::string> sets;
  const po::options_description opts = bench_options(sets);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(opts).run(), vm);
  po::notify(vm);
  if (vm.count("help")) {
    std::cout << "Times whole runs of a paper condition on one thread and prints robot-ticks/s, events/s\n"
                 "and wall time per run, with the same figures for a baseline condition.\n\n"
              << opts << "\n";
    return 0;
  }
  BenchArgs a;
  a.runs = vm["runs"].as<int>();
  if (a.runs < 1 || a.runs > 1000) throw UsageError("--runs must be in 1..1000");
  a.overrides.assign(sets.begin(), sets.end());
  a.ticks_given = vm.count("ticks") > 0;
  if (a.ticks_given) add_shorthand(a.overrides, "--ticks", "run.ticks", vm["ticks"].as<std::string>());
  a.main_file = vm["scenario"].as<std::string>();
  a.base_file = vm["baseline"].as<std::string>();
  a.reading = reading_option(vm);
  a.counts = parse_counts(vm["counts"].as<std::string>());
  if (vm["instructions"].as<bool>()) {
    if (a.ticks_given) throw UsageError("--instructions counts the ticks of --window; --ticks does not apply");
    const auto [t0, t1] = parse_window(vm["window"].as<std::string>());
    return instructions_mode(sets, vm.count("against") ? vm["against"].as<std::string>() : "", t0, t1,
                             vm.count("record") ? vm["record"].as<std::string>() : "");
  }
  if (vm.count("against")) throw UsageError("--against applies to --instructions only");
  if (vm.count("record")) return record_mode(a, vm["record"].as<std::string>());
  if (vm.count("threads")) {
    const int n = vm["threads"].as<int>();
    if (n < 2 || n > scenario::kMaxThreads) {
      throw UsageError("--threads must be in 2.." + std::to_string(scenario::kMaxThreads));
    }
    return threads_mode(a, n);
  }
  if (vm["scale"].as<bool>()) return scale_mode(a);
  return pair_mode(a);
}

}  // namespace

WAGGLE_COMMAND("bench", "time a fixed paper condition (set 9) against a radio-free baseline", bench_command);

}  // namespace waggle::cli
