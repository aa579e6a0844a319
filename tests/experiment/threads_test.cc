// run.threads: a two-phase update splits one run's robots across threads, and
// every output (totals, series, hash, recording, pcap, trace) is byte for
// byte the same at any thread count.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "experiment/replicate.h"
#include "experiment/runner.h"
#include "scenario/scenario.h"

namespace waggle::experiment {
namespace {

using namespace scenario;

namespace fs = std::filesystem;

TEST(WorkerPool, RunsEveryIndexExactlyOnce) {
  for (int threads : {1, 2, 3, 5}) {
    core::WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int n : {0, 1, 2, 3, 7, 128, 1001}) {
      for (int rep = 0; rep < 20; ++rep) {
        std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
        pool.run(n, [&](int b, int e) {
          ASSERT_LE(0, b);
          ASSERT_LE(b, e);
          ASSERT_LE(e, n);
          for (int i = b; i < e; ++i) hits[static_cast<std::size_t>(i)].fetch_add(1);
        });
        for (int i = 0; i < n; ++i) ASSERT_EQ(hits[static_cast<std::size_t>(i)].load(), 1) << threads << " " << n;
      }
    }
  }
}

TEST(WorkerPool, UsesItsThreadsAndRethrowsAChunksError) {
  core::WorkerPool pool(3);
  std::vector<std::thread::id> who(3);
  pool.run(3, [&](int b, int) { who[static_cast<std::size_t>(b)] = std::this_thread::get_id(); });
  EXPECT_NE(who[0], who[1]);
  EXPECT_NE(who[1], who[2]);
  EXPECT_EQ(who[0], std::this_thread::get_id());  // the caller runs the first chunk
  EXPECT_THROW(pool.run(9,
                        [](int b, int) {
                          if (b >= 3) throw std::runtime_error("chunk");
                        }),
               std::runtime_error);
  int sum = 0;
  pool.run(1, [&](int b, int e) { sum += e - b; });  // still usable
  EXPECT_EQ(sum, 1);
  EXPECT_THROW(core::WorkerPool(0), std::invalid_argument);
}

// Splits even the smallest swarm across the threads (a run normally keeps
// swarms under RunOptions::min_robots_per_thread on one thread).
RunResult run_split(const ModelConfig& m, RunOptions o = {}) {
  o.min_robots_per_thread = 1;
  return run_once(m, o);
}

ModelConfig two_phase(const char* controller, std::int64_t ticks, int threads) {
  ModelConfig m;
  m.comm.controller = controller;
  m.run.ticks = ticks;
  m.run.seed = 11;
  m.run.update = UpdateMode::kTwoPhase;
  m.run.threads = threads;
  return m;
}

void expect_identical(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.hash, b.hash);
  EXPECT_EQ(a.blocks, b.blocks);
  EXPECT_EQ(a.inaccuracies, b.inaccuracies);
  EXPECT_EQ(a.comm, b.comm);
  EXPECT_EQ(a.medium.delivered, b.medium.delivered);
  EXPECT_EQ(a.medium.lost, b.medium.lost);
  EXPECT_EQ(a.events_executed, b.events_executed);
  ASSERT_EQ(a.series.size(), b.series.size());
  for (std::size_t i = 0; i < a.series.size(); ++i) {
    EXPECT_EQ(a.series[i].cum_blocks, b.series[i].cum_blocks);
    EXPECT_EQ(a.series[i].integrated, b.series[i].integrated);
    EXPECT_EQ(a.series[i].delivered, b.series[i].delivered);
  }
}

TEST(Threads, EveryControllerGivesTheSameRunAtOneTwoAndFourThreads) {
  for (const char* c : {"utility", "rcs", "crw", "silent", "fordyca"}) {
    SCOPED_TRACE(c);
    const RunResult one = run_split(two_phase(c, 1500, 1));
    EXPECT_GT(one.blocks, 0u);
    for (int t : {2, 4}) expect_identical(one, run_split(two_phase(c, 1500, t)));
  }
}

