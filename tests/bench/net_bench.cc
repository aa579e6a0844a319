// Radio layer: cost per broadcast and per delivered frame at the paper's density
// (0.44 nodes/m^2, range 2 m, about 5.5 neighbours), at 128 and 10,000 nodes.
// One iteration is one tick: every node moves a little, sends once, and the
// kernel runs the deliveries; inboxes are cleared as a robot would.
//
// Counters: per_broadcast and per_delivery are the CPU time of an iteration
// divided by the broadcasts / deliveries it made (both include the moves and
// the kernel); neighbours is deliveries per broadcast.

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "core/rng.h"
#include "core/simulator.h"
#include "net/medium.h"

namespace {

using waggle::core::Rng;
using waggle::core::Simulator;
using waggle::core::Time;
using waggle::net::Frame;
using waggle::net::Medium;
using waggle::net::NodeId;

constexpr double kDensity_per_m2 = 0.44;
const Time kSlot = Time::ms(200);

// The robots' body radius (robots.radius), for the occlude stage.
constexpr double kBodyRadius_m = 0.085;

void run_ticks(benchmark::State& state, const char* spec, double density_per_m2 = kDensity_per_m2,
               double body_radius_m = 0.0) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const double side_m = std::sqrt(static_cast<double>(n) / density_per_m2);
  Simulator sim;
  Medium medium(sim, waggle::net::parse_channel(spec), 1, kSlot);
  Rng rng(1, "bench.positions");
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    medium.add_node();
    x[i] = rng.uniform(0, side_m);
    y[i] = rng.uniform(0, side_m);
    medium.set_position(static_cast<NodeId>(i), x[i], y[i]);
    medium.set_body_radius(static_cast<NodeId>(i), body_radius_m);
  }
  const Frame frame{0x11, 0x2a, 0x03, 0x00, 0x07, 0x80};
  std::uint64_t broadcasts = 0;
  const std::uint64_t delivered0 = medium.counters().delivered;
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) {
      // A robot's step: about 0.0126 m a tick, kept inside the square.
      x[i] = std::fmin(std::fmax(x[i] + rng.uniform(-0.0126, 0.0126), 0.0), side_m);
      y[i] = std::fmin(std::fmax(y[i] + rng.uniform(-0.0126, 0.0126), 0.0), side_m);
      medium.set_position(static_cast<NodeId>(i), x[i], y[i]);
      medium.port(static_cast<NodeId>(i)).send(frame);
    }
    broadcasts += n;
    sim.run_until(sim.now() + kSlot);
    for (std::size_t i = 0; i < n; ++i) medium.port(static_cast<NodeId>(i)).clear_inbox();
  }
  const double delivered = static_cast<double>(medium.counters().delivered - delivered0);
  // Seconds (CPU) per broadcast / per delivered frame, printed with an SI prefix ("110ns").
  state.counters["per_broadcast"] = benchmark::Counter(
      static_cast<double>(broadcasts), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["per_delivery"] =
      benchmark::Counter(delivered, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["neighbours"] = delivered / static_cast<double>(broadcasts);
}

// The default channel: fixed verdicts, one kernel event per slot.
void BM_MediumIdeal(benchmark::State& state) { run_ticks(state, "ideal"); }
BENCHMARK(BM_MediumIdeal)->Arg(128)->Arg(10'000)->Unit(benchmark::kMicrosecond);

// A crowd: 2.3 nodes/m^2, about 29 neighbours, as a run of the paper's
// scenario reaches once robots gather at the nest and the source.
void BM_MediumIdealCrowd(benchmark::State& state) { run_ticks(state, "ideal", 2.3); }
BENCHMARK(BM_MediumIdealCrowd)->Arg(128)->Unit(benchmark::kMicrosecond);

// Same deliveries through the full per-link pipeline (a stage with a random
// stream per link), still one kernel event per slot.
void BM_MediumPipeline(benchmark::State& state) {
  run_ticks(state, "bernoulli(0) | delay(const, 200ms)");
}
BENCHMARK(BM_MediumPipeline)->Arg(128)->Arg(10'000)->Unit(benchmark::kMicrosecond);

// Jitter: every link its own arrival time, so one kernel event per link.
void BM_MediumJitter(benchmark::State& state) { run_ticks(state, "delay(uniform, 100ms, 200ms)"); }
BENCHMARK(BM_MediumJitter)->Arg(128)->Arg(10'000)->Unit(benchmark::kMicrosecond);

// Occlusion by bodies of the robots' radius: per link, the blockers in the
// hash cells under the link's box (compare BM_MediumPipeline, the same per-link
// path without the geometry). neighbours is what survives occlusion.
void BM_MediumOcclude(benchmark::State& state) {
  run_ticks(state, "occlude | ideal", kDensity_per_m2, kBodyRadius_m);
}
BENCHMARK(BM_MediumOcclude)->Arg(128)->Arg(10'000)->Unit(benchmark::kMicrosecond);

// The crowd (2.3 nodes/m^2), where most links are blocked.
void BM_MediumOccludeCrowd(benchmark::State& state) {
  run_ticks(state, "occlude | ideal", 2.3, kBodyRadius_m);
}
BENCHMARK(BM_MediumOccludeCrowd)->Arg(128)->Unit(benchmark::kMicrosecond);

}  // namespace
