// waggle bench: speed of a fixed paper condition (set 9, the busiest talker),
// on one thread, against the radio-free `silent` condition run in the same
// process as a baseline.

#include <algorithm>
#include <cstdio>
#include <iostream>

#include <boost/program_options.hpp>

#include "cli/command.h"
#include "cli/run_support.h"
#include "experiment/replicate.h"
#include "experiment/runner.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
using namespace experiment;

struct Timing {
  double median_wall = 0.0;
  double robot_ticks_per_s = 0.0;
  double events_per_s = 0.0;
  std::uint64_t events_per_run = 0;
};

Timing time_runs(const Scenario& s, int runs) {
  std::vector<double> walls;
  double robot_ticks = 0, events = 0, wall_sum = 0;
  std::uint64_t events_last = 0;
  for (int i = 0; i < runs; ++i) {
    ModelConfig cfg = s.model;
    cfg.run.seed = replication_seed(s.model.run.seed, s.name, i);
    const RunResult r = run_once(cfg);
    walls.push_back(r.wall_seconds);
    wall_sum += r.wall_seconds;
    robot_ticks += static_cast<double>(r.robot_ticks);
    events += static_cast<double>(r.events_executed);
    events_last = r.events_executed;
  }
  std::sort(walls.begin(), walls.end());
  Timing t;
  t.median_wall = walls[walls.size() / 2];
  t.robot_ticks_per_s = robot_ticks / wall_sum;
  t.events_per_s = events / wall_sum;
  t.events_per_run = events_last;
  return t;
}

int bench_command(const std::vector<std::string>& args) {
  po::options_description opts("waggle bench [options]");
  std::vector<std::string> sets;
  opts.add_options()
      ("help,h", "show this help")
      ("scenario", po::value<std::string>()->default_value("scenarios/set9.ini")->value_name("FILE"),
       "the condition to time")
      ("baseline", po::value<std::string>()->default_value("scenarios/silent.ini")->value_name("FILE"),
       "the condition it is compared with, in the same process")
      ("runs", po::value<int>()->default_value(3)->value_name("N"), "runs of each (the median is reported)")
      ("ticks", po::value<std::string>()->value_name("N"), "ticks per run (default: the file's, 50000)")
      ("reading", po::value<std::string>()->value_name("NAME"),
       "time both conditions under this reading (spec, text, fordyca, or a file), as `waggle run --reading`")
      ("set", po::value<std::vector<std::string>>(&sets)->composing()->value_name("KEY=VALUE"), "override a key");
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(opts).run(), vm);
  po::notify(vm);
  if (vm.count("help")) {
    std::cout << "Times whole runs of a paper condition on one thread and prints robot-ticks/s, events/s\n"
                 "and wall time per run, with the same figures for a baseline condition.\n\n"
              << opts << "\n";
    return 0;
  }
  const int runs = vm["runs"].as<int>();
  if (runs < 1 || runs > 1000) throw UsageError("--runs must be in 1..1000");
  std::vector<Override> overrides(sets.begin(), sets.end());
  if (vm.count("ticks")) add_shorthand(overrides, "--ticks", "run.ticks", vm["ticks"].as<std::string>());
  const auto scenarios = load_scenarios({vm["scenario"].as<std::string>(), vm["baseline"].as<std::string>()}, overrides,
                                        vm.count("reading") ? vm["reading"].as<std::string>() : "");

  const Timing main = time_runs(scenarios[0], runs);
  const Timing base = time_runs(scenarios[1], runs);
  const Scenario& s = scenarios[0];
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

}  // namespace

WAGGLE_COMMAND("bench", "time a fixed paper condition (set 9) against a radio-free baseline", bench_command);

}  // namespace waggle::cli
