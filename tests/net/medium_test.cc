// The broadcast medium end to end: delivery timing, the spatial hash against
// brute force, counters, collisions and occlusion in a crowd. Long: one
// fixture, many cases.

#include "net/medium.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include "core/parallel.h"
#include "core/rng.h"

namespace waggle::net {
namespace {

const core::Time kTick = core::Time::ms(200);

Frame frame_with(std::uint8_t x, std::uint8_t y = 0) { return Frame{x, y, 3, 0, 1, 0x80}; }

struct World {
  explicit World(std::string_view spec, std::uint64_t seed = 7, core::Time slot = kTick)
      : medium(sim, parse_channel(spec), seed, slot) {}
  RadioPort& node(double x, double y) {
    RadioPort& p = medium.add_node();
    medium.set_position(p.id(), x, y);
    return p;
  }
  // Runs `fn` at time t (as a tick event).
  template <class F>
  void at(core::Time t, F fn) {
    static_assert(sizeof(F) <= core::Simulator::kInlineBytes);
    sim.schedule_at(t, core::EventClass::kTick, fn);
  }
  core::Simulator sim;
  Medium medium;
};

TEST(Medium, IdealDeliversOneTickLaterToNeighboursOnly) {
  World w("ideal");
  RadioPort& a = w.node(0, 0);
  RadioPort& b = w.node(1.5, 0);
  RadioPort& far = w.node(10, 10);
  EXPECT_EQ(a.id(), 0u);
  EXPECT_EQ(b.id(), 1u);
  EXPECT_EQ(far.id(), 2u);
  ASSERT_EQ(a.send(frame_with(9)), SendStatus::kSent);
  w.sim.run_until(kTick - core::Time::ns(1));
  EXPECT_TRUE(b.inbox().empty());  // not before one tick
  w.sim.run();
  ASSERT_EQ(b.inbox().size(), 1u);
  EXPECT_EQ(b.inbox()[0].bytes, frame_with(9));
  EXPECT_EQ(b.inbox()[0].arrived, kTick);
  EXPECT_TRUE(a.inbox().empty());  // never hears itself
  EXPECT_TRUE(far.inbox().empty());
  const MediumCounters& c = w.medium.counters();
  EXPECT_EQ(c.sent, 1u);
  EXPECT_EQ(c.offered, 1u);
  EXPECT_EQ(c.delivered, 1u);
  EXPECT_EQ(c.out_of_range, 1u);
  EXPECT_EQ(c.lost, 0u);
}

// A node off the air hears nothing and is in no layout query; put back on,
// it hears again where it was last placed. A delivery names its sender.
TEST(Medium, ANodeOffTheAirHearsNothingUntilItIsBack) {
  for (const char* spec : {"ideal", "occlude | ideal", "range(2) | bernoulli(0) | delay(const, 200ms)"}) {
    SCOPED_TRACE(spec);
    World w(spec);
    RadioPort& a = w.node(0, 0);
    RadioPort& b = w.node(1, 0);
    w.medium.set_body_radius(a.id(), 0.1);
    w.medium.set_body_radius(b.id(), 0.1);
    w.medium.set_on_air(b.id(), false);
    w.medium.set_position(b.id(), 1.5, 0);  // moves while off: kept for later
    ASSERT_EQ(a.send(frame_with(1)), SendStatus::kSent);
    w.sim.run_until(kTick);
    EXPECT_TRUE(b.inbox().empty());
    EXPECT_EQ(w.medium.counters().offered, 0u);
    std::vector<Body> bodies;
    w.medium.layout().bodies_in_box(-5, -5, 5, 5, bodies);
    ASSERT_EQ(bodies.size(), 1u);
    EXPECT_EQ(bodies[0].id, a.id());
    w.medium.set_on_air(b.id(), true);
    ASSERT_EQ(a.send(frame_with(2)), SendStatus::kSent);
    w.sim.run_until(kTick + kTick);
    ASSERT_EQ(b.inbox().size(), 1u);
    EXPECT_EQ(b.inbox()[0].bytes, frame_with(2));
    EXPECT_EQ(b.inbox()[0].sender, a.id());
    EXPECT_FALSE(b.inbox()[0].corrupted);
  }
  World w("ideal");
  EXPECT_THROW(w.medium.set_on_air(3, false), std::invalid_argument);
}

// The medium carries opaque frames of any length up to kMaxFrameBytes, on
// both of its paths: whole broadcasts (a deterministic channel) and per-link
// verdicts (where copies share one stored frame unless corrupted).
TEST(Medium, CarriesFramesOfAnyLengthUnread) {
  std::vector<std::uint8_t> longest(kMaxFrameBytes);
  for (std::size_t i = 0; i < longest.size(); ++i) longest[i] = static_cast<std::uint8_t>(0xff - i);
  const std::vector<Frame> frames = {Frame{}, Frame{0x00}, Frame{7, 7, 7, 7, 7, 7, 7}, Frame(longest)};
  for (const char* spec : {"ideal", "range(2) | duplicate(0.5, 1ms) | delay(uniform, 0, 150ms)"}) {
    World w(spec);
    RadioPort& a = w.node(0, 0);
    RadioPort& b = w.node(1, 0);
    RadioPort& c = w.node(0, 1);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const Frame f = frames[i];
      w.at(kTick * static_cast<std::int64_t>(i), [&a, f] { a.send(f); });
    }
    w.sim.run();
    for (RadioPort* r : {&b, &c}) {
      std::vector<Frame> got;
      for (const Received& in : r->inbox()) {
        if (got.empty() || !(got.back() == in.bytes)) got.push_back(in.bytes);  // duplicates
      }
      EXPECT_EQ(got, frames) << spec;
    }
  }
  // Corrupted copies are each their own; the others still share the sent frame.
  World w("range(2) | corrupt(0.5, 1) | delay(uniform, 0, 150ms)");
  RadioPort& a = w.node(0, 0);
  std::vector<RadioPort*> rs;
  for (int i = 0; i < 20; ++i) rs.push_back(&w.node(0.05 * (i + 1), 0.5));
  const Frame sent(longest);
  a.send(sent);
  w.sim.run();
  int clean = 0;
  for (RadioPort* r : rs) {
    ASSERT_EQ(r->inbox().size(), 1u);
    const Frame& got = r->inbox()[0].bytes;
    ASSERT_EQ(got.size(), kMaxFrameBytes);
    clean += got == sent;
  }
  EXPECT_EQ(static_cast<std::uint64_t>(20 - clean), w.medium.counters().corrupted);
  EXPECT_GT(clean, 0);
  EXPECT_LT(clean, 20);
}

TEST(Medium, SentAtTickReadAtNextTick) {
  // Sync-mode ticks every 200 ms: a frame sent during tick t is in the inbox
  // when tick t+1 runs, because deliveries run before ticks at equal times.
  struct Log {
    RadioPort* a;
    RadioPort* b;
    std::vector<std::size_t> seen;
  } log;
  World w("ideal");
  log.a = &w.node(0, 0);
  log.b = &w.node(1, 0);
  Log* lp = &log;
  for (int t = 0; t < 3; ++t) {
    w.at(kTick * t, [lp] {
      lp->seen.push_back(lp->b->inbox().size());
      lp->b->clear_inbox();
      lp->a->send(frame_with(1));
    });
  }
  w.sim.run();
  EXPECT_EQ(log.seen, (std::vector<std::size_t>{0, 1, 1}));
}

TEST(Medium, RangeExactlyAtJustBelowJustAbove) {
  World w("ideal");
  RadioPort& s = w.node(0, 0);
  RadioPort& at = w.node(2.0, 0);
  RadioPort& below = w.node(0, std::nextafter(2.0, 0.0));
  RadioPort& above = w.node(-std::nextafter(2.0, 3.0), 0);
  s.send(frame_with(1));
  w.sim.run();
  EXPECT_TRUE(at.inbox().empty());
  EXPECT_EQ(below.inbox().size(), 1u);
  EXPECT_TRUE(above.inbox().empty());
  EXPECT_EQ(w.medium.counters().out_of_range, 2u);
}

TEST(Medium, OneSendPerSlot) {
  World w("ideal");
  RadioPort& a = w.node(0, 0);
  RadioPort& b = w.node(1, 0);
  EXPECT_EQ(a.send(frame_with(1)), SendStatus::kSent);
  EXPECT_EQ(a.send(frame_with(2)), SendStatus::kRefusedSameSlot);
  EXPECT_EQ(b.send(frame_with(3)), SendStatus::kSent);  // per port
  RadioPort* ap = &a;
  std::vector<SendStatus> st;
  auto* stp = &st;
  w.at(kTick - core::Time::ns(1), [ap, stp] { stp->push_back(ap->send(frame_with(4))); });
  w.at(kTick, [ap, stp] { stp->push_back(ap->send(frame_with(5))); });
  w.at(kTick + core::Time::ms(100), [ap, stp] { stp->push_back(ap->send(frame_with(6))); });
  w.sim.run();
  EXPECT_EQ(st, (std::vector<SendStatus>{SendStatus::kRefusedSameSlot, SendStatus::kSent,
                                         SendStatus::kRefusedSameSlot}));
  EXPECT_EQ(w.medium.counters().sent, 3u);
  EXPECT_EQ(w.medium.counters().refused_same_slot, 3u);
  ASSERT_EQ(b.inbox().size(), 2u);  // frames 1 and 5 only
  EXPECT_EQ(b.inbox()[0].bytes[0], 1);
  EXPECT_EQ(b.inbox()[1].bytes[0], 5);
}

TEST(Medium, SenderNeverHearsItselfEvenStacked) {
  World w("ideal");
  std::vector<RadioPort*> ports;
  for (int i = 0; i < 5; ++i) ports.push_back(&w.node(1, 1));  // all at one point
  for (RadioPort* p : ports) p->send(frame_with(static_cast<std::uint8_t>(p->id())));
  w.sim.run();
  for (RadioPort* p : ports) {
    ASSERT_EQ(p->inbox().size(), 4u);
    for (const Received& r : p->inbox()) EXPECT_NE(r.bytes[0], p->id());
  }
}

TEST(Medium, EqualArrivalsKeepSendOrderAndShareOneEvent) {
  World w("ideal");
  RadioPort& r = w.node(0, 0);
  std::vector<RadioPort*> senders;
  for (int i = 0; i < 6; ++i) senders.push_back(&w.node(0.1 * (i + 1), 0));
  // Send in a shuffled id order: arrival order must be that send order.
  const int order[] = {3, 0, 5, 1, 4, 2};
  for (int i : order)
    senders[static_cast<std::size_t>(i)]->send(frame_with(static_cast<std::uint8_t>(i)));
  w.sim.run();
  ASSERT_EQ(r.inbox().size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(r.inbox()[k].bytes[0], order[k]);
  // All frames of the slot share the arrival time: one kernel event.
  EXPECT_EQ(w.sim.executed(core::EventClass::kDelivery), 1u);
  EXPECT_EQ(w.medium.counters().delivered, 36u);
}

TEST(Medium, SpatialHashMatchesBruteForce) {
  // Random walkers in a 40 m square (negative coordinates too, and excursions
  // that force the grid to grow); each round every node sends once; the set of
  // (sender, receiver) pairs delivered equals all pairs at distance < 2 m.
  World w("ideal", 1, core::Time::ms(10));
  const int n = 400;
  core::Rng rng(99, "test.positions");
  std::vector<std::pair<double, double>> pos;
  for (int i = 0; i < n; ++i) {
    pos.emplace_back(rng.uniform(-20, 20), rng.uniform(-20, 20));
    w.node(pos.back().first, pos.back().second);
  }
  for (int round = 0; round < 5; ++round) {
    if (round == 3) pos[7] = {500.0, -300.0};  // far excursion: the grid grows
    for (int i = 0; i < n; ++i) {
      auto& [x, y] = pos[static_cast<std::size_t>(i)];
      if (!(round == 3 && i == 7)) {
        x += rng.uniform(-1, 1);
        y += rng.uniform(-1, 1);
      }
      w.medium.set_position(static_cast<NodeId>(i), x, y);
    }
    std::set<std::pair<int, int>> expect;
    for (int s = 0; s < n; ++s) {
      w.medium.port(static_cast<NodeId>(s))
          .send(frame_with(static_cast<std::uint8_t>(s & 0xff), static_cast<std::uint8_t>(s >> 8)));
      for (int r = 0; r < n; ++r) {
        const double dx =
            pos[static_cast<std::size_t>(s)].first - pos[static_cast<std::size_t>(r)].first;
        const double dy =
            pos[static_cast<std::size_t>(s)].second - pos[static_cast<std::size_t>(r)].second;
        if (r != s && dx * dx + dy * dy < 4.0) expect.emplace(s, r);
      }
    }
    w.sim.run_until(w.sim.now() + core::Time::ms(200));
    std::set<std::pair<int, int>> got;
    for (int r = 0; r < n; ++r) {
      RadioPort& p = w.medium.port(static_cast<NodeId>(r));
      for (const Received& m : p.inbox()) got.emplace(m.bytes[0] | (m.bytes[1] << 8), r);
      p.clear_inbox();
    }
    ASSERT_EQ(got, expect) << "round " << round;
    ASSERT_GT(expect.size(), 100u);
    w.sim.run_until(w.sim.now() + core::Time::ms(10));  // next slot
  }
}

TEST(Medium, JitterReordersAndTheInboxShowsIt) {
  World w("delay(uniform, 0, 100ms)", 3, core::Time::ms(10));
  RadioPort& a = w.node(0, 0);
  RadioPort& b = w.node(1, 0);
  RadioPort* ap = &a;
  for (int i = 0; i < 100; ++i) {
    w.at(core::Time::ms(10) * i, [ap, i] { ap->send(frame_with(static_cast<std::uint8_t>(i))); });
  }
  w.sim.run();
  ASSERT_EQ(b.inbox().size(), 100u);
  int inversions = 0;
  for (std::size_t k = 1; k < b.inbox().size(); ++k) {
    EXPECT_LE(b.inbox()[k - 1].arrived, b.inbox()[k].arrived);  // in order of arrival
    inversions += b.inbox()[k].bytes[0] < b.inbox()[k - 1].bytes[0];
  }
  // Latencies spread over 10 slots: reordering is near certain (and seeded).
  EXPECT_GT(inversions, 10);
  std::set<int> xs;
  for (const Received& r : b.inbox()) xs.insert(r.bytes[0]);
  EXPECT_EQ(xs.size(), 100u);
}

TEST(Medium, CountersBalanceAndPerStageLosses) {
  World w(
      "bernoulli(0.2) | gilbert(loss=0.1, burst=3) | corrupt(0.1) | duplicate(0.1) | "
      "delay(exp, 50ms) | collide(2ms)",
      11, core::Time::ms(100));
  const int n = 30;
  core::Rng rng(5, "test.place");
  for (int i = 0; i < n; ++i) w.node(rng.uniform(0, 4), rng.uniform(0, 4));
  Medium* m = &w.medium;
  for (int t = 0; t < 200; ++t) {
    w.at(core::Time::ms(100) * t, [m, t] {
      for (NodeId i = 0; i < 30; ++i) {
        if ((i + static_cast<NodeId>(t)) % 4 == 0)
          m->port(i).send(frame_with(static_cast<std::uint8_t>(i)));
      }
    });
  }
  w.sim.run();
  const MediumCounters& c = w.medium.counters();
  EXPECT_EQ(c.in_flight, 0u);  // every delivery has run
  EXPECT_EQ(c.offered + c.duplicated, c.delivered + c.lost + c.collided);
  std::uint64_t sum = 0;
  for (const auto& [name, count] : c.lost_by_stage) sum += count;
  EXPECT_EQ(sum, c.lost);
  EXPECT_EQ(c.lost_by_stage.size(), 7u);
  EXPECT_EQ(c.lost_by_stage[0].first, "range");
  EXPECT_EQ(c.lost_by("range"), 0u);  // the medium offers only links in range
  EXPECT_GT(c.lost_by("bernoulli"), 0u);
  EXPECT_GT(c.lost_by("gilbert"), 0u);
  EXPECT_GT(c.corrupted, 0u);
  EXPECT_GT(c.duplicated, 0u);
  EXPECT_GT(c.collided, 0u);
  EXPECT_EQ(c.sent, 200u * 30 / 4);
  EXPECT_EQ(c.offered + c.out_of_range, c.sent * (n - 1));
  // Bernoulli sees every offered link: its loss rate is p.
  EXPECT_NEAR(static_cast<double>(c.lost_by("bernoulli")), 0.2 * c.offered,
              5 * std::sqrt(c.offered * 0.2 * 0.8));
}

TEST(Medium, StageLabelsAreUniqueAndLostBySumsThem) {
  World w("bernoulli(0.5) | bernoulli(0.5)");
  for (int i = 0; i < 20; ++i) w.node(0.05 * i, 0);
  for (NodeId i = 0; i < 20; ++i) w.medium.port(i).send(frame_with(1));
  w.sim.run();
  const MediumCounters& c = w.medium.counters();
  ASSERT_EQ(c.lost_by_stage.size(), 4u);
  EXPECT_EQ(c.lost_by_stage[1].first, "bernoulli");
  EXPECT_EQ(c.lost_by_stage[2].first, "bernoulli#2");
  EXPECT_EQ(c.lost_by_stage[3].first, "delay");
  EXPECT_GT(c.lost_by_stage[1].second, 0u);
  EXPECT_GT(c.lost_by_stage[2].second, 0u);
  EXPECT_EQ(c.lost_by("bernoulli"), c.lost_by_stage[1].second + c.lost_by_stage[2].second);
  EXPECT_EQ(c.lost_by("bernoulli"), c.lost);
  EXPECT_EQ(c.lost_by("bern"), 0u);
  // 380 links: about 1/2 lost at the first, 1/4 at the second.
  EXPECT_NEAR(static_cast<double>(c.lost), 0.75 * 380, 5 * std::sqrt(380 * 0.75 * 0.25));
}

TEST(Medium, CollisionsAtOneReceiver) {
  // a and b are 1 m apart; c hears both. airtime 1 ms, latency one tick.
  World w("collide(1ms)");
  RadioPort& a = w.node(0, 0);
  RadioPort& b = w.node(1, 0);
  RadioPort& c = w.node(0.5, 0.5);
  RadioPort* ap = &a;
  RadioPort* bp = &b;
  // t = 0: a and b at once -> both lost at c; a and b each hear the other alone.
  a.send(frame_with(1));
  b.send(frame_with(2));
  // t = 1 s: b 0.5 ms after a -> overlap -> both lost at c.
  w.at(core::Time::s(1), [ap] { ap->send(frame_with(3)); });
  w.at(core::Time::s(1) + core::Time::us(500), [bp] { bp->send(frame_with(4)); });
  // t = 2 s: b 1 ms after a -> intervals touch, no overlap.
  w.at(core::Time::s(2), [ap] { ap->send(frame_with(5)); });
  w.at(core::Time::s(2) + core::Time::ms(1), [bp] { bp->send(frame_with(6)); });
  w.sim.run();
  ASSERT_EQ(c.inbox().size(), 2u);
  EXPECT_EQ(c.inbox()[0].bytes[0], 5);
  EXPECT_EQ(c.inbox()[1].bytes[0], 6);
  EXPECT_EQ(a.inbox().size(), 3u);
  EXPECT_EQ(b.inbox().size(), 3u);
  EXPECT_EQ(w.medium.counters().collided, 4u);
  EXPECT_EQ(w.medium.counters().delivered, 8u);
}

TEST(Medium, CollidedFramesStillInterfere) {
  // Three frames in a chain: 1 overlaps 2, 2 overlaps 3, 1 and 3 do not: all lost.
  World w("collide(1ms)", 1, core::Time::us(100));
  RadioPort& r = w.node(0, 0);
  std::vector<RadioPort*> s;
  for (int i = 0; i < 3; ++i) s.push_back(&w.node(0.5, 0.1 * i));
  for (int i = 0; i < 3; ++i) {
    RadioPort* p = s[static_cast<std::size_t>(i)];
    w.at(core::Time::us(700) * i, [p, i] { p->send(frame_with(static_cast<std::uint8_t>(i))); });
  }
  w.sim.run();
  EXPECT_TRUE(r.inbox().empty());
}

TEST(Medium, PositionErrors) {
  World w("ideal");
  w.node(0, 0);
  EXPECT_THROW(w.medium.set_position(1, 0, 0), std::invalid_argument);
  EXPECT_THROW(w.medium.set_position(0, std::nan(""), 0), std::invalid_argument);
  EXPECT_THROW(w.medium.set_position(0, 0, INFINITY), std::invalid_argument);
  core::Simulator sim;
  EXPECT_THROW(Medium(sim, nullptr, 1, kTick), std::invalid_argument);
  EXPECT_THROW(Medium(sim, parse_channel("ideal"), 1, core::Time{}), std::invalid_argument);
}

TEST(Medium, PortAddressesStayStable) {
  World w("ideal");
  RadioPort* first = &w.medium.add_node();
  for (int i = 0; i < 1000; ++i) w.medium.add_node();
  EXPECT_EQ(first, &w.medium.port(0));
  EXPECT_EQ(w.medium.node_count(), 1001u);
}

TEST(Medium, SameSeedSameRunOtherSeedOther) {
  auto run = [](std::uint64_t seed) {
    World w("bernoulli(0.5) | delay(uniform, 0, 50ms)", seed);
    for (int i = 0; i < 10; ++i) w.node(0.1 * i, 0);
    for (NodeId i = 0; i < 10; ++i) w.medium.port(i).send(frame_with(static_cast<std::uint8_t>(i)));
    w.sim.run();
    std::vector<std::pair<int, std::int64_t>> out;
    for (NodeId i = 0; i < 10; ++i) {
      for (const Received& r : w.medium.port(i).inbox())
        out.emplace_back(r.bytes[0], r.arrived.count_ns());
    }
    return out;
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}

// offered + duplicated == delivered + lost + collided + in_flight whenever the
// counters are read, and in_flight is exactly the frames that arrive later.
TEST(MediumCounters, IdentityHoldsWithFramesInFlight) {
  const char* specs[] = {
      "ideal",
      "delay(const, 5s)",
      "bernoulli(0.3)",
      "duplicate(0.5, 300ms)",
      "duplicate(0.5, 0)",  // the copy joins the original's batch
      "collide(2ms)",
      "bernoulli(0.2) | duplicate(0.3, 1ms) | delay(uniform, 0, 3s) | collide(5ms)",
      "delay(normal, 400ms, 100ms) | duplicate(0.2, 500ms) | collide(3ms)",
  };
  for (const char* spec : specs) {
    SCOPED_TRACE(spec);
    World w(spec, 5);
    core::Rng place(2, "test.place");
    const int n = 30;
    for (int i = 0; i < n; ++i) w.node(place.uniform(0, 4), place.uniform(0, 4));
    Medium* m = &w.medium;
    const int ticks = 40;
    for (int t = 0; t < ticks; ++t) {
      for (NodeId i = 0; i < n; i += 3) {
        // Senders 1.5 ms apart, so 2 ms airtimes partly overlap.
        w.at(kTick * t + core::Time::us(500) * i, [m, i, t] {
          m->port(i).send(frame_with(static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(t)));
        });
      }
    }
    auto balanced = [](const MediumCounters& c) {
      return c.offered + c.duplicated == c.delivered + c.lost + c.collided + c.in_flight;
    };
    // Read between events, at arrival instants, and after the last send.
    for (const core::Time at : {core::Time::ms(150), kTick, kTick * 7 + core::Time::ms(13),
                                kTick * 20, kTick * (ticks - 1) + core::Time::ms(30)}) {
      w.sim.run_until(at);
      const MediumCounters& c = w.medium.counters();
      EXPECT_TRUE(balanced(c)) << "at " << at.to_string() << ": offered " << c.offered
                               << " duplicated " << c.duplicated << " delivered " << c.delivered
                               << " lost " << c.lost << " collided " << c.collided
                               << " in_flight " << c.in_flight;
    }
    const MediumCounters stop = w.medium.counters();
    EXPECT_GT(stop.in_flight, 0u);
    EXPECT_GT(stop.offered, 0u);
    // No more sends: every frame in flight arrives, none collides any more.
    w.sim.run();
    const MediumCounters& end = w.medium.counters();
    EXPECT_EQ(end.in_flight, 0u);
    EXPECT_EQ(end.delivered - stop.delivered, stop.in_flight);
    EXPECT_EQ(end.collided, stop.collided);
    EXPECT_EQ(end.offered, stop.offered);
    EXPECT_TRUE(balanced(end));
    const std::string_view sv(spec);
    if (sv.find("bernoulli") != sv.npos) {
      EXPECT_GT(end.lost, 0u);
    }
    if (sv.find("duplicate") != sv.npos) {
      EXPECT_GT(end.duplicated, 0u);
    }
    if (sv.find("collide") != sv.npos) {
      EXPECT_GT(end.collided, 0u);
    }
    std::uint64_t inboxes = 0;
    for (NodeId i = 0; i < n; ++i) inboxes += w.medium.port(i).inbox().size();
    EXPECT_EQ(inboxes, end.delivered);
  }
}

// With frames still travelling, an ideal channel has delivered every frame
// whose fate is decided: delivered / (offered - in_flight) is exactly 1.
TEST(MediumCounters, IdealDeliveryRatioOverDecidedFramesIsExactlyOne) {
  for (const char* spec : {"ideal", "delay(const, 5s)", "delay(uniform, 0, 1s)"}) {
    SCOPED_TRACE(spec);
    World w(spec);
    for (int i = 0; i < 10; ++i) w.node(0.15 * i, 0);
    Medium* m = &w.medium;
    for (int t = 0; t < 50; ++t) {
      w.at(kTick * t, [m] {
        for (NodeId i = 0; i < 10; ++i) m->port(i).send(frame_with(static_cast<std::uint8_t>(i)));
      });
    }
    w.sim.run_until(kTick * 49);
    const MediumCounters& c = w.medium.counters();
    ASSERT_GT(c.in_flight, 0u);
    EXPECT_LT(c.delivered, c.offered);
    EXPECT_EQ(c.lost + c.collided + c.duplicated, 0u);
    EXPECT_EQ(static_cast<double>(c.delivered) / static_cast<double>(c.offered - c.in_flight), 1.0);
  }
}

// A frame sent just before the end of simulated time with the longest latency a
// channel gives: its arrival saturates at Time::max() instead of wrapping around.
TEST(MediumOverflow, ArrivalPastTheEndOfTimeSaturates) {
  for (const char* spec :
       {"delay(const, 1000000s)", "bernoulli(0) | duplicate(1, 1000000s) | delay(const, 1000000s)",
        "delay(uniform, 999999s, 1000000s) | collide(1ms)"}) {
    World w(spec);
    RadioPort& a = w.node(0, 0);
    RadioPort& b = w.node(1, 0);
    RadioPort* ap = &a;
    const core::Time late = core::Time::max() - core::Time::s(10);
    w.at(late, [ap] { ap->send(frame_with(1)); });
    w.sim.run();
    const MediumCounters& c = w.medium.counters();
    EXPECT_EQ(c.offered, 1u) << spec;
    EXPECT_EQ(c.delivered, 1u + c.duplicated) << spec;
    ASSERT_EQ(b.inbox().size(), c.delivered) << spec;
    for (const Received& r : b.inbox()) EXPECT_EQ(r.arrived, core::Time::max()) << spec;
  }
}

}  // namespace
}  // namespace waggle::net

namespace waggle::net {
namespace {

// A fixed scene and seed give one exact sequence of arrivals. The golden value
// changes only in deliberate commits (a change to stream derivation, stage
// draws or delivery order shows up here).
TEST(Medium, GoldenArrivalHash) {
  World w(
      "bernoulli(0.3) | gilbert(loss=0.2, burst=3) | corrupt(0.1, 2) | duplicate(0.05) | "
      "delay(uniform, 0, 300ms)",
      424242);
  core::Rng place(1, "test.golden");
  for (int i = 0; i < 40; ++i) w.node(place.uniform(0, 6), place.uniform(0, 6));
  Medium* m = &w.medium;
  for (int t = 0; t < 50; ++t) {
    w.at(kTick * t, [m, t] {
      for (NodeId i = 0; i < 40; ++i) {
        if ((i * 7 + static_cast<NodeId>(t)) % 3 != 0) {
          m->port(i).send(frame_with(static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(t)));
        }
      }
    });
  }
  w.sim.run();
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto mix = [&h](std::uint64_t v) {
    for (int b = 0; b < 8; ++b) {
      h ^= (v >> (8 * b)) & 0xff;
      h *= 0x100000001b3ULL;
    }
  };
  std::uint64_t n = 0;
  for (NodeId r = 0; r < 40; ++r) {
    for (const Received& x : w.medium.port(r).inbox()) {
      mix(r);
      mix(static_cast<std::uint64_t>(x.arrived.count_ns()));
      for (std::uint8_t b : x.bytes) mix(b);
      ++n;
    }
  }
  EXPECT_EQ(n, w.medium.counters().delivered);
  EXPECT_EQ(h, 0xd9f369b08ed83119ULL)
      << std::hex << "0x" << h << std::dec << " over " << n << " arrivals";
}


// ---------------------------------------------------------------------------
// Occlusion by bodies, over the medium's layout and spatial hash

struct BodyWorld : World {
  using World::World;
  RadioPort& body(double x, double y, double r = 0.085) {
    RadioPort& p = node(x, y);
    medium.set_body_radius(p.id(), r);
    return p;
  }
  // Senders of the frames a node received (frame_with(sender)).
  std::set<int> heard(const RadioPort& p) const {
    std::set<int> out;
    for (const Received& r : p.inbox()) out.insert(r.bytes[0]);
    return out;
  }
};

TEST(MediumOcclude, ABodyOnTheLineShadowsOneOfTwoReceivers) {
  BodyWorld w("occlude | ideal");
  RadioPort& s = w.body(0, 0);
  RadioPort& shadowed = w.body(1.5, 0);
  RadioPort& open = w.body(0, 1.5);
  RadioPort& blocker = w.body(0.75, 0);
  ASSERT_EQ(s.send(frame_with(0)), SendStatus::kSent);
  w.sim.run();
  EXPECT_TRUE(shadowed.inbox().empty());
  ASSERT_EQ(open.inbox().size(), 1u);
  EXPECT_EQ(open.inbox()[0].arrived, kTick);  // the rest of the channel is ideal
  EXPECT_EQ(blocker.inbox().size(), 1u);      // the blocker hears the sender
  const MediumCounters& c = w.medium.counters();
  EXPECT_EQ(c.offered, 3u);
  EXPECT_EQ(c.delivered, 2u);
  EXPECT_EQ(c.lost, 1u);
  EXPECT_EQ(c.lost_by("occlude"), 1u);
  ASSERT_EQ(c.lost_by_stage.size(), 3u);
  EXPECT_EQ(c.lost_by_stage[0], (std::pair<std::string, std::uint64_t>("occlude", 1)));
  // Moved off the line by more than its radius, it no longer blocks.
  w.medium.set_position(blocker.id(), 0.75, 0.2);
  w.at(kTick * 3, [&] { s.send(frame_with(0)); });
  w.sim.run();
  EXPECT_EQ(shadowed.inbox().size(), 1u);
  EXPECT_EQ(w.medium.counters().lost_by("occlude"), 1u);
}

TEST(MediumOcclude, BodiesBehindTheReceiverOrTheSenderDoNotBlock) {
  BodyWorld w("occlude | ideal");
  RadioPort& a = w.body(0, 0);
  RadioPort& b = w.body(1, 0);
  RadioPort& behind_b = w.body(1.3, 0);
  RadioPort& behind_a = w.body(-0.3, 0);
  ASSERT_EQ(a.send(frame_with(0)), SendStatus::kSent);
  ASSERT_EQ(b.send(frame_with(1)), SendStatus::kSent);
  w.sim.run();
  EXPECT_EQ(w.heard(b), (std::set<int>{0}));         // behind_a is behind the sender a
  EXPECT_EQ(w.heard(a), (std::set<int>{1}));         // behind_b is behind the sender b
  EXPECT_EQ(w.heard(behind_b), (std::set<int>{1}));  // a's frame is blocked by b
  EXPECT_EQ(w.heard(behind_a), (std::set<int>{0}));  // b's frame is blocked by a
  EXPECT_EQ(w.medium.counters().lost_by("occlude"), 2u);
}

TEST(MediumOcclude, RadiusZeroBlocksNothing) {
  BodyWorld w("occlude | ideal");
  RadioPort& s = w.node(0, 0);  // no body radius set: 0
  RadioPort& r = w.node(1.5, 0);
  RadioPort& on = w.node(0.75, 0);
  w.medium.set_body_radius(on.id(), 0.0);
  EXPECT_EQ(w.medium.body_radius_m(s.id()), 0.0);
  s.send(frame_with(0));
  w.sim.run();
  EXPECT_EQ(r.inbox().size(), 1u);
  EXPECT_EQ(w.medium.counters().lost_by("occlude"), 0u);
  // The ends' own bodies never block their link.
  w.medium.set_body_radius(s.id(), 0.5);
  w.medium.set_body_radius(r.id(), 0.5);
  w.at(kTick * 3, [&] { s.send(frame_with(0)); });
  w.sim.run();
  EXPECT_EQ(r.inbox().size(), 2u);
  // Without occlude in the channel, bodies change nothing.
  BodyWorld ideal("ideal");
  RadioPort& s2 = ideal.body(0, 0);
  RadioPort& r2 = ideal.body(1.5, 0);
  ideal.body(0.75, 0);
  s2.send(frame_with(0));
  ideal.sim.run();
  EXPECT_EQ(r2.inbox().size(), 1u);
}

TEST(MediumOcclude, SetBodyRadiusRefusesBadValues) {
  BodyWorld w("occlude | ideal");
  w.node(0, 0);
  EXPECT_THROW(w.medium.set_body_radius(1, 0.1), std::invalid_argument);
  EXPECT_THROW(w.medium.set_body_radius(0, -0.1), std::invalid_argument);
  EXPECT_THROW(w.medium.set_body_radius(0, std::nan("")), std::invalid_argument);
  EXPECT_THROW(w.medium.set_body_radius(0, HUGE_VAL), std::invalid_argument);
  w.medium.set_body_radius(0, 0.085);
  EXPECT_EQ(w.medium.body_radius_m(0), 0.085);
  EXPECT_EQ(w.medium.layout().max_radius_m(), 0.085);
  EXPECT_EQ(w.medium.layout().body(0).radius_m, 0.085);
}

TEST(MediumOcclude, CountersAddUpInAMixedPipeline) {
  BodyWorld w("range(2) | occlude | bernoulli(0.1) | delay(uniform, 0, 50ms)", 3);
  core::Rng rng(5, "test.occlude.mixed");
  const int n = 60;
  for (int i = 0; i < n; ++i) w.body(rng.uniform(0, 4), rng.uniform(0, 4));
  for (int t = 0; t < 5; ++t) {
    w.at(kTick * t, [&w, n] {
      for (NodeId i = 0; i < static_cast<NodeId>(n); ++i) w.medium.port(i).send(frame_with(1));
    });
  }
  w.sim.run();
  const MediumCounters& c = w.medium.counters();
  EXPECT_EQ(c.offered + c.duplicated, c.delivered + c.lost + c.collided + c.in_flight);
  EXPECT_EQ(c.in_flight, 0u);
  ASSERT_EQ(c.lost_by_stage.size(), 4u);
  EXPECT_EQ(c.lost_by_stage[1].first, "occlude");
  EXPECT_GT(c.lost_by("occlude"), c.offered / 4);  // a crowd of 3.75 bodies / m^2
  EXPECT_GT(c.lost_by("bernoulli"), 0u);
  EXPECT_EQ(c.lost_by("range"), 0u);  // the medium offers only links in range
  EXPECT_EQ(c.lost, c.lost_by("occlude") + c.lost_by("bernoulli"));
}

// The spatial hash finds every blocker: over several cells, with varied radii
// (up to 0.6 m, wider than most), and after moves across cell borders, the
// medium delivers exactly the links a scan over all nodes finds unblocked.
// n bodies scattered over a side x side square (some of radius 0, a few
// large), moved twice; every inbox must match a scan of all pairs. With a
// pool, every send is prepared on its threads first (as a two-phase run does)
// and deliveries are split across them.
void expect_occlusion_matches_scan(int n, double side, std::uint64_t seed, core::WorkerPool* pool = nullptr) {
  BodyWorld w("occlude | ideal");
  if (pool != nullptr) w.medium.use_workers(pool, 1);
  core::Rng rng(seed, "test.occlude.scan");
  std::vector<double> x(n), y(n), rad(n);
  for (int i = 0; i < n; ++i) {
    x[i] = rng.uniform(-side / 2, side / 2);
    y[i] = rng.uniform(-side / 2, side / 2);
    rad[i] = i % 10 == 0 ? 0.0 : (i % 17 == 0 ? 0.6 : rng.uniform(0.02, 0.15));
    w.body(x[i], y[i], rad[i]);
  }
  std::uint64_t total_blocked = 0;
  std::uint64_t total_delivered = 0;
  for (int round = 0; round < 3; ++round) {
    if (round > 0) {
      for (int i = 0; i < n; ++i) {
        x[i] += rng.uniform(-1.5, 1.5);
        y[i] += rng.uniform(-1.5, 1.5);
        w.medium.set_position(static_cast<NodeId>(i), x[i], y[i]);
      }
    }
    const std::uint64_t lost0 = w.medium.counters().lost_by("occlude");
    for (int i = 0; i < n; ++i) {
      w.medium.port(static_cast<NodeId>(i)).clear_inbox();
    }
    w.at(w.sim.now() + kTick, [&w, n, pool] {
      if (pool != nullptr) {
        pool->run(n, [&w](int begin, int end) {
          for (int i = begin; i < end; ++i) w.medium.port(static_cast<NodeId>(i)).prepare_send();
        });
      }
      for (int i = 0; i < n; ++i) {
        w.medium.port(static_cast<NodeId>(i))
            .send(frame_with(static_cast<std::uint8_t>(i & 0xff), static_cast<std::uint8_t>(i >> 8)));
      }
    });
    w.sim.run();
    std::uint64_t blocked = 0;
    for (int r = 0; r < n; ++r) {
      std::set<int> expected;
      for (int s = 0; s < n; ++s) {
        if (s == r) continue;
        const double dx = x[r] - x[s], dy = y[r] - y[s];
        const double len_sq = dx * dx + dy * dy;
        if (!(len_sq < 4.0)) continue;
        bool hit = false;
        for (int k = 0; k < n && !hit; ++k) {
          if (k == s || k == r || rad[k] == 0.0) continue;
          const double t = ((x[k] - x[s]) * dx + (y[k] - y[s]) * dy) / len_sq;
          if (!(t > 0.0 && t < 1.0)) continue;
          const double cx = x[s] + t * dx - x[k], cy = y[s] + t * dy - y[k];
          hit = cx * cx + cy * cy < rad[k] * rad[k];
        }
        if (hit) {
          ++blocked;
        } else {
          expected.insert(s);
        }
      }
      std::set<int> got;
      for (const Received& m : w.medium.port(static_cast<NodeId>(r)).inbox())
        got.insert(m.bytes[0] | (m.bytes[1] << 8));
      ASSERT_EQ(got, expected) << "round " << round << ", receiver " << r;
      total_delivered += got.size();
    }
    EXPECT_EQ(w.medium.counters().lost_by("occlude") - lost0, blocked) << "round " << round;
    total_blocked += blocked;
  }
  EXPECT_GT(total_blocked, 100u);  // the test sees blocked links and open ones
  EXPECT_GT(total_delivered, 500u);
}

// The stage's own predicate, division-free, as a scan over every body: the
// verdict the stage must give bit for bit (its rings only choose the order
// and the end of the bodies it tests).
bool blocked_by_scan(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& rad,
                     int s, int r) {
  const double dx = x[r] - x[s], dy = y[r] - y[s];
  const double len_sq = dx * dx + dy * dy;
  if (!(len_sq > 0.0)) return false;
  double max_r2 = 0.0;
  for (const double v : rad) max_r2 = std::max(max_r2, v * v);
  const double limit = len_sq + max_r2;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (static_cast<int>(k) == s || static_cast<int>(k) == r || !(rad[k] > 0.0)) continue;
    const double px = x[k] - x[s], py = y[k] - y[s];
    const double along = px * dx + py * dy;
    const double cross = px * dy - py * dx;
    if (px * px + py * py < limit && along > 0.0 && along < len_sq && cross * cross < rad[k] * rad[k] * len_sq)
      return true;
  }
  return false;
}

// Every node sends once; every inbox must be the scan's. `spec` picks the
// path: a geometric channel decides a broadcast at once from the medium's
// neighbourhood, a channel with a random stage asks the stage link by link
// over the layout.
void expect_same_links_as_scan(const char* spec, const std::vector<double>& x, const std::vector<double>& y,
                               const std::vector<double>& rad) {
  BodyWorld w(spec);
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i) w.body(x[i], y[i], rad[i]);
  w.at(w.sim.now() + kTick, [&w, n] {
    for (int i = 0; i < n; ++i)
      w.medium.port(static_cast<NodeId>(i))
          .send(frame_with(static_cast<std::uint8_t>(i & 0xff), static_cast<std::uint8_t>(i >> 8)));
  });
  w.sim.run();
  std::uint64_t blocked = 0, open = 0;
  for (int r = 0; r < n; ++r) {
    std::set<int> expected;
    for (int s = 0; s < n; ++s) {
      if (s == r) continue;
      const double dx = x[r] - x[s], dy = y[r] - y[s];
      if (!(dx * dx + dy * dy < 4.0)) continue;
      if (blocked_by_scan(x, y, rad, s, r)) ++blocked;
      else expected.insert(s);
    }
    std::set<int> got;
    for (const Received& m : w.medium.port(static_cast<NodeId>(r)).inbox()) got.insert(m.bytes[0] | (m.bytes[1] << 8));
    ASSERT_EQ(got, expected) << spec << ": receiver " << r;
    open += got.size();
  }
  EXPECT_EQ(w.medium.counters().lost_by("occlude"), blocked) << spec;
  EXPECT_GT(blocked, 0u) << spec;
  EXPECT_GT(open, 0u) << spec;
}

void expect_both_paths_match_scan(const std::vector<double>& x, const std::vector<double>& y,
                                  const std::vector<double>& rad) {
  expect_same_links_as_scan("range(2) | occlude", x, y, rad);
  expect_same_links_as_scan("range(2) | occlude | bernoulli(0)", x, y, rad);
}

// Random scenes of several densities, radii from 0 to 0.6 m.
TEST(MediumOcclude, StageEqualsTheScanOnRandomScenes) {
  core::Rng rng(21, "test.occlude.index");
  for (const auto& [n, side] : {std::pair{60, 12.0}, std::pair{150, 6.0}, std::pair{200, 3.0}}) {
    std::vector<double> x(n), y(n), rad(n);
    for (int i = 0; i < n; ++i) {
      x[i] = rng.uniform(-side / 2, side / 2);
      y[i] = rng.uniform(-side / 2, side / 2);
      rad[i] = i % 11 == 0 ? 0.0 : (i % 23 == 0 ? 0.6 : rng.uniform(0.02, 0.15));
    }
    expect_both_paths_match_scan(x, y, rad);
  }
}

// A jam: foot-bot discs packed touching on a hexagonal lattice round a nest,
// jiggled by a few millimetres, and a ring of robots outside it.
TEST(MediumOcclude, StageEqualsTheScanInAJam) {
  core::Rng rng(22, "test.occlude.jam");
  std::vector<double> x, y, rad;
  const double r = 0.085;
  for (int row = -6; row <= 6; ++row) {
    for (int col = -6; col <= 6; ++col) {
      x.push_back(col * 2 * r + (row % 2 != 0 ? r : 0.0) + rng.uniform(-0.004, 0.004));
      y.push_back(row * std::sqrt(3.0) * r + rng.uniform(-0.004, 0.004));
      rad.push_back(r);
    }
  }
  for (int k = 0; k < 40; ++k) {
    const double a = 2 * std::numbers::pi * k / 40;
    x.push_back(1.6 * std::cos(a));
    y.push_back(1.6 * std::sin(a));
    rad.push_back(r);
  }
  expect_both_paths_match_scan(x, y, rad);
}

// Bodies whose discs just touch a link's line (a hair inside and a hair
// outside the radius, near both ends of the segment, in every direction),
// and overlapping bodies (one round the sender): the cases where a filter
// that was not exact would change a verdict.
TEST(MediumOcclude, StageEqualsTheScanAtTangents) {
  std::vector<double> x = {0.0}, y = {0.0}, rad = {0.085};
  const double r = 0.085;
  for (int k = 0; k < 64; ++k) {
    const double a = 2 * std::numbers::pi * (k + 0.5 * (k % 3)) / 64;
    const double ux = std::cos(a), uy = std::sin(a);
    const double len = 1.2 + 0.01 * (k % 7);
    x.push_back(len * ux);  // a receiver
    y.push_back(len * uy);
    rad.push_back(r);
    const double along = k % 2 == 0 ? 0.3 : len - 0.01;
    const double off = r * (k % 4 < 2 ? 1.0 - 1e-12 : 1.0 + 1e-12) * (k % 5 < 2 ? 1.0 : -1.0);
    x.push_back(along * ux - off * uy);  // a body tangent to the line
    y.push_back(along * uy + off * ux);
    rad.push_back(r);
  }
  x.push_back(0.05);  // overlapping the sender
  y.push_back(0.02);
  rad.push_back(0.3);
  expect_both_paths_match_scan(x, y, rad);
}

TEST(MediumOcclude, MatchesAScanOverAllNodes) { expect_occlusion_matches_scan(250, 18, 11); }

// A jam: about 90 bodies within reach of each sender, as in a crowded
// foraging run, so the stage's rings and early exits are all exercised.
TEST(MediumOcclude, MatchesAScanOverAllNodesInAJam) { expect_occlusion_matches_scan(300, 5, 12); }

TEST(MediumOcclude, PreparedOnThreadsMatchesAScanOverAllNodes) {
  core::WorkerPool pool(3);
  expect_occlusion_matches_scan(250, 18, 11, &pool);
  expect_occlusion_matches_scan(300, 5, 12, &pool);
}

// A prepared send is an answer for the layout it was made on: a node moved
// after it makes the send decide its links again.
TEST(MediumOcclude, APreparedSendIsDecidedAgainAfterAMove) {
  BodyWorld w("occlude | ideal");
  core::WorkerPool pool(2);
  w.medium.use_workers(&pool);
  RadioPort& s = w.body(0, 0);
  RadioPort& shadowed = w.body(1.5, 0);
  RadioPort& blocker = w.body(0.75, 0);
  w.at(kTick, [&] {
    s.prepare_send();  // blocked, as the layout stands
    w.medium.set_position(blocker.id(), 0.75, 0.2);
    s.send(frame_with(0));
  });
  w.sim.run();
  EXPECT_EQ(shadowed.inbox().size(), 1u);
  EXPECT_EQ(w.medium.counters().lost_by("occlude"), 0u);
  w.at(kTick * 2, [&] {
    s.prepare_send();  // open now
    w.medium.set_position(blocker.id(), 0.75, 0.0);
    s.send(frame_with(0));
  });
  w.sim.run();
  EXPECT_EQ(shadowed.inbox().size(), 1u);
  EXPECT_EQ(w.medium.counters().lost_by("occlude"), 1u);
}

TEST(MediumOcclude, SameSeedSameRun) {
  auto run = [](const char* spec) {
    BodyWorld w(spec, 9);
    core::Rng rng(4, "test.occlude.determinism");
    for (int i = 0; i < 80; ++i) w.body(rng.uniform(0, 5), rng.uniform(0, 5));
    for (NodeId i = 0; i < 80; ++i) w.medium.port(i).send(frame_with(static_cast<std::uint8_t>(i)));
    w.sim.run();
    std::vector<std::pair<int, std::int64_t>> out;
    for (NodeId i = 0; i < 80; ++i) {
      for (const Received& r : w.medium.port(i).inbox())
        out.emplace_back(r.bytes[0], r.arrived.count_ns());
    }
    return std::make_pair(out, w.medium.counters().lost_by("occlude"));
  };
  const char* spec = "occlude | bernoulli(0.2) | delay(uniform, 0, 50ms)";
  const auto a = run(spec);
  EXPECT_EQ(a, run(spec));
  EXPECT_GT(a.second, 0u);
  // The frames that get through arrive at the times the same channel without
  // occlude gives them: the stage shifts no other stage's draws.
  const auto plain = run("bernoulli(0.2) | delay(uniform, 0, 50ms)");
  EXPECT_LT(a.first.size(), plain.first.size());
  for (const auto& frame : a.first) {
    EXPECT_NE(std::find(plain.first.begin(), plain.first.end(), frame), plain.first.end());
  }
}

}  // namespace
}  // namespace waggle::net
