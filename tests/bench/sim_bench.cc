// Cost of one simulated run (world, robots, radio) for the paper's busiest
// talker (utility set 9: beta_send = beta_receive = 0.9), RCS and CRW.
// Arguments: controller (0 crw, 1 utility, 2 rcs, 3 silent), ticks.
// Reports ns per robot-tick and the run's B and I as counters.

#include <benchmark/benchmark.h>

#include "experiment/runner.h"
#include "scenario/config.h"

namespace {

void BM_RunOnce(benchmark::State& state) {
  waggle::scenario::ModelConfig c;
  const char* const kinds[] = {"crw", "utility", "rcs", "silent"};
  c.comm.controller = kinds[state.range(0)];
  c.comm.beta_send = 0.9;
  c.comm.beta_receive = 0.9;
  c.run.ticks = state.range(1);
  std::uint64_t seed = 1;
  double robot_ticks = 0, blocks = 0, inacc = 0;
  for (auto _ : state) {
    c.run.seed = seed++;
    const waggle::experiment::RunResult r = waggle::experiment::run_once(c);
    robot_ticks += static_cast<double>(r.robot_ticks);
    blocks += static_cast<double>(r.blocks);
    inacc += static_cast<double>(r.inaccuracies);
  }
  state.counters["ns_per_robot_tick"] =
      benchmark::Counter(robot_ticks, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["B"] = benchmark::Counter(blocks, benchmark::Counter::kAvgIterations);
  state.counters["I"] = benchmark::Counter(inacc, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_RunOnce)
    ->ArgNames({"controller", "ticks"})
    ->Args({0, 5000})
    ->Args({1, 5000})
    ->Args({2, 5000})
    ->Args({3, 5000})
    ->Unit(benchmark::kMillisecond);

}  // namespace
