// Recordings (experiment/recording.h, experiment/recorder.h): the format
// round-trips and refuses damaged files; a recorded run has the results of an
// unrecorded one; what a recording says agrees with the run's series and
// counters, link by link.

#include "experiment/recording.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "experiment/recorder.h"
#include "experiment/runner.h"

#include <nlohmann/json.hpp>

namespace waggle::experiment {
namespace {

using namespace scenario;

namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path dir = fs::temp_directory_path() /
                       ("waggle_record_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }

std::string small_header() {
  return R"({"format":"waggle-recording","ticks":10,"tick_ms":200,"record_every":1,"robots":{"count":2},"arena":{"blocks":1,"cols":4,"rows":3},"stages":["bernoulli"]})";
}

std::string small_file(bool compress = false) {
  std::string out = FrameEncoder::file_start(small_header());
  TickFrame t;
  t.tick = 5;
  t.blocks = 1;
  t.inaccuracies = 7;
  t.robots.resize(2);
  t.robots[0].x = 1.5f;
  t.robots[0].y = 2.25f;
  t.robots[0].heading = 0.5f;
  t.robots[0].state = 3;
  t.robots[0].carrying = 1;
  t.robots[1].x = 0.1f;
  t.robots[1].y = 0.2f;
  t.robots[1].heading = -3.0f;
  t.block_cells = {-1};
  RecordedBroadcast b;
  b.sender = 1;
  b.sent_ns = 800'000'000;
  b.bytes = {1, 2, 3, 4, 5, 6};
  b.travelling = 2;
  b.links = {{0, kVerdictIntegrated, 0}, {0, kVerdictLostBase, 0}, {0, kVerdictStale, 3}};
  t.broadcasts = {b};
  FrameEncoder::tick(out, t, compress);
  FrameEncoder::nodes(out, NodesFrame{5, {{2, 3.5f, -1.25f}, {4, 0.0f, 7.0f}}});
  FrameEncoder::belief(out, BeliefFrame{5, 1, true, {{11, 2, 1, 0.75f}, {3, 1, 0, 0.0f}}});
  FrameEncoder::sample(out, SampleFrame{5, {1, 2, 3}});
  FrameEncoder::end(out, EndFrame{1, 7, 0xabcdef, 5});
  return out;
}

class RecordingRoundTrip : public ::testing::TestWithParam<bool> {};

TEST_P(RecordingRoundTrip, ReadsWhatWasWritten) {
  const Recording r = read_recording(bytes_of(small_file(GetParam())));
  EXPECT_EQ(r.version, kRecordingVersion);
  EXPECT_EQ(r.robots, 2u);
  ASSERT_EQ(r.ticks.size(), 1u);
  const TickFrame& t = r.ticks[0];
  EXPECT_EQ(t.tick, 5);
  EXPECT_EQ(t.inaccuracies, 7u);
  EXPECT_EQ(t.robots[0].x, 1.5f);
  EXPECT_EQ(t.robots[0].y, 2.25f);
  EXPECT_EQ(t.robots[0].state, 3);
  EXPECT_EQ(t.robots[0].carrying, 1);
  EXPECT_EQ(t.robots[1].heading, -3.0f);
  EXPECT_EQ(t.block_cells, std::vector<std::int32_t>{-1});
  ASSERT_EQ(t.broadcasts.size(), 1u);
  EXPECT_EQ(t.broadcasts[0].sent_ns, 800'000'000);
  EXPECT_EQ(t.broadcasts[0].bytes, (std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(t.broadcasts[0].travelling, 2u);
  ASSERT_EQ(t.broadcasts[0].links.size(), 3u);
  // Links come back sorted by receiver, then verdict.
  EXPECT_EQ(t.broadcasts[0].links[0].verdict, kVerdictIntegrated);
  EXPECT_EQ(t.broadcasts[0].links[1].verdict, kVerdictStale);
  EXPECT_EQ(t.broadcasts[0].links[1].flags, 3);
  EXPECT_EQ(t.broadcasts[0].links[2].verdict, kVerdictLostBase);
  ASSERT_EQ(r.nodes.size(), 1u);
  EXPECT_EQ(r.nodes[0].tick, 5);
  ASSERT_EQ(r.nodes[0].nodes.size(), 2u);
  EXPECT_EQ(r.nodes[0].nodes[0].id, 2u);
  EXPECT_EQ(r.nodes[0].nodes[0].x, 3.5f);
  EXPECT_EQ(r.nodes[0].nodes[0].y, -1.25f);
  EXPECT_EQ(r.nodes[0].nodes[1].id, 4u);
  ASSERT_EQ(r.beliefs.size(), 1u);
  EXPECT_TRUE(r.beliefs[0].keyframe);
  EXPECT_EQ(r.beliefs[0].cells[0].cell, 11u);
  EXPECT_EQ(r.beliefs[0].cells[0].tau, 0.75f);
  ASSERT_EQ(r.samples.size(), 1u);
  EXPECT_EQ(r.samples[0].values, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(r.end.hash, 0xabcdefu);
  EXPECT_EQ(r.end.ticks, 5);
}

INSTANTIATE_TEST_SUITE_P(PlainAndCompressed, RecordingRoundTrip, ::testing::Bool());

TEST(Recording, EveryTruncationIsRefusedWithAReason) {
  for (bool compress : {false, true}) {
  const std::string whole = small_file(compress);
  for (std::size_t n = 0; n < whole.size(); ++n) {
    try {
      (void)read_recording(bytes_of(whole.substr(0, n)));
      ADD_FAILURE() << "a file cut to " << n << " bytes was read";
    } catch (const RecordingError& e) {
      EXPECT_NE(std::string(e.what()).find("recording"), std::string::npos);
    }
  }
  }
  // A compressed frame whose bytes are damaged.
  std::string bad = small_file(true);
  const std::size_t tick_at = 16 + small_header().size();
  bad[tick_at + 5 + 4 + 6] = static_cast<char>(bad[tick_at + 5 + 4 + 6] ^ 0x5a);
  EXPECT_THROW((void)read_recording(bytes_of(bad)), RecordingError);
}

TEST(Recording, RefusesAnotherVersionAndBadHeaders) {
  std::string f = small_file();
  const std::uint32_t v2 = 2;
  std::memcpy(f.data() + 8, &v2, 4);
  try {
    (void)read_recording(bytes_of(f));
    ADD_FAILURE() << "version 2 was read";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("version 2"), std::string::npos) << e.what();
  }
  std::string magic = small_file();
  magic[0] = 'X';
  EXPECT_THROW((void)read_recording(bytes_of(magic)), RecordingError);
  for (const char* header :
       {"[1,2]", "{\"format\":\"other\"}", "not json",
        R"({"format":"waggle-recording","robots":{"count":-1},"arena":{"blocks":1,"cols":4,"rows":3},"stages":[]})",
        R"({"format":"waggle-recording","robots":{"count":2},"arena":{"blocks":1,"cols":4},"stages":[]})"}) {
    std::string out = FrameEncoder::file_start(header);
    FrameEncoder::end(out, EndFrame{});
    EXPECT_THROW((void)read_recording(bytes_of(out)), RecordingError) << header;
  }
}

// Item 7: a header whose ticks, tick_ms or record_every is 0 (a page would
// divide by it) or missing is refused, naming the key.
TEST(Recording, AHeaderWithZeroTicksTickMsOrRecordEveryIsRefused) {
  for (const char* key : {"\"ticks\":10", "\"tick_ms\":200", "\"record_every\":1"}) {
    for (const bool drop : {false, true}) {
      std::string header = small_header();
      const std::string k(key);
      const std::string zero = k.substr(0, k.find(':') + 1) + "0";
      header.replace(header.find(k), k.size() + (drop ? 1 : 0), drop ? "" : zero);
      std::string out = FrameEncoder::file_start(header);
      FrameEncoder::end(out, EndFrame{});
      try {
        (void)read_recording(bytes_of(out));
        ADD_FAILURE() << header;
      } catch (const RecordingError& e) {
        EXPECT_NE(std::string(e.what()).find(k.substr(1, k.find('"', 1) - 1)), std::string::npos) << e.what();
      }
    }
  }
}

TEST(Recording, RefusesFramesThatDisagreeWithTheHeader) {
  const auto refused = [](const TickFrame& t, const std::string& what) {
    std::string out = FrameEncoder::file_start(small_header());
    FrameEncoder::tick(out, t);
    FrameEncoder::end(out, EndFrame{});
    try {
      (void)read_recording(bytes_of(out));
      ADD_FAILURE() << "read a frame with " << what;
    } catch (const RecordingError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  TickFrame ok;
  ok.robots.resize(2);
  ok.block_cells = {3};
  TickFrame t = ok;
  t.robots = std::vector<RecordedRobot>(3);
  refused(t, "3 robots");
  t = ok;
  t.block_cells = {12};
  refused(t, "block cell 12");
  t = ok;
  t.robots[1].state = 6;
  refused(t, "robot state 6");
  t = ok;
  t.broadcasts.push_back(RecordedBroadcast{0, 0, {1}, 0, {{1, 17, 0}}});  // stage 1 of 1
  refused(t, "link verdict 17");
  t = ok;
  t.broadcasts.push_back(RecordedBroadcast{0, 0, {1}, 0, {{2, 1, 0}}});
  refused(t, "receiver");
  // A nodes frame naming a robot (ids 0..1) as an external node.
  {
    std::string nodes = FrameEncoder::file_start(small_header());
    FrameEncoder::tick(nodes, ok);
    FrameEncoder::nodes(nodes, NodesFrame{0, {{1, 0.0f, 0.0f}}});
    FrameEncoder::end(nodes, EndFrame{});
    try {
      (void)read_recording(bytes_of(nodes));
      ADD_FAILURE() << "read a node with a robot's id";
    } catch (const RecordingError& e) {
      EXPECT_NE(std::string(e.what()).find("external node 1 has a robot's id"), std::string::npos) << e.what();
    }
  }
  // An unknown frame type, and ticks that go back.
  std::string out = FrameEncoder::file_start(small_header());
  out += std::string("\0\0\0\0\x09", 5);
  FrameEncoder::end(out, EndFrame{});
  EXPECT_THROW((void)read_recording(bytes_of(out)), RecordingError);
  out = FrameEncoder::file_start(small_header());
  t = ok;
  t.tick = 10;
  FrameEncoder::tick(out, t);
  t.tick = 5;
  FrameEncoder::tick(out, t);
  FrameEncoder::end(out, EndFrame{});
  EXPECT_THROW((void)read_recording(bytes_of(out)), RecordingError);
}

ModelConfig short_run(const char* controller, std::int64_t ticks, std::uint64_t seed) {
  ModelConfig m;
  m.comm.controller = controller;
  m.run.ticks = ticks;
  m.run.seed = seed;
  return m;
}

TEST(Recorder, RecordingChangesNoResult) {
  const fs::path dir = temp_dir();
  // The golden runs (tests/experiment/runner_test.cc), and a stochastic,
  // jittered, colliding channel in both tick modes.
  std::vector<ModelConfig> configs = {short_run("utility", 3000, 1), short_run("rcs", 3000, 1),
                                      short_run("crw", 3000, 1)};
  for (TickMode mode : {TickMode::kSync, TickMode::kAsync}) {
    ModelConfig m = short_run("utility", 400, 3);
    m.channel.spec = "range(2) | bernoulli(0.3) | duplicate(0.1, 50ms) | delay(exp, 0.4s) | collide(5ms)";
    m.run.mode = mode;
    configs.push_back(m);
  }
  const std::uint64_t golden[] = {0x1a2bf6c12006f7b0ull, 0x9a37a8522456a29full, 0xf5908fc3bad64226ull};
  for (std::size_t i = 0; i < configs.size(); ++i) {
    SCOPED_TRACE(i);
    RunOptions o;
    o.record_path = (dir / "r.wgr").string();
    o.record_every = 7;
    // crw keeps no beliefs (a request for them is refused).
    if (configs[i].comm.controller != "crw") o.record_beliefs = {3};
    const RunResult plain = run_once(configs[i]);
    const RunResult recorded = run_once(configs[i], o);
    if (i < 3) {
      EXPECT_EQ(plain.hash, golden[i]);
    }
    EXPECT_EQ(recorded.hash, plain.hash);
    EXPECT_EQ(recorded.events_executed, plain.events_executed);
    EXPECT_EQ(recorded.comm, plain.comm);
    const Recording r = read_recording_file(o.record_path);
    EXPECT_EQ(r.end.hash, plain.hash);
    EXPECT_EQ(r.end.blocks, plain.blocks);
    EXPECT_EQ(r.ticks.size(), static_cast<std::size_t>(configs[i].run.ticks / 7 + 1));
    EXPECT_FALSE(fs::exists(o.record_path + ".partial"));
  }
}

// Every tick frame's B and I are the run's at that tick: equal to the series
// rows where both exist, and sample frames are the series rows.
TEST(Recorder, TicksAndSamplesAgreeWithTheSeries) {
  const fs::path dir = temp_dir();
  ModelConfig m = short_run("utility", 2000, 5);
  m.run.sample_every_ticks = 100;
  RunOptions o;
  o.record_path = (dir / "r.wgr").string();
  o.record_every = 50;
  const RunResult res = run_once(m, o);
  const Recording r = read_recording_file(o.record_path);
  ASSERT_EQ(r.samples.size(), res.series.size());
  std::map<std::int64_t, const TickFrame*> at;
  for (const TickFrame& t : r.ticks) at[t.tick] = &t;
  EXPECT_EQ(at.at(0)->blocks, 0u);
  for (std::size_t i = 0; i < res.series.size(); ++i) {
    const IntervalRow& row = res.series[i];
    EXPECT_EQ(r.samples[i].tick, row.tick);
    for (std::size_t k = 0; k < std::size(kIntervalRowFields); ++k) {
      EXPECT_EQ(r.samples[i].values[k], kIntervalRowFields[k].of(row));
    }
    ASSERT_TRUE(at.count(row.tick)) << row.tick;
    EXPECT_EQ(at[row.tick]->blocks, row.cum_blocks) << row.tick;
    EXPECT_EQ(at[row.tick]->inaccuracies, row.cum_inaccuracies) << row.tick;
  }
  for (const TickFrame& t : r.ticks) {
    ASSERT_EQ(t.robots.size(), static_cast<std::size_t>(m.robots.count));
    for (const RecordedRobot& rb : t.robots) {
      EXPECT_GE(rb.x, 0.0f);
      EXPECT_LE(rb.x, static_cast<float>(m.arena.width_m));
    }
    // Carried blocks are off the grid, and the robots carrying them say so.
    int carried = 0, carriers = 0;
    for (std::int32_t c : t.block_cells) carried += c < 0;
    for (const RecordedRobot& rb : t.robots) carriers += rb.carrying != 0;
    EXPECT_EQ(carried, carriers) << t.tick;
  }
}

// With every tick recorded, the links' verdicts add up to the run's counters:
// the medium's (delivered, lost per stage, collided) and the robots'
// (integrated, stale, discarded by the receive draw).
TEST(Recorder, EveryLinkVerdictAddsUpToTheCounters) {
  const fs::path dir = temp_dir();
  for (const char* spec :
       {"ideal", "range(2) | bernoulli(0.2) | gilbert(loss=0.3, burst=4) | corrupt(0.05) | delay(exp, 0.3s)",
        "range(1.5) | duplicate(0.2, 30ms) | delay(uniform, 0.1s, 0.5s) | collide(20ms)"}) {
    SCOPED_TRACE(spec);
    ModelConfig m = short_run("utility", 300, 2);
    m.channel.spec = spec;
    m.comm.beta_receive = 0.7;  // some inboxes are discarded
    RunOptions o;
    o.record_path = (dir / "r.wgr").string();
    o.record_every = 1;
    const RunResult res = run_once(m, o);
    const Recording r = read_recording_file(o.record_path);
    std::uint64_t by[256] = {};
    std::uint64_t links = 0, sent = 0, travelling = 0, at_end = 0;
    for (const TickFrame& t : r.ticks) {
      sent += t.broadcasts.size();
      for (const RecordedBroadcast& b : t.broadcasts) {
        travelling += b.travelling;
        for (const RecordedLink& l : b.links) {
          ++by[l.verdict];
          ++links;
          if ((l.flags & kLinkInFlightAtEnd) != 0) {
            ++at_end;
            EXPECT_EQ(l.verdict, kVerdictPending);
          }
        }
      }
    }
    EXPECT_EQ(sent, res.medium.sent);
    EXPECT_EQ(links + travelling, res.medium.offered + res.medium.duplicated);
    // In flight at the end: listed (none left travelling within resolve_ticks).
    EXPECT_EQ(travelling, 0u);
    EXPECT_EQ(at_end, res.medium.in_flight);
    EXPECT_EQ(by[kVerdictIntegrated], res.comm.integrated);
    EXPECT_EQ(by[kVerdictStale], res.comm.rejected_stale);
    EXPECT_EQ(by[kVerdictDiscarded], res.comm.discarded_receive);
    EXPECT_EQ(by[kVerdictCollided], res.medium.collided);
    EXPECT_EQ(by[kVerdictMalformed] + by[kVerdictMinTau] + by[kVerdictState],
              res.comm.rejected_malformed + res.comm.rejected_min_tau + res.comm.rejected_state);
    // Delivered in the last tick and never read, or in flight at the end.
    EXPECT_EQ(by[kVerdictPending], res.medium.delivered - res.comm.received + at_end);
    for (std::size_t k = 0; k < res.medium.lost_by_stage.size(); ++k) {
      EXPECT_EQ(by[kVerdictLostBase + k], res.medium.lost_by_stage[k].second) << res.medium.lost_by_stage[k].first;
    }
    EXPECT_GT(by[kVerdictIntegrated], 0u);
  }
}

// The last tick's broadcasts are still in flight when the run ends (a
// channel's latency of one tick delivers them at the next tick's start,
// which never comes): the last frame lists each of their links, as pending
// with kLinkInFlightAtEnd, to the receivers the medium was carrying them to,
// and none is left travelling. Under set 9's channel and a long delay too.
TEST(Recorder, TheLastFrameListsTheLinksStillInFlight) {
  const fs::path dir = temp_dir();
  for (const char* spec : {"", "range(2) | delay(const, 0.5s)", "range(2) | bernoulli(0.3) | delay(exp, 0.2s)"}) {
    SCOPED_TRACE(spec);
    ModelConfig m = short_run("utility", 200, 3);
    if (*spec != 0) m.channel.spec = spec;
    RunOptions o;
    o.record_path = (dir / "end.wgr").string();
    o.record_every = 5;
    const RunResult res = run_once(m, o);
    const RunResult plain = run_once(m);
    EXPECT_EQ(res.hash, plain.hash);
    EXPECT_EQ(res.medium.in_flight, plain.medium.in_flight);
    const Recording r = read_recording_file(o.record_path);
    const TickFrame& last = r.ticks.back();
    ASSERT_EQ(last.tick, 200);
    ASSERT_GT(last.broadcasts.size(), 0u);
    std::uint64_t listed = 0, at_end = 0;
    for (const RecordedBroadcast& b : last.broadcasts) {
      EXPECT_EQ(b.travelling, 0u);
      for (const RecordedLink& l : b.links) {
        ++listed;
        if ((l.flags & kLinkInFlightAtEnd) != 0) {
          ++at_end;
          EXPECT_EQ(l.verdict, kVerdictPending);
          EXPECT_NE(l.receiver, b.sender);
        }
      }
    }
    EXPECT_GT(at_end, 0u);
    EXPECT_GT(listed, last.broadcasts.size());
    // Every frame in flight at the end is one of the recording's links (the
    // recorded ticks' sends; the others' are not recorded).
    std::uint64_t all_at_end = 0;
    for (const TickFrame& t : r.ticks) {
      for (const RecordedBroadcast& b : t.broadcasts) {
        for (const RecordedLink& l : b.links) all_at_end += (l.flags & kLinkInFlightAtEnd) != 0;
      }
    }
    EXPECT_LE(all_at_end, res.medium.in_flight);
    if (*spec == 0) {
      EXPECT_EQ(at_end, res.medium.in_flight);  // one tick's latency: all from the last tick
    }
  }
}

// One robot's belief frames rebuilt from deltas (every 5 ticks, a keyframe
// every 100 frames) equal the keyframes of the same run recorded every tick
// (a keyframe every 100 ticks): deltas list every cell that changed other
// than by decay.
TEST(Recorder, BeliefDeltasRebuildTheBeliefs) {
  const fs::path dir = temp_dir();
  ModelConfig m = short_run("utility", 1000, 4);
  RunOptions o;
  o.record_path = (dir / "deltas.wgr").string();
  o.record_every = 5;
  o.record_beliefs = {7};
  (void)run_once(m, o);
  RunOptions every_tick = o;
  every_tick.record_path = (dir / "keys.wgr").string();
  every_tick.record_every = 1;
  (void)run_once(m, every_tick);
  const Recording deltas = read_recording_file(o.record_path);
  const Recording keys = read_recording_file(every_tick.record_path);
  ASSERT_EQ(deltas.beliefs.size(), deltas.ticks.size());
  struct Cell {
    std::uint8_t state = 0, block = 0;
    double tau = 0;
    std::int64_t tick = 0;
  };
  std::map<std::int64_t, std::vector<Cell>> truth;  // tick -> every cell
  const std::size_t cells = std::size_t{keys.cols} * keys.rows;
  for (const BeliefFrame& f : keys.beliefs) {
    if (!f.keyframe) continue;
    std::vector<Cell>& g = truth[f.tick];
    g.resize(cells);
    for (const BeliefCell& c : f.cells) g[c.cell] = Cell{c.state, c.block, c.tau, f.tick};
  }
  ASSERT_GE(truth.size(), 10u);
  std::vector<Cell> grid(cells);
  const double keep = 1.0 - m.memory.rho;
  int compared = 0, known = 0;
  for (const BeliefFrame& f : deltas.beliefs) {
    EXPECT_EQ(f.robot, 7u);
    if (f.keyframe) grid.assign(cells, Cell{});
    for (const BeliefCell& c : f.cells) grid[c.cell] = Cell{c.state, c.block, c.tau, f.tick};
    const auto it = truth.find(f.tick);
    if (it == truth.end() || f.keyframe) continue;
    ++compared;
    for (std::size_t i = 0; i < cells; ++i) {
      const Cell& want = it->second[i];
      EXPECT_EQ(grid[i].state, want.state) << "cell " << i << " tick " << f.tick;
      EXPECT_EQ(grid[i].block, want.block) << "cell " << i << " tick " << f.tick;
      const double tau = grid[i].tau * std::pow(keep, static_cast<double>(f.tick - grid[i].tick));
      EXPECT_NEAR(tau, want.tau, 1e-5) << "cell " << i << " tick " << f.tick;
      known += want.state != 0;
    }
  }
  EXPECT_GE(compared, 8);
  EXPECT_GT(known, 100);
}

TEST(Recorder, AFailedRunLeavesNoFile) {
  const fs::path dir = temp_dir();
  ModelConfig m = short_run("utility", 200, 1);
  std::atomic<bool> stop{true};
  RunOptions o;
  o.record_path = (dir / "r.wgr").string();
  o.stop = &stop;
  EXPECT_THROW((void)run_once(m, o), RunAbandoned);
  EXPECT_FALSE(fs::exists(o.record_path));
  EXPECT_FALSE(fs::exists(o.record_path + ".partial"));
  o.stop = nullptr;
  o.record_path = (dir / "no_such_folder" / "r.wgr").string();
  EXPECT_THROW((void)run_once(m, o), std::runtime_error);
  o.record_path = (dir / "r.wgr").string();
  o.record_beliefs = {m.robots.count};
  EXPECT_THROW((void)run_once(m, o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(o.record_path));
  EXPECT_FALSE(fs::exists(o.record_path + ".partial"));
}

// The recorder refuses what output.record_beliefs refuses, naming the key:
// an id out of range, an id twice, and any robot whose controller keeps no
// beliefs (crw remembers nothing), and leaves no file.
TEST(Recorder, RefusesBeliefRobotsItCannotRecord) {
  const fs::path dir = temp_dir();
  const auto refusal = [&](const ModelConfig& m, std::vector<int> ids) {
    RunOptions o;
    o.record_path = (dir / "r.wgr").string();
    o.record_beliefs = std::move(ids);
    try {
      (void)run_once(m, o);
    } catch (const std::invalid_argument& e) {
      EXPECT_FALSE(fs::exists(o.record_path));
      EXPECT_FALSE(fs::exists(o.record_path + ".partial"));
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const ModelConfig m = short_run("utility", 20, 1);
  EXPECT_EQ(refusal(m, {0, m.robots.count}),
            "output.record_beliefs: robot " + std::to_string(m.robots.count) + " does not exist (robots.count = " +
                std::to_string(m.robots.count) + ", ids 0.." + std::to_string(m.robots.count - 1) + ")");
  EXPECT_EQ(refusal(m, {-2}).find("output.record_beliefs: robot -2 does not exist"), 0u);
  EXPECT_EQ(refusal(m, {4, 2, 4}), "output.record_beliefs: robot 4 is listed twice");
  EXPECT_NE(refusal(short_run("crw", 20, 1), {1}).find("output.record_beliefs: the controller keeps no beliefs"),
            std::string::npos);
  RunOptions none;
  none.record_path = (dir / "crw.wgr").string();
  EXPECT_NO_THROW((void)run_once(short_run("crw", 20, 1), none));  // crw without beliefs records
}

// Two robots' beliefs: each robot's own keyframes and changes, both
// rebuilding what the same run recorded every tick holds for that robot, and
// the header naming both (belief_robot the first, for older readers).
TEST(Recorder, RecordsSeveralRobotsBeliefs) {
  const fs::path dir = temp_dir();
  ModelConfig m = short_run("utility", 600, 4);
  RunOptions o;
  o.record_path = (dir / "two.wgr").string();
  o.record_every = 5;
  o.record_beliefs = {9, 2};
  const RunResult plain = run_once(m);
  const RunResult recorded = run_once(m, o);
  EXPECT_EQ(recorded.hash, plain.hash);
  const Recording r = read_recording_file(o.record_path);
  const auto header = nlohmann::json::parse(r.header_json);
  EXPECT_EQ(header["belief_robot"], 9);
  EXPECT_EQ(header["belief_robots"], nlohmann::json::array({9, 2}));
  std::map<std::uint32_t, std::vector<const BeliefFrame*>> of;
  for (const BeliefFrame& f : r.beliefs) of[f.robot].push_back(&f);
  ASSERT_EQ(of.size(), 2u);
  for (std::uint32_t robot : {9u, 2u}) {
    SCOPED_TRACE(robot);
    const auto& frames = of[robot];
    ASSERT_EQ(frames.size(), r.ticks.size());  // one a recorded tick, each robot
    EXPECT_TRUE(frames.front()->keyframe);
    // Robot `robot` alone, recorded the same way: the same frames.
    RunOptions one = o;
    one.record_path = (dir / ("one" + std::to_string(robot) + ".wgr")).string();
    one.record_beliefs = {static_cast<int>(robot)};
    (void)run_once(m, one);
    const Recording alone = read_recording_file(one.record_path);
    ASSERT_EQ(alone.beliefs.size(), frames.size());
    std::size_t cells = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(frames[i]->tick, alone.beliefs[i].tick);
      EXPECT_EQ(frames[i]->keyframe, alone.beliefs[i].keyframe);
      ASSERT_EQ(frames[i]->cells.size(), alone.beliefs[i].cells.size()) << "tick " << frames[i]->tick;
      for (std::size_t k = 0; k < frames[i]->cells.size(); ++k) {
        EXPECT_EQ(frames[i]->cells[k].cell, alone.beliefs[i].cells[k].cell);
        EXPECT_EQ(frames[i]->cells[k].state, alone.beliefs[i].cells[k].state);
        EXPECT_EQ(frames[i]->cells[k].tau, alone.beliefs[i].cells[k].tau);
      }
      cells += frames[i]->cells.size();
    }
    EXPECT_GT(cells, 50u);
  }
  EXPECT_NE(of[9].back()->cells.size() + of[2].back()->cells.size(), 0u);
}

}  // namespace
}  // namespace waggle::experiment
