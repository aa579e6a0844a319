// One run of the model: series and totals, golden hashes, readings, occlusion,
// counters in the files. Long: one suite per concern, all over the same
// short runs.

#include "experiment/runner.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "experiment/replicate.h"
#include "robots/controller.h"
#include "scenario/scenario.h"
#include "world/distribution.h"

namespace waggle::experiment {
namespace {

using namespace scenario;

ModelConfig short_run(const char* c, std::int64_t ticks, std::uint64_t seed) {
  ModelConfig m;
  m.comm.controller = c;
  m.run.ticks = ticks;
  m.run.seed = seed;
  return m;
}

void expect_same(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.blocks, b.blocks);
  EXPECT_EQ(a.inaccuracies, b.inaccuracies);
  EXPECT_EQ(a.comm, b.comm);
  EXPECT_EQ(a.medium.delivered, b.medium.delivered);
  EXPECT_EQ(a.events_executed, b.events_executed);
  EXPECT_EQ(a.series.size(), b.series.size());
  EXPECT_EQ(a.hash, b.hash);
}

TEST(Runner, SeriesAddsUpToTheTotals) {
  const RunResult r = run_once(short_run("utility", 2500, 4));
  ASSERT_EQ(r.series.size(), 3u);  // 1000, 2000, and the partial 2500
  EXPECT_EQ(r.series[0].tick, 1000);
  EXPECT_EQ(r.series[2].tick, 2500);
  std::uint64_t blocks = 0, inacc = 0, sent = 0, delivered = 0, integrated = 0;
  for (const IntervalRow& row : r.series) {
    blocks += row.int_blocks;
    inacc += row.int_inaccuracies;
    sent += row.sent;
    delivered += row.delivered;
    integrated += row.integrated;
    EXPECT_EQ(row.cum_blocks, blocks);
    EXPECT_EQ(row.cum_inaccuracies, inacc);
  }
  EXPECT_EQ(blocks, r.blocks);
  EXPECT_EQ(inacc, r.inaccuracies);
  EXPECT_EQ(sent, r.comm.sent);
  EXPECT_EQ(sent, r.medium.sent);
  EXPECT_EQ(delivered, r.medium.delivered);
  EXPECT_EQ(integrated, r.comm.integrated);
  EXPECT_EQ(r.robot_ticks, 128u * 2500u);
  // Every delivered frame read by the end was integrated, rejected or discarded;
  // frames delivered after a robot's last tick stay unread.
  const auto& c = r.comm;
  EXPECT_EQ(c.received,
            c.discarded_receive + c.integrated + c.rejected_stale + c.rejected_malformed + c.rejected_min_tau);
  EXPECT_LE(c.received, r.medium.delivered);
  EXPECT_GE(c.received + 128u * 64u, r.medium.delivered);
  EXPECT_DOUBLE_EQ(r.performance, static_cast<double>(r.blocks) / static_cast<double>(r.inaccuracies));
}

// Every counter reaches every file through its table (core/fields.h): a
// counter added to a table cannot be missing from one of them.
TEST(Runner, EveryCounterReachesTheFilesThroughItsTable) {
  RunResult r = run_once(short_run("utility", 1200, 4));
  std::uint64_t v = 1000;
  for (const auto& f : robots::kCommCounterFields) f.of(r.comm) = v++;
  for (const auto& f : net::kMediumCounterFields) f.of(r.medium) = v++;
  Scenario s;
  s.name = "c";
  const auto json = nlohmann::ordered_json::parse(run_summary_json(s, RunSpec{}, r));
  std::vector<std::string> keys;
  for (const auto& [key, value] : json.at("comm").items()) keys.push_back(key);
  std::vector<std::string> names;
  for (const auto& f : robots::kCommCounterFields) {
    names.emplace_back(f.name);
    EXPECT_EQ(json.at("comm").at(std::string(f.name)).get<std::uint64_t>(), f.of(r.comm)) << f.name;
  }
  EXPECT_EQ(keys, names);
  for (const auto& f : net::kMediumCounterFields)
    EXPECT_EQ(json.at("medium").at(std::string(f.name)).get<std::uint64_t>(), f.of(r.medium)) << f.name;
  EXPECT_TRUE(json.at("medium").contains("lost_by_stage"));

  const std::string series = series_csv(r);
  std::string header = "tick";
  for (const auto& f : kIntervalRowFields) header += "," + std::string(f.name);
  EXPECT_EQ(series.substr(0, series.find('\n')), header);

  const std::string runs = runs_csv({s}, {RunRecord{RunSpec{}, r, true}});
  const std::string runs_header = runs.substr(0, runs.find('\n'));
  for (const auto& f : robots::kCommCounterFields) {
    const bool listed = runs_header.find("," + std::string(f.name) + ",") != std::string::npos;
    EXPECT_EQ(listed, f.has(core::kInRunsCsv)) << f.name;
  }
  for (const auto& f : net::kMediumCounterFields) {
    const bool listed = runs_header.find(",medium_" + std::string(f.name) + ",") != std::string::npos;
    EXPECT_EQ(listed, f.has(core::kInRunsCsv)) << f.name;
  }
}

TEST(Runner, CrwHasNoInaccuraciesAndPIsNaN) {
  const RunResult r = run_once(short_run("crw", 3000, 2));
  EXPECT_EQ(r.inaccuracies, 0u);
  EXPECT_TRUE(std::isnan(r.performance));
  EXPECT_GT(r.blocks, 0u);
  EXPECT_EQ(r.comm.sent, 0u);
  EXPECT_EQ(r.medium.delivered, 0u);
}

TEST(Runner, SilentNeverTalksFordycaIntegratesNothing) {
  const RunResult s = run_once(short_run("silent", 2000, 3));
  EXPECT_EQ(s.comm.sent, 0u);
  const RunResult f = run_once(short_run("fordyca", 2000, 3));
  EXPECT_GT(f.comm.sent, 0u);
  EXPECT_EQ(f.comm.integrated, 0u);
  // Nothing integrated and the same streams: the same foraging as silent.
  EXPECT_EQ(f.blocks, s.blocks);
  EXPECT_EQ(f.inaccuracies, s.inaccuracies);
}

// Every registered controller is a value of comm.controller (documented by
// `waggle keys`, written back by to_ini) and runs; one that does not talk
// sends nothing, one that does not remember counts no inaccuracy. A name
// outside the registry is refused with the registered ones.
TEST(Controllers, EveryRegisteredOneIsAKeyValueAndRuns) {
  const KeySpec* key = nullptr;
  for (const KeySpec& k : key_table()) {
    if (k.name == "comm.controller") key = &k;
  }
  ASSERT_NE(key, nullptr);
  for (const robots::ControllerEntry* e : robots::controller_registry()) {
    const std::string name(e->name);
    SCOPED_TRACE(name);
    EXPECT_NE(key->help.find(name + ": " + std::string(e->synopsis)), std::string::npos) << key->help;
    Scenario s;
    apply_key(s, "comm.controller", " " + name + " ", "--set");
    EXPECT_EQ(s.model.comm.controller, name);
    EXPECT_NE(to_ini(s).find("controller = " + name + "\n"), std::string::npos);
    EXPECT_NO_THROW(s.model.validate());
    const RunResult r = run_once(short_run(name.c_str(), 300, 2));
    if (e->instance().talks()) {
      EXPECT_GT(r.comm.sent + r.comm.nothing_to_send, 0u);
    } else {
      EXPECT_EQ(r.comm.sent, 0u);
    }
    if (!e->instance().remembers()) {
      EXPECT_EQ(r.inaccuracies, 0u);
    }
  }
  Scenario s;
  try {
    apply_key(s, "comm.controller", "ants", "x.ini:3");
    FAIL() << "no throw";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("x.ini:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("crw, utility, rcs, silent, fordyca"), std::string::npos) << e.what();
  }
  ModelConfig m;
  m.comm.controller = "ants";
  EXPECT_THROW(m.validate(), std::invalid_argument);
}

// Every registered block distribution is a value of arena.distribution,
// documented by `waggle keys`; a name outside the registry is refused.
TEST(Distributions, EveryRegisteredOneIsAKeyValue) {
  const KeySpec* key = nullptr;
  for (const KeySpec& k : key_table()) {
    if (k.name == "arena.distribution") key = &k;
  }
  ASSERT_NE(key, nullptr);
  for (const world::DistributionEntry* e : world::distribution_registry()) {
    const std::string name(e->name);
    SCOPED_TRACE(name);
    EXPECT_NE(key->help.find(name + ": " + std::string(e->synopsis)), std::string::npos) << key->help;
    Scenario s;
    apply_key(s, "arena.distribution", name, "--set");
    EXPECT_EQ(to_ini(s).find("distribution = " + name + "\n") != std::string::npos, true);
    EXPECT_NO_THROW(s.model.validate());
  }
  Scenario s;
  EXPECT_THROW(apply_key(s, "arena.distribution", "ring", "--set"), ScenarioError);
  ModelConfig m;
  m.arena.distribution = "ring";
  EXPECT_THROW(m.validate(), std::invalid_argument);
  m.arena.distribution = "two_sources";
  m.arena.source_y1_m = m.arena.source_y0_m;  // an empty source rectangle
  EXPECT_THROW(m.validate(), std::invalid_argument);
}

TEST(Runner, SameSeedSameRunOtherSeedOtherRun) {
  const RunResult a = run_once(short_run("rcs", 2000, 8));
  const RunResult b = run_once(short_run("rcs", 2000, 8));
  expect_same(a, b);
  const RunResult c = run_once(short_run("rcs", 2000, 9));
  EXPECT_NE(a.hash, c.hash);
}

TEST(Runner, PureAcrossThreads) {
  const ModelConfig m = short_run("utility", 1500, 5);
  const RunResult seq = run_once(m);
  RunResult t1, t2;
  std::thread a([&] { t1 = run_once(m); });
  std::thread b([&] { t2 = run_once(m); });
  a.join();
  b.join();
  expect_same(seq, t1);
  expect_same(seq, t2);
}

TEST(Runner, AsyncModeRunsEveryRobotEveryTick) {
  ModelConfig m = short_run("utility", 1500, 6);
  m.run.mode = TickMode::kAsync;
  const RunResult a = run_once(m);
  EXPECT_EQ(a.robot_ticks, 128u * 1500u);
  EXPECT_GT(a.comm.integrated, 0u);
  expect_same(a, run_once(m));
  m.run.mode = TickMode::kSync;
  EXPECT_NE(run_once(m).hash, a.hash);
}

TEST(Runner, RefusesAGridOver256Cells) {
  ModelConfig m = short_run("crw", 10, 1);
  m.arena.width_m = 60.0;  // 300 cells
  EXPECT_THROW(run_once(m), std::invalid_argument);
}

// Golden values: a fixed scenario and seed. Change them only in a commit that
// means to change the simulation's outcome, and say why there. They are
// run.math = portable's (the default, core/fmath.h), so they hold on any
// IEEE-754 machine and C library and may not move with the compiler or the CPU.
TEST(Runner, GoldenUtilitySet9Seed1) {
  const RunResult r = run_once(short_run("utility", 3000, 1));
  EXPECT_EQ(r.blocks, 21u);
  EXPECT_EQ(r.inaccuracies, 11840u);
  EXPECT_EQ(r.comm.sent, 345177u);
  EXPECT_EQ(r.comm.integrated, 376478u);
  EXPECT_EQ(r.comm.rejected_stale, 19720090u);
  EXPECT_EQ(r.medium.delivered, 22331736u);
  EXPECT_EQ(r.hash, 0x1a2bf6c12006f7b0ull);
}

// The same golden run under run.math = libm, the model's math before
// portable became the default: results made with libm are reproduced by
// these values on the machines they were made on (Debian 12's glibc 2.36,
// x86-64 with FMA); another C library or CPU may give other bits.
TEST(Runner, GoldenUtilitySet9Seed1LibmMath) {
  ModelConfig m = short_run("utility", 3000, 1);
  m.run.math = core::fm::Mode::kLibm;
  const RunResult r = run_once(m);
  EXPECT_EQ(r.blocks, 28u);
  EXPECT_EQ(r.inaccuracies, 14070u);
  EXPECT_EQ(r.comm.sent, 345177u);
  EXPECT_EQ(r.comm.integrated, 388272u);
  EXPECT_EQ(r.comm.rejected_stale, 18901734u);
  EXPECT_EQ(r.medium.delivered, 21436361u);
  EXPECT_EQ(r.hash, 0x7834d1af8bef53a6ull);
  EXPECT_EQ(core::fm::mode(), core::fm::Mode::kPortable);  // the run's scope ended with it
}

// Every model function the portable math serves: RCS over a power-law field
// through loss, exponential jitter (log) and log-distance path loss (log10).
TEST(Runner, GoldenRcsPowerlawLossyChannelSeed1) {
  ModelConfig m = short_run("rcs", 3000, 1);
  m.channel.spec = "bernoulli(0.2) | delay(exp, 300ms) | logdistance(1.5, 2, 4)";
  m.arena.distribution = "powerlaw";
  const RunResult p = run_once(m);
  EXPECT_EQ(p.blocks, 90u);
  EXPECT_EQ(p.hash, 0x3c0757ad4f6aa0e4ull);
  m.run.math = core::fm::Mode::kLibm;
  EXPECT_NE(run_once(m).hash, p.hash);
}

TEST(Runner, GoldenRcsAndCrwSeed1) {
  const RunResult rcs = run_once(short_run("rcs", 3000, 1));
  EXPECT_EQ(rcs.blocks, 60u);
  EXPECT_EQ(rcs.inaccuracies, 630u);
  EXPECT_EQ(rcs.comm.integrated, 1677u);
  EXPECT_EQ(rcs.hash, 0x9a37a8522456a29full);
  const RunResult crw = run_once(short_run("crw", 3000, 1));
  EXPECT_EQ(crw.blocks, 27u);
  EXPECT_EQ(crw.hash, 0xf5908fc3bad64226ull);
}

TEST(Runner, GoldenRcsAndCrwSeed1LibmMath) {
  ModelConfig m = short_run("rcs", 3000, 1);
  m.run.math = core::fm::Mode::kLibm;
  const RunResult rcs = run_once(m);
  EXPECT_EQ(rcs.blocks, 55u);
  EXPECT_EQ(rcs.inaccuracies, 610u);
  EXPECT_EQ(rcs.comm.integrated, 1673u);
  EXPECT_EQ(rcs.hash, 0xd3534d8674e93dabull);
  m.comm.controller = "crw";
  const RunResult crw = run_once(m);
  EXPECT_EQ(crw.blocks, 28u);
  EXPECT_EQ(crw.hash, 0xa04bcf17d49fb1ddull);
}

// A run ends with frames still travelling; the medium counters still add up,
// for channels that lose, duplicate and collide, and for a delay longer than
// the whole run (nothing arrives, everything is in flight).
TEST(Runner, MediumCountersAddUpWithFramesInFlightAtTheEnd) {
  const char* specs[] = {
      "ideal",
      "delay(const, 5s)",
      "delay(const, 100s)",  // the run lasts 300 ticks of 200 ms: 60 s
      "bernoulli(0.3) | duplicate(0.2, 300ms) | delay(uniform, 0, 2s) | collide(5ms)",
  };
  for (const char* spec : specs) {
    SCOPED_TRACE(spec);
    ModelConfig m = short_run("utility", 300, 3);
    m.robots.count = 16;
    m.arena.blocks = 20;
    m.channel.spec = spec;
    const net::MediumCounters c = run_once(m).medium;
    ASSERT_GT(c.offered, 0u);
    EXPECT_GT(c.in_flight, 0u);
    EXPECT_EQ(c.offered + c.duplicated, c.delivered + c.lost + c.collided + c.in_flight);
    if (std::string_view(spec) == "delay(const, 100s)") {
      EXPECT_EQ(c.delivered, 0u);
      EXPECT_EQ(c.in_flight, c.offered);
    }
    if (std::string_view(spec).starts_with("bernoulli")) {
      EXPECT_GT(c.lost, 0u);
      EXPECT_GT(c.duplicated, 0u);
      EXPECT_GT(c.collided, 0u);
    } else {
      // Nothing is lost: every frame not in flight was delivered.
      EXPECT_EQ(c.delivered + c.in_flight, c.offered);
    }
  }
}


// Sync mode coalesces per-link deliveries into one event per tick window
// (net::Medium::coalesce_deliveries). For the latency study's channels, under
// the text reading (occlusion in front), the trace, the series and every
// counter are the same as with one event per delivery; only the kernel's
// event count falls.
TEST(Runner, BatchedJitterEqualsPerDeliveryJitterInSyncMode) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() /
                       ("waggle_runner_coalesce_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  for (const char* kind : {"const", "exp"}) {
    for (const char* latency : {"0.001", "0.2", "1", "5", "10"}) {
      const std::string spec = std::string("range(2) | delay(") + kind + ", " + latency + "s)";
      SCOPED_TRACE(spec);
      ModelConfig m = short_run("utility", 160, 9);
      m.channel.spec = spec;
      m.channel.occlusion = Occlusion::kBodies;
      RunOptions each, coalesced;
      each.coalesce_deliveries = false;
      each.trace_path = (dir / "each.csv").string();
      coalesced.trace_path = (dir / "coalesced.csv").string();
      const RunResult a = run_once(m, each);
      const RunResult b = run_once(m, coalesced);
      EXPECT_EQ(a.hash, b.hash);
      EXPECT_EQ(a.comm, b.comm);
      ASSERT_GT(a.medium.delivered, 5000u);
      for (const auto& f : net::kMediumCounterFields) EXPECT_EQ(f.of(a.medium), f.of(b.medium)) << f.name;
      ASSERT_EQ(a.series.size(), b.series.size());
      for (std::size_t i = 0; i < a.series.size(); ++i) {
        EXPECT_EQ(a.series[i].tick, b.series[i].tick);
        for (const auto& f : kIntervalRowFields) EXPECT_EQ(f.of(a.series[i]), f.of(b.series[i])) << f.name;
      }
      const std::string ta = slurp(dir / "each.csv");
      EXPECT_GT(ta.size(), 100000u);
      EXPECT_TRUE(ta == slurp(dir / "coalesced.csv"));
      // A fixed latency is one batch per tick already; jitter was one event per delivery.
      if (std::string_view(kind) == "exp") EXPECT_LT(b.events_executed * 20, a.events_executed);
      else EXPECT_LE(b.events_executed, a.events_executed + 2);
    }
  }
  fs::remove_all(dir);
}

// Readings (scenarios/readings): overlays applied after the scenario file.

std::string scenario_path(const std::string& name) { return std::string(WAGGLE_SOURCE_DIR) + "/scenarios/" + name; }

Scenario read_as(const std::string& file, const std::string& reading) {
  Scenario s = load_scenario(scenario_path(file));
  apply_reading(s, load_reading(scenario_path("readings/" + reading + ".ini")), s.model.comm.controller);
  return s;
}

TEST(Readings, SpecIsEmptyAndKeepsTheGoldenRun) {
  const Reading spec = load_reading(scenario_path("readings/spec.ini"));
  EXPECT_TRUE(spec.entries.empty());
  const Scenario plain = load_scenario(scenario_path("set9.ini"));
  Scenario s = read_as("set9.ini", "spec");
  EXPECT_EQ(to_ini(s), to_ini(plain));
  s.model.run.ticks = 3000;
  EXPECT_EQ(run_once(s.model).hash, 0x1a2bf6c12006f7b0ull);  // GoldenUtilitySet9Seed1
}

// The default reading's golden run: set 9 under `text`, whose channel is
// "occlude | ideal" (the occlusion fast path and its geometry). Change it only
// in a commit that means to change the simulation's outcome.
TEST(Readings, GoldenTextSet9Seed1) {
  Scenario s = read_as("set9.ini", "text");
  s.model.run.ticks = 2000;
  s.model.run.seed = 1;
  const RunResult r = run_once(s.model);
  EXPECT_EQ(r.blocks, 15u);
  EXPECT_EQ(r.medium.delivered, 2671826u);
  EXPECT_EQ(r.medium.lost_by("occlude"), 10609265u);
  EXPECT_EQ(r.hash, 0xaef04141781078d7ull);
  s.model.run.math = core::fm::Mode::kLibm;  // as results made before portable became the default
  const RunResult l = run_once(s.model);
  EXPECT_EQ(l.blocks, 18u);
  EXPECT_EQ(l.medium.delivered, 2636178u);
  EXPECT_EQ(l.medium.lost_by("occlude"), 9383310u);
  EXPECT_EQ(l.hash, 0x1dbc0744a9661402ull);
}

// A channel whose only drops are geometric (occlude, range, constant delay)
// takes the medium's one-frame-per-broadcast path; a stage that draws but
// never drops (bernoulli(0)) forces the per-link path. Both must give the
// same run, frame for frame.
TEST(Readings, OcclusionFastPathIsThePerLinkPath) {
  for (const char* reading : {"text", "fordyca"}) {
    SCOPED_TRACE(reading);
    Scenario s = read_as("set9.ini", reading);
    s.model.run.ticks = 600;
    s.model.run.seed = 5;
    s.model.channel.occlusion = Occlusion::kNone;
    s.model.channel.spec = "occlude | ideal";
    const RunResult fast = run_once(s.model);
    s.model.channel.spec = "occlude | bernoulli(0) | ideal";
    const RunResult slow = run_once(s.model);
    ASSERT_GT(fast.medium.lost_by("occlude"), 0u);
    EXPECT_EQ(fast.medium.lost_by("occlude"), slow.medium.lost_by("occlude"));
    EXPECT_EQ(fast.medium.offered, slow.medium.offered);
    expect_same(fast, slow);
  }
}

TEST(Readings, TextTakesPointsOneToFourThePapersWay) {
  for (const char* file : {"set1.ini", "rcs.ini", "crw.ini", "silent.ini"}) {
    SCOPED_TRACE(file);
    const Scenario plain = load_scenario(scenario_path(file));
    const Scenario s = read_as(file, "text");
    EXPECT_EQ(s.model.memory.empty_tau, EmptyTau::kObserved);
    EXPECT_EQ(s.model.memory.deposit, Deposit::kAfterDecay);
    EXPECT_EQ(s.model.inaccuracy.count, InaccuracyCount::kOnEntry);
    EXPECT_EQ(s.model.comm.tau_encoding, TauEncoding::kFloor);
    // Everything else is the scenario's own.
    EXPECT_EQ(s.model.comm.controller, plain.model.comm.controller);
    EXPECT_EQ(s.model.comm.beta_send, plain.model.comm.beta_send);
    EXPECT_EQ(s.model.memory.rho, plain.model.memory.rho);
    EXPECT_EQ(s.model.comm.accept_states, AcceptStates::kAny);
    EXPECT_EQ(s.model.channel.effective_spec(), "occlude | ideal");  // see Readings.TextAndFordycaOcclude
    ASSERT_TRUE(s.origin.count("memory.deposit"));
    EXPECT_NE(s.origin.at("memory.deposit").where.find("readings/text.ini:"), std::string::npos);
    EXPECT_EQ(s.inputs.back(), scenario_path("readings/text.ini"));
  }
}

TEST(Readings, FordycaRunsItsArithmeticForTheSetsAndItsReceivePathForRcs) {
  const Scenario set1 = read_as("set1.ini", "fordyca");
  EXPECT_EQ(set1.model.comm.controller, "fordyca");
  EXPECT_EQ(set1.model.comm.beta_send, 0.3);  // the set's own betas
  EXPECT_EQ(set1.model.comm.beta_receive, 0.3);
  const Scenario rcs = read_as("rcs.ini", "fordyca");
  EXPECT_EQ(rcs.model.comm.controller, "rcs");
  EXPECT_EQ(rcs.model.comm.accept_states, AcceptStates::kHasBlock);
  EXPECT_EQ(rcs.model.comm.accept_tau, AcceptTau::kReset);
  EXPECT_EQ(rcs.model.comm.tau_encoding, TauEncoding::kTenths);
  EXPECT_EQ(rcs.model.comm.min_tau, 0.11);
  const Scenario crw = read_as("crw.ini", "fordyca");
  EXPECT_EQ(crw.model.comm.controller, "crw");
  for (const Scenario* s : {&set1, &rcs, &crw}) {
    EXPECT_EQ(s->model.memory.rho, 1e-5);
    EXPECT_EQ(s->model.robots.target_exclusion, TargetExclusion::kBlockWidth);
    EXPECT_EQ(s->model.memory.empty_tau, EmptyTau::kZero);
    EXPECT_EQ(s->model.inaccuracy.count, InaccuracyCount::kPerTick);
  }
  // The conditional section tests the controller it is given (the scenario's
  // after command-line overrides): rcs parts do not touch a utility run.
  Scenario as_utility = load_scenario(scenario_path("rcs.ini"));
  apply_reading(as_utility, load_reading(scenario_path("readings/fordyca.ini")), "utility");
  EXPECT_EQ(as_utility.model.comm.controller, "fordyca");
}

std::string overlay_error(const std::string& text) {
  const std::string path = ::testing::TempDir() + "reading_error_test.ini";
  std::ofstream(path) << text;
  try {
    (void)load_reading(path);
  } catch (const ScenarioError& e) {
    std::remove(path.c_str());
    return e.what();
  }
  std::remove(path.c_str());
  return "";
}

TEST(Readings, ErrorsNameTheOverlayFileAndLine) {
  const std::string file = "reading_error_test.ini:";
  std::string e = overlay_error("[memory]\nrho = 0.001\n[comm:rcs]\nmin_tauu = 0.1\n");
  EXPECT_NE(e.find(file + "4: unknown key 'comm.min_tauu'"), std::string::npos) << e;
  e = overlay_error("[comm:rsc]\nmin_tau = 0.1\n");
  EXPECT_NE(e.find(file + "2: section [comm:rsc]: controller 'rsc' is not one of"), std::string::npos) << e;
  e = overlay_error("# a comment\n[comm]\ncontroller = rcs\n");
  EXPECT_NE(e.find(file + "3: comm.controller in a reading must sit in a conditional section"), std::string::npos) << e;
  e = overlay_error("[scenario]\nname = x\n");
  EXPECT_NE(e.find(file + "2: a reading cannot set 'scenario.name'"), std::string::npos) << e;
  e = overlay_error("[comm:utility]\nmin_tau = 2\n");
  EXPECT_NE(e.find(file + "2: comm.min_tau: value 2 is out of range"), std::string::npos) << e;
  EXPECT_EQ(overlay_error("[comm:utility, rcs]\nmin_tau = 0.5\n"), "");
}

// Every new option reaches the run (runner.cc's mapping): switching it alone
// changes a short run of the paper's swarm.
TEST(Readings, EveryOptionChangesARun) {
  struct Case {
    const char* name;
    const char* controller;
    void (*set)(ModelConfig&);
  };
  const Case cases[] = {
      {"inaccuracy.count", "utility", [](ModelConfig& m) { m.inaccuracy.count = InaccuracyCount::kOnEntry; }},
      {"memory.deposit", "utility", [](ModelConfig& m) { m.memory.deposit = Deposit::kAfterDecay; }},
      {"comm.tau_encoding floor", "utility", [](ModelConfig& m) { m.comm.tau_encoding = TauEncoding::kFloor; }},
      {"comm.tau_encoding tenths", "utility", [](ModelConfig& m) { m.comm.tau_encoding = TauEncoding::kTenths; }},
      {"comm.accept_states", "rcs", [](ModelConfig& m) { m.comm.accept_states = AcceptStates::kHasBlock; }},
      {"robots.target_exclusion", "silent",
       [](ModelConfig& m) { m.robots.target_exclusion = TargetExclusion::kBlockWidth; }},
      {"robots.carry_avoidance", "silent",
       [](ModelConfig& m) { m.robots.carry_avoidance = CarryAvoidance::kSlide; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const ModelConfig base = short_run(c.controller, 1500, 2);
    ModelConfig changed = base;
    c.set(changed);
    EXPECT_NE(run_once(base).hash, run_once(changed).hash);
  }
}


// Occlusion by robot bodies (the occlude channel stage, bodies of
// robots.radius): in the paper's swarm of 128, crowded at the start, a robot
// between sender and receiver takes a large share of the links. The default
// channel has no occlusion (the golden hashes above are its runs).
TEST(Runner, OccludeInACrowdDeliversFewerFrames) {
  ModelConfig plain = short_run("utility", 200, 4);
  EXPECT_EQ(plain.channel.spec, "ideal");
  ModelConfig occluded = plain;
  occluded.channel.spec = "occlude | ideal";
  const RunResult a = run_once(plain);
  const RunResult b = run_once(occluded);
  EXPECT_EQ(a.medium.lost_by("occlude"), 0u);
  EXPECT_EQ(a.medium.lost, 0u);
  ASSERT_GT(b.medium.offered, 0u);
  EXPECT_GT(b.medium.lost_by("occlude"), b.medium.offered / 5);
  EXPECT_EQ(b.medium.lost, b.medium.lost_by("occlude"));
  EXPECT_LT(b.medium.delivered, a.medium.delivered * 17 / 20);
  EXPECT_NE(a.hash, b.hash);
  expect_same(run_once(occluded), b);  // deterministic
}


// channel.occlusion = bodies puts occlude in front of whatever channel.spec
// says, once: the same run as writing the stage into the spec.
TEST(Runner, OcclusionBodiesIsTheOccludeStageInFrontOfAnySpec) {
  ChannelConfig c;
  EXPECT_EQ(c.effective_spec(), "ideal");
  c.occlusion = Occlusion::kBodies;
  EXPECT_EQ(c.effective_spec(), "occlude | ideal");
  c.spec = "range(2) | bernoulli(0.3)";
  EXPECT_EQ(c.effective_spec(), "occlude | range(2) | bernoulli(0.3)");
  c.spec = "range(2) | occlude | bernoulli(0.3)";
  EXPECT_EQ(c.effective_spec(), c.spec) << "a spec with occlude is kept as written";
  c.spec = "bernoulli(";
  EXPECT_EQ(c.effective_spec(), c.spec) << "a bad spec is reported as written";

  ModelConfig written = short_run("utility", 200, 4);
  written.channel.spec = "occlude | range(2) | bernoulli(0.2)";
  ModelConfig keyed = short_run("utility", 200, 4);
  keyed.channel.spec = "range(2) | bernoulli(0.2)";
  keyed.channel.occlusion = Occlusion::kBodies;
  const RunResult a = run_once(written);
  expect_same(run_once(keyed), a);
  EXPECT_GT(a.medium.lost_by("occlude"), 0u);
  keyed.channel.occlusion = Occlusion::kNone;
  EXPECT_EQ(run_once(keyed).medium.lost_by("occlude"), 0u);
}

// A key added after the fingerprints were fixed leaves them alone at the
// value the model had before it (so journalled paper runs and sweep
// manifests stay valid), and enters them at any other. run.math's default
// has moved since (libm, then portable): a fingerprint without it still
// means libm, and a default run names portable.
TEST(Readings, NewKeysAtTheirDefaultLeaveFingerprintsAlone) {
  Scenario s = read_as("set9.ini", "spec");
  s.model.run.math = core::fm::Mode::kLibm;
  const std::string file = to_ini(s), print = to_ini(s, IniPurpose::kFingerprint);
  EXPECT_NE(file.find("occlusion = none"), std::string::npos);
  EXPECT_EQ(print.find("occlusion"), std::string::npos);
  EXPECT_EQ(print, [&] {  // the file form without the new keys' lines
    std::string f = file;
    for (const char* line :
         {"occlusion = none\n", "update = sequential\n", "threads = 1\n", "math = libm\n", "record = \n",
          "record_every = 5\n", "record_beliefs = -1\n", "claim_width = 0\n", "retarget = believed\n",
          "arrival = cell\n", "arrival_tolerance = 0.02\n", "pickup_on_way = true\n", "nest_drop = where_it_stands\n",
          "relay = true\n", "claims = belief\n", "entity_zero = false\n", "reading = text\n", "physics = discs\n",
          "footbot_avoidance = blend\n"}) {
      const auto at = f.find(line);
      EXPECT_NE(at, std::string::npos) << line;
      if (at != std::string::npos) f.erase(at, std::string(line).size());
    }
    return f;
  }());
  s.model.channel.occlusion = Occlusion::kBodies;
  EXPECT_NE(to_ini(s).find("occlusion = bodies"), std::string::npos);
  EXPECT_NE(to_ini(s, IniPurpose::kFingerprint), print);
  s = read_as("set9.ini", "spec");
  EXPECT_EQ(s.model.run.math, core::fm::Mode::kPortable);
  EXPECT_NE(to_ini(s, IniPurpose::kFingerprint).find("math = portable"), std::string::npos);
}

// A fingerprint names the channel simulated, not its spelling: the occlude
// stage written into channel.spec and channel.occlusion = bodies give one
// fingerprint (journalled runs resume under either), and a different
// channel gives another.
TEST(Readings, OcclusionKeyAndWrittenStageShareAFingerprint) {
  Scenario keyed = read_as("set9.ini", "spec");
  keyed.model.channel.occlusion = Occlusion::kBodies;
  Scenario written = read_as("set9.ini", "spec");
  written.model.channel.spec = "occlude | ideal";
  EXPECT_EQ(to_ini(keyed, IniPurpose::kFingerprint), to_ini(written, IniPurpose::kFingerprint));
  EXPECT_EQ(run_fingerprint(keyed, 7), run_fingerprint(written, 7));
  EXPECT_EQ(to_ini(keyed, IniPurpose::kFingerprint).find("occlusion"), std::string::npos);
  EXPECT_NE(to_ini(keyed), to_ini(written)) << "the file form keeps what was written";
  written.model.channel.spec = "occlude | bernoulli(0.1)";
  EXPECT_NE(run_fingerprint(keyed, 7), run_fingerprint(written, 7));
  keyed.model.channel.spec = "bernoulli(0.1)";
  EXPECT_EQ(run_fingerprint(keyed, 7), run_fingerprint(written, 7));
}

// Both readings of the paper's runs turn on occlusion by robot bodies
// (ARGoS's range-and-bearing default); the spec reading leaves the ideal channel.
TEST(Readings, TextAndFordycaOcclude) {
  for (const char* reading : {"text", "fordyca"}) {
    SCOPED_TRACE(reading);
    for (const char* file : {"set9.ini", "rcs.ini"}) {
      Scenario s = read_as(file, reading);
      EXPECT_EQ(s.model.channel.occlusion, Occlusion::kBodies);
      EXPECT_EQ(s.model.channel.effective_spec(), "occlude | ideal");
      ASSERT_TRUE(s.origin.count("channel.occlusion"));
      EXPECT_NE(s.origin.at("channel.occlusion").where.find("readings/" + std::string(reading) + ".ini:"),
                std::string::npos);
      s.model.channel.spec = "bernoulli(0.3)";  // as a study's sweep would
      EXPECT_EQ(s.model.channel.effective_spec(), "occlude | bernoulli(0.3)");
    }
  }
  EXPECT_EQ(read_as("set9.ini", "spec").model.channel.effective_spec(), "ideal");
}

// robots.physics = chipmunk: set 9 under `text` on ARGoS's foot-bot
// dynamics, 1,500 ticks of seed 1, steered as `avoidance` says. Pinned on
// this platform only: Chipmunk calls the C library's cos and sin
// (src/world/footbot_physics.h). The same run on two threads (two-phase
// update, which the physics step follows) gives the same bits; the other
// motion (discs for blend, blend for fordyca) gives another run.
void expect_chipmunk_golden(robots::FootbotAvoidance avoidance, std::uint64_t blocks, std::uint64_t inaccuracies,
                            std::uint64_t hash) {
  Scenario s = read_as("set9.ini", "text");
  s.model.run.ticks = 1500;
  s.model.run.seed = 1;
  s.model.robots.physics = Physics::kChipmunk;
  s.model.robots.footbot_avoidance = avoidance;
  const RunResult r = run_once(s.model);
  EXPECT_EQ(r.blocks, blocks);
  EXPECT_EQ(r.inaccuracies, inaccuracies);
  EXPECT_EQ(r.hash, hash) << std::hex << r.hash;
  s.model.run.update = UpdateMode::kTwoPhase;
  const RunResult one = run_once(s.model);
  s.model.run.threads = 2;
  EXPECT_EQ(run_once(s.model).hash, one.hash);
  s.model.run.threads = 1;
  s.model.run.update = UpdateMode::kSequential;
  if (avoidance == robots::FootbotAvoidance::kBlend) {
    s.model.robots.physics = Physics::kDiscs;
  } else {
    s.model.robots.footbot_avoidance = robots::FootbotAvoidance::kBlend;
  }
  EXPECT_NE(run_once(s.model).hash, r.hash);
}

TEST(Readings, GoldenTextSet9ChipmunkSeed1) {
  expect_chipmunk_golden(robots::FootbotAvoidance::kBlend, 4, 32, 0x412ed4e431b991a8ull);
}

// robots.footbot_avoidance = fordyca: FORDYCA's motion on the foot-bot's
// proximity ring (robots/forager.h).
TEST(Readings, GoldenTextSet9ChipmunkFordycaAvoidanceSeed1) {
  expect_chipmunk_golden(robots::FootbotAvoidance::kFordyca, 1, 11, 0xee7992b4ca92e040ull);
}

}  // namespace
}  // namespace waggle::experiment