TEST(Threads, ALossyJitteredOccludedChannelGivesTheSameRun) {
  for (const char* spec :
       {"occlude | range(2) | bernoulli(0.2) | delay(exp, 300ms)", "range(2) | collide(airtime=50ms)"}) {
    SCOPED_TRACE(spec);
    ModelConfig m = two_phase("utility", 1200, 1);
    m.channel.spec = spec;
    const RunResult one = run_split(m);
    m.run.threads = 2;
    expect_identical(one, run_split(m));
    m.run.threads = 3;
    expect_identical(one, run_split(m));
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Threads, RecordingPcapAndTraceAreByteIdentical) {
  const fs::path dir = fs::temp_directory_path() / ("waggle_threads_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<std::string> records, pcaps, traces;
  for (int t : {1, 2, 4}) {
    const std::string tag = std::to_string(t);
    std::string record;
    RunOptions o;
    o.pcap_path = (dir / (tag + ".pcap")).string();
    o.trace_path = (dir / (tag + ".csv")).string();
    o.record_sink = [&record](std::string_view bytes) { record.append(bytes); };
    o.record_beliefs = {3};
    run_split(two_phase("utility", 400, t), o);
    records.push_back(record);
    pcaps.push_back(slurp(o.pcap_path));
    traces.push_back(slurp(o.trace_path));
  }
  fs::remove_all(dir);
  ASSERT_GT(records[0].size(), 1000u);
  ASSERT_GT(pcaps[0].size(), 1000u);
  ASSERT_GT(traces[0].size(), 1000u);
  for (std::size_t i = 1; i < records.size(); ++i) {
    EXPECT_TRUE(records[i] == records[0]) << "recording differs at run " << i;
    EXPECT_TRUE(pcaps[i] == pcaps[0]) << "pcap differs at run " << i;
    EXPECT_TRUE(traces[i] == traces[0]) << "trace differs at run " << i;
  }
}

// The two-phase update is a different model from the sequential one (robots
// sense the tick's starting state), so its runs differ; one thread of it is
// still the reference every thread count must meet.
// A swarm large enough to be split by default gives the same run as one
// thread (2 x 2,048 robots in the paper's density, a short run).
TEST(Threads, ALargeSwarmIsSplitByDefaultAndGivesTheSameRun) {
  ModelConfig m = two_phase("utility", 40, 1);
  m.robots.count = 4200;
  m.arena.width_m = 120.0;
  m.arena.height_m = 60.0;
  m.arena.cell_m = 0.5;
  m.arena.nest_center_x_m = 12.0;
  m.arena.nest_center_y_m = 30.0;
  m.arena.nest_width_m = 12.0;
  m.arena.nest_height_m = 48.0;
  m.arena.source_x0_m = 100.0;
  m.arena.source_x1_m = 112.0;
  m.arena.source_y0_m = 2.0;
  m.arena.source_y1_m = 58.0;
  m.robots.start_x0_m = 10.0;
  m.robots.start_x1_m = 110.0;
  m.robots.start_y0_m = 10.0;
  m.robots.start_y1_m = 50.0;
  const RunResult one = run_once(m);
  EXPECT_GT(one.comm.integrated, 0u);
  m.run.threads = 2;
  expect_identical(one, run_once(m));
}

TEST(Threads, TwoPhaseIsAnUpdateOfItsOwn) {
  ModelConfig m = two_phase("utility", 1500, 1);
  const RunResult two = run_once(m);
  m.run.update = UpdateMode::kSequential;
  EXPECT_NE(run_once(m).hash, two.hash);
}

TEST(Threads, ThreadsNeedTheTwoPhaseUpdateInSyncMode) {
  ModelConfig m;
  m.run.threads = 2;
  try {
    m.validate();
    FAIL() << "run.threads = 2 under the sequential update was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("run.threads"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("two_phase"), std::string::npos) << e.what();
  }
  EXPECT_THROW(run_once(m), std::invalid_argument);
  m.run.update = UpdateMode::kTwoPhase;
  EXPECT_NO_THROW(m.validate());
  m.run.mode = TickMode::kAsync;
  try {
    m.validate();
    FAIL() << "two_phase in async mode was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("run.update"), std::string::npos) << e.what();
  }
  Scenario s;
  for (const char* bad : {"run.threads=0", "run.threads=257", "run.threads=two", "run.update=parallel"}) {
    try {
      apply_overrides(s, {Override(bad)});
      FAIL() << bad << " was accepted";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(bad).substr(0, std::string(bad).find('='))),
                std::string::npos)
          << e.what();
    }
  }
}

// The thread count is no part of a run's fingerprint (a journalled run
// resumes at another count); the update is, when it is not the default.
TEST(Threads, TheThreadCountIsNoPartOfAFingerprint) {
  Scenario s;
  s.name = "f";
  const std::string sequential = run_fingerprint(s, 5);
  s.model.run.update = UpdateMode::kTwoPhase;
  const std::string one = run_fingerprint(s, 5);
  EXPECT_NE(one, sequential);
  s.model.run.threads = 4;
  EXPECT_EQ(run_fingerprint(s, 5), one);
}

}  // namespace
}  // namespace waggle::experiment
