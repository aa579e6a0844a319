#include "core/simulator.h"

#include <algorithm>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.h"

namespace waggle::core {
namespace {

TEST(Simulator, EqualTimesRunByClassThenFifo) {
  Simulator sim;
  std::vector<int> order;
  auto* out = &order;
  const Time t = Time::ms(200);
  // Scheduled in an order that differs from the expected run order.
  sim.schedule_at(t, EventClass::kSample, [out] { out->push_back(30); });
  sim.schedule_at(t, EventClass::kTick, [out] { out->push_back(20); });
  sim.schedule_at(t, EventClass::kDelivery, [out] { out->push_back(10); });
  sim.schedule_at(t, EventClass::kTick, [out] { out->push_back(21); });
  sim.schedule_at(t, EventClass::kDelivery, [out] { out->push_back(11); });
  sim.schedule_at(t, EventClass::kControl, [out] { out->push_back(40); });
  sim.schedule_at(t, EventClass::kDelivery, [out] { out->push_back(12); });
  sim.run();
  EXPECT_EQ(order, (std::vector<int>{10, 11, 12, 20, 21, 30, 40}));
  EXPECT_EQ(sim.executed(), 7u);
  EXPECT_EQ(sim.executed(EventClass::kDelivery), 3u);
  EXPECT_EQ(sim.now(), t);
}

TEST(Simulator, HundredThousandRandomEventsMatchSortedReference) {
  Simulator sim;
  Rng rng(7, "test.kernel.order");
  struct Rec {
    std::int64_t t;
    int cls;
    int id;
  };
  std::vector<Rec> ref;
  std::vector<int> ran;
  auto* out = &ran;
  for (int i = 0; i < 100'000; ++i) {
    // Few distinct times, so ties (class, then FIFO) are exercised heavily.
    const auto t = static_cast<std::int64_t>(rng.below(500));
    const int cls = static_cast<int>(rng.below(kEventClassCount));
    ref.push_back({t, cls, i});
    sim.schedule_at(Time::ns(t), static_cast<EventClass>(cls), [out, i] { out->push_back(i); });
  }
  std::stable_sort(ref.begin(), ref.end(),
                   [](const Rec& a, const Rec& b) { return std::tie(a.t, a.cls) < std::tie(b.t, b.cls); });
  sim.run();
  ASSERT_EQ(ran.size(), ref.size());
  for (std::size_t k = 0; k < ref.size(); ++k) ASSERT_EQ(ran[k], ref[k].id) << "at position " << k;
}

TEST(Simulator, EventsScheduledDuringRunInterleaveCorrectly) {
  Simulator sim;
  std::vector<std::int64_t> times;
  struct Ctx {
    Simulator* sim;
    std::vector<std::int64_t>* times;
    int left;
  };
  Ctx ctx{&sim, &times, 5};
  auto* c = &ctx;
  struct Tick {
    Ctx* c;
    void operator()() const {
      c->times->push_back(c->sim->now().count_ns());
      if (--c->left > 0) c->sim->schedule_in(Time::ns(10), EventClass::kTick, Tick{c});
    }
  };
  sim.schedule_at(Time::ns(0), EventClass::kTick, Tick{c});
  sim.schedule_at(Time::ns(25), EventClass::kControl, [c] { c->times->push_back(-25); });
  sim.run();
  EXPECT_EQ(times, (std::vector<std::int64_t>{0, 10, 20, -25, 30, 40}));
}

TEST(Simulator, CancelIsLazyAndHandlesGoStale) {
  Simulator sim;
  int hits = 0;
  auto* h = &hits;
  const EventHandle a = sim.schedule_at(Time::ns(5), EventClass::kTick, [h] { *h += 1; });
  const EventHandle b = sim.schedule_at(Time::ns(6), EventClass::kTick, [h] { *h += 10; });
  EXPECT_EQ(sim.pending(), 2u);
  EXPECT_TRUE(sim.cancel(a));
  EXPECT_FALSE(sim.cancel(a)) << "second cancel of the same event";
  EXPECT_EQ(sim.pending(), 1u);
  sim.run();
  EXPECT_EQ(hits, 10);
  EXPECT_FALSE(sim.cancel(b)) << "cancelling an event that already ran";
  EXPECT_EQ(sim.cancelled(), 1u);
  // A new event reusing b's slot is not cancelled by b's stale handle.
  sim.schedule_at(Time::ns(7), EventClass::kTick, [h] { *h += 100; });
  EXPECT_FALSE(sim.cancel(b));
  sim.run();
  EXPECT_EQ(hits, 110);
}

TEST(Simulator, RunUntilIncludesTheBoundAndAdvancesTime) {
  Simulator sim;
  std::vector<int> ran;
  auto* out = &ran;
  sim.schedule_at(Time::ms(100), EventClass::kTick, [out] { out->push_back(1); });
  sim.schedule_at(Time::ms(200), EventClass::kTick, [out] { out->push_back(2); });
  sim.schedule_at(Time::ms(201), EventClass::kTick, [out] { out->push_back(3); });
  sim.run_until(Time::ms(200));
  EXPECT_EQ(ran, (std::vector<int>{1, 2}));
  EXPECT_EQ(sim.now(), Time::ms(200));
  EXPECT_EQ(sim.pending(), 1u);
  sim.run_until(Time::ms(300));
  EXPECT_EQ(ran, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(sim.now(), Time::ms(300));
}

TEST(Simulator, StopReturnsAfterCurrentEvent) {
  Simulator sim;
  int hits = 0;
  struct Ctx {
    Simulator* sim;
    int* hits;
  } ctx{&sim, &hits};
  auto* c = &ctx;
  sim.schedule_at(Time::ns(1), EventClass::kTick, [c] { ++*c->hits; c->sim->stop(); });
  sim.schedule_at(Time::ns(2), EventClass::kTick, [c] { ++*c->hits; });
  sim.run();
  EXPECT_EQ(hits, 1);
  EXPECT_EQ(sim.now(), Time::ns(1));
  sim.run();
  EXPECT_EQ(hits, 2);
}

TEST(Simulator, SchedulingInThePastIsRefused) {
  Simulator sim;
  sim.schedule_at(Time::ms(10), EventClass::kTick, [] {});
  sim.run();
  try {
    sim.schedule_at(Time::ms(5), EventClass::kTick, [] {});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("in the past"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("5ms"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sim.schedule_in(Time::ns(-1), EventClass::kTick, [] {}), std::invalid_argument);
  // Now is allowed.
  EXPECT_NO_THROW(sim.schedule_in(Time::ns(0), EventClass::kTick, [] {}));
}

}  // namespace
}  // namespace waggle::core
