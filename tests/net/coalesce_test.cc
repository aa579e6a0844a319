// Coalesced deliveries (Medium::coalesce_deliveries): one kernel event per
// tick window must leave every inbox, trace row and counter as one event per
// arrival time leaves them, for an owner that sends and reads at slot
// boundaries and samples 1 ns before them (the runner's sync mode).

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/rng.h"
#include "net/medium.h"

namespace waggle::net {
namespace {

namespace fs = std::filesystem;

const core::Time kSlot = core::Time::ms(100);

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A random workload on `nodes` nodes that move every slot: each node sends
// with probability 0.6 at every boundary. Everything the owner can observe
// goes into the returned log: each inbox (bytes and arrival time) at each
// boundary, and the counters 1 ns before it.
struct Observed {
  std::string log;
  std::string trace;
  std::uint64_t events = 0;
  std::uint64_t delivered = 0;
};

struct Driver {
  Driver(const std::string& spec, bool coalesce, int nodes_)
      : m(sim, parse_channel(spec), 11, kSlot), nodes(nodes_) {
    m.coalesce_deliveries(coalesce);
    for (int i = 0; i < nodes; ++i) m.add_node();
    move_all();
  }
  void move_all() {
    for (int i = 0; i < nodes; ++i)
      m.set_position(static_cast<NodeId>(i), place.uniform(0.0, 5.0), place.uniform(0.0, 5.0));
  }
  void sample(int k) {
    const MediumCounters& c = m.counters();
    log << "c" << k << ' ' << c.offered << ' ' << c.delivered << ' ' << c.lost << ' ' << c.corrupted << ' '
        << c.duplicated << ' ' << c.in_flight << '\n';
  }
  void tick(int k, bool last) {
    for (int i = 0; i < nodes; ++i) {
      RadioPort& p = m.port(static_cast<NodeId>(i));
      for (const Received& r : p.inbox()) {
        log << k << ' ' << i << ' ' << r.arrived.count_ns();
        for (std::uint8_t b : r.bytes) log << ' ' << int{b};
        log << '\n';
      }
      p.clear_inbox();
    }
    if (last) return;
    for (int i = 0; i < nodes; ++i) {
      if (talk.uniform01() < 0.6) {
        m.port(static_cast<NodeId>(i))
            .send(Frame{static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(k), 3, 0, 1, 0x80});
      }
    }
    move_all();
  }
  core::Simulator sim;
  Medium m;
  int nodes;
  core::Rng place{5, "test.place"};
  core::Rng talk{6, "test.talk"};
  std::ostringstream log;
};

Observed run(const std::string& spec, bool coalesce, const fs::path& trace, int slots = 120, int nodes = 30) {
  Driver d(spec, coalesce, nodes);
  EXPECT_EQ(d.m.coalescing(), coalesce);
  d.m.open_trace(trace.string());
  Driver* dp = &d;
  for (int k = 0; k <= slots; ++k) {
    const core::Time t = kSlot * k;
    if (k > 0) d.sim.schedule_at(t - core::Time::ns(1), core::EventClass::kSample, [dp, k] { dp->sample(k); });
    d.sim.schedule_at(t, core::EventClass::kTick, [dp, k, slots] { dp->tick(k, k == slots); });
  }
  d.sim.run_until(kSlot * slots - core::Time::ns(1));
  d.m.close_traces();
  Observed o;
  o.log = d.log.str();
  o.trace = slurp(trace);
  o.events = d.sim.executed();
  o.delivered = d.m.counters().delivered;
  return o;
}

// "" when equal, else the first line where they differ (the logs are long).
std::string first_difference(const std::string& a, const std::string& b) {
  if (a == b) return "";
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = static_cast<bool>(std::getline(ia, la)), gb = static_cast<bool>(std::getline(ib, lb));
    if (!ga || !gb || la != lb) {
      return "line " + std::to_string(line) + ": '" + (ga ? la : "<end>") + "' vs '" + (gb ? lb : "<end>") + "'";
    }
  }
}

class MediumCoalesce : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("waggle_coalesce_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Jitter within and across slots, latencies landing on boundaries exactly
// (const 200 ms, uniform from 0), zero latency, duplicates (a copy later),
// corruption, losses and occlusion: the same observations both ways, in far
// fewer events.
TEST_F(MediumCoalesce, SameInboxesTracesAndCountersAsOneEventPerArrival) {
  const char* specs[] = {
      "range(2) | delay(exp, 1s)",
      "range(2) | delay(exp, 10ms)",
      "range(2.5) | bernoulli(0.3) | delay(const, 200ms)",
      "range(2) | delay(uniform, 0, 300ms)",
      "range(2) | delay(const, 0)",
      "range(2) | duplicate(0.3, 50ms) | corrupt(0.2, 3) | delay(normal, 150ms, 80ms)",
      "occlude | range(3) | gilbert(0.1, 0.3) | delay(exp, 250ms)",
  };
  for (const char* spec : specs) {
    SCOPED_TRACE(spec);
    const Observed each = run(spec, false, dir_ / "each.csv");
    const Observed coalesced = run(spec, true, dir_ / "coalesced.csv");
    ASSERT_GT(each.delivered, 1000u);
    EXPECT_EQ(coalesced.delivered, each.delivered);
    EXPECT_EQ(first_difference(coalesced.log, each.log), "");
    EXPECT_EQ(first_difference(coalesced.trace, each.trace), "");
    // At most two windows per slot, against one event per arrival time.
    EXPECT_LE(coalesced.events, 2u * 121u + 2u * 121u + 64u);
    if (std::string(spec).find("const") == std::string::npos) {
      EXPECT_GT(each.events, 5 * coalesced.events);
    }
  }
}

// Frames due past the end of simulated time arrive at Time::max(), coalesced
// as without (past the last slot boundary a window of its own).
TEST_F(MediumCoalesce, ArrivalPastTheEndOfTimeSaturates) {
  for (const char* spec : {"delay(const, 1000000s)", "bernoulli(0) | duplicate(1, 1000000s) | delay(const, 1000000s)",
                           "delay(uniform, 999999s, 1000000s)", "delay(exp, 1000000s)"}) {
    SCOPED_TRACE(spec);
    core::Simulator sim;
    Medium m(sim, parse_channel(spec), 3, kSlot);
    m.coalesce_deliveries(true);
    RadioPort& a = m.add_node();
    RadioPort& b = m.add_node();
    m.set_position(b.id(), 1.0, 0.0);
    const std::int64_t slot = kSlot.count_ns();
    const core::Time late = core::Time::ns((core::Time::max().count_ns() - core::Time::s(10).count_ns()) / slot * slot);
    RadioPort* ap = &a;
    sim.schedule_at(late, core::EventClass::kTick, [ap] { ap->send(Frame{1, 2, 3, 0, 1, 0x80}); });
    sim.run();
    const MediumCounters& c = m.counters();
    EXPECT_EQ(c.offered, 1u);
    EXPECT_EQ(c.in_flight, 0u);
    EXPECT_EQ(c.delivered, 1u + c.duplicated);
    ASSERT_EQ(b.inbox().size(), c.delivered);
    for (const Received& r : b.inbox()) EXPECT_EQ(r.arrived, core::Time::max());
  }
}

TEST_F(MediumCoalesce, ASendOffASlotBoundaryIsRefusedLoudly) {
  core::Simulator sim;
  Medium m(sim, parse_channel("delay(exp, 1s)"), 1, kSlot);
  m.coalesce_deliveries(true);
  RadioPort& a = m.add_node();
  m.add_node();
  sim.schedule_at(core::Time::ms(150), core::EventClass::kTick, [&a] {
    EXPECT_THROW(a.send(Frame{1, 2, 3, 0, 1, 0x80}), std::logic_error);
  });
  sim.run();
}

TEST_F(MediumCoalesce, CollisionsAndLateCallsAreNeverCoalesced) {
  core::Simulator sim;
  Medium colliding(sim, parse_channel("delay(exp, 1s) | collide(1ms)"), 1, kSlot);
  colliding.coalesce_deliveries(true);
  EXPECT_FALSE(colliding.coalescing());  // collisions depend on arrivals as they happen

  Medium late(sim, parse_channel("delay(exp, 1s)"), 1, kSlot);
  RadioPort& a = late.add_node();
  late.add_node();
  ASSERT_EQ(a.send(Frame{1, 2, 3, 0, 1, 0x80}), SendStatus::kSent);
  EXPECT_THROW(late.coalesce_deliveries(true), std::logic_error);
}

}  // namespace
}  // namespace waggle::net
