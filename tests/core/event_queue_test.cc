#include "core/event_queue.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "core/heap_queue.h"
#include "core/radix_queue.h"
#include "core/rng.h"

namespace waggle::core {
namespace {

// The simulator's queue (a timing wheel over radix heaps) and the radix heap
// alone must both order exactly like the reference heap.
template <class Q>
class QueueTest : public ::testing::Test {};
using Queues = ::testing::Types<EventQueue, RadixQueue>;
TYPED_TEST_SUITE(QueueTest, Queues);

// Pops everything left, checking each entry against the reference heap.
template <class Q>
void drain_against(Q& q, HeapQueue& ref) {
  while (!q.empty()) {
    ASSERT_FALSE(ref.empty());
    ASSERT_EQ(q.pop().key, ref.top().key);
    ref.pop();
  }
  EXPECT_TRUE(ref.empty());
}

TYPED_TEST(QueueTest, PopsInKeyOrderAcrossGrowth) {
  TypeParam q;
  Rng rng(42, "test.queue");
  std::vector<QueueEntry> ref;
  for (std::uint64_t i = 0; i < 20'000; ++i) {
    QueueEntry e{static_cast<std::int64_t>(rng.below(1000)), i};
    q.push(e);
    ref.push_back(e);
  }
  std::sort(ref.begin(), ref.end(), entry_less);
  for (const QueueEntry& want : ref) {
    ASSERT_FALSE(q.empty());
    EXPECT_EQ(q.top_time(), want.time_ns);
    const QueueEntry got = q.pop();
    EXPECT_EQ(got.time_ns, want.time_ns);
    EXPECT_EQ(got.key, want.key);
  }
  EXPECT_TRUE(q.empty());
}

TYPED_TEST(QueueTest, KeyBreaksTimeTies) {
  TypeParam q;
  q.push({5, 3});
  q.push({5, 1});
  q.push({4, 9});
  q.push({5, 2});
  std::vector<std::uint64_t> keys;
  while (!q.empty()) keys.push_back(q.pop().key);
  EXPECT_EQ(keys, (std::vector<std::uint64_t>{9, 1, 2, 3}));
}

// The radix queue against the 4-ary heap on a kernel-like workload: pops
// interleaved with pushes at or after the last removed time (including the
// same instant with a smaller class), spreads from nanoseconds to hours, and
// the queue draining to empty and restarting. Every pop must agree.
TYPED_TEST(QueueTest, MatchesHeapOnMonotoneWorkload) {
  TypeParam radix;
  HeapQueue heap;
  Rng rng(9, "test.queue.differential");
  std::int64_t now = 0;
  std::uint64_t seq = 0;
  auto push = [&](std::int64_t t) {
    const std::uint64_t key = (rng.below(4) << 61) | (seq++ << 24);
    radix.push({t, key});
    heap.push({t, key});
  };
  for (int round = 0; round < 200'000; ++round) {
    const std::uint64_t op = rng.below(100);
    if (op < 45 || radix.empty()) {
      const std::uint64_t spread = rng.below(5);
      const std::uint64_t scale[] = {1, 1'000, 1'000'000, 1'000'000'000, 3'600'000'000'000};
      const std::int64_t delay =
          rng.below(3) == 0 ? 0 : static_cast<std::int64_t>(rng.below(scale[spread]));
      push(now + delay);
    } else if (op < 90) {
      ASSERT_EQ(radix.size(), heap.size());
      ASSERT_EQ(radix.top_time(), heap.top().time_ns) << "round " << round;
      const QueueEntry a = radix.pop();
      const QueueEntry b = heap.top();
      heap.pop();
      ASSERT_EQ(a.time_ns, b.time_ns) << "round " << round;
      ASSERT_EQ(a.key, b.key) << "round " << round;
      now = a.time_ns;
    } else {
      // Drain in bulk now and then, so the queue empties and restarts.
      while (!radix.empty() && rng.below(20) != 0) {
        const QueueEntry a = radix.pop();
        ASSERT_EQ(a.key, heap.top().key);
        heap.pop();
        now = a.time_ns;
      }
    }
  }
  drain_against(radix, heap);
}

// Pushing before the most recent removal is not what the simulator does, but
// the queue must still order it correctly (through its slow path).
TYPED_TEST(QueueTest, PushBeforeLastRemovalStillOrders) {
  TypeParam q;
  q.push({100, 1});
  q.push({500, 2});
  q.push({900, 3});
  EXPECT_EQ(q.pop().key, 1u);  // last removal at 100
  q.push({50, 4});
  q.push({500, 0});
  EXPECT_EQ(q.top_time(), 50);
  std::vector<std::uint64_t> keys;
  while (!q.empty()) keys.push_back(q.pop().key);
  EXPECT_EQ(keys, (std::vector<std::uint64_t>{4, 0, 2, 3}));
}

TYPED_TEST(QueueTest, ClearEmptiesAndRestarts) {
  TypeParam q;
  for (std::int64_t t = 0; t < 1000; t += 7) q.push({t, static_cast<std::uint64_t>(t)});
  q.pop();
  q.clear();
  EXPECT_TRUE(q.empty());
  q.push({3, 3});
  q.push({1, 1});
  EXPECT_EQ(q.pop().key, 1u);
  EXPECT_EQ(q.pop().key, 3u);
  EXPECT_TRUE(q.empty());
}

// Holds `pending` entries and runs `holds` pop-then-push steps with delays
// uniform in [0, max_delay), checking every pop against the reference heap.
void hold_against_heap(EventQueue& q, HeapQueue& ref, Rng& rng, std::uint64_t& seq,
                       std::uint64_t max_delay, int holds) {
  for (int i = 0; i < holds; ++i) {
    ASSERT_EQ(q.top_time(), ref.top().time_ns) << "hold " << i;
    const QueueEntry a = q.pop();
    ASSERT_EQ(a.key, ref.top().key) << "hold " << i;
    ref.pop();
    const QueueEntry next{a.time_ns + static_cast<std::int64_t>(rng.below(max_delay)), seq++ << 24};
    q.push(next);
    ref.push(next);
  }
}

// The wheel's slot width follows the delays: it widens until nearly every push
// lands within the wheel's reach of 2^(width + 11) ns, and narrows again when
// slots fill with distinct times that a shorter reach would still hold.
TEST(EventQueueWheel, SlotWidthFollowsTheDelays) {
  EventQueue q;
  HeapQueue ref;
  Rng rng(5, "test.queue.width");
  std::uint64_t seq = 0;
  for (int i = 0; i < 1000; ++i) {
    const QueueEntry e{static_cast<std::int64_t>(rng.below(1 << 20)), seq++ << 24};
    q.push(e);
    ref.push(e);
  }
  EXPECT_EQ(q.slot_width_log2(), EventQueue::kInitialWidth);
  hold_against_heap(q, ref, rng, seq, std::uint64_t{1} << 30, 150'000);  // delays up to ~1 s
  // A reach of 2^30 ns holds every delay; one of 2^29 would miss half of them.
  EXPECT_GE(q.slot_width_log2(), 19);
  EXPECT_LE(q.slot_width_log2(), 20);
  // Drain, then hold 1,000 entries within 4 us of each other.
  std::int64_t now = 0;
  while (!q.empty()) {
    const QueueEntry a = q.pop();
    ASSERT_EQ(a.key, ref.top().key);
    ref.pop();
    now = a.time_ns;
  }
  for (int i = 0; i < 1000; ++i) {
    const QueueEntry e{now + static_cast<std::int64_t>(rng.below(1 << 12)), seq++ << 24};
    q.push(e);
    ref.push(e);
  }
  hold_against_heap(q, ref, rng, seq, std::uint64_t{1} << 12, 150'000);
  // Slots of at most 16 ns keep them apart.
  EXPECT_LE(q.slot_width_log2(), 4);
  drain_against(q, ref);
}

// A lone entry far past the wheel's reach, then one nearer: the queue jumps
// to the far one only when nothing nearer is left.
TEST(EventQueueWheel, JumpsAcrossEmptyStretches) {
  EventQueue q;
  q.push({std::int64_t{3'600} * 1'000'000'000, 1});  // an hour on
  q.push({5, 2});
  EXPECT_EQ(q.pop().key, 2u);
  q.push({7'000'000, 3});  // past the initial 2.1 ms reach
  EXPECT_EQ(q.top_time(), 7'000'000);
  EXPECT_EQ(q.pop().key, 3u);
  q.push({INT64_MAX, 4});  // the end of time
  EXPECT_EQ(q.pop().key, 1u);
  EXPECT_EQ(q.pop().key, 4u);
  EXPECT_TRUE(q.empty());
}

// Many entries within one slot of the wheel, pushed while that slot is being
// served: the served slot's sorted run must drop its removed prefix when it
// keeps few entries, and hand over to its radix heap when it keeps many, in
// either case without breaking order (classes out of order included).
TEST(EventQueueWheel, ServedSlotStaysOrderedAsItFillsAndEmpties) {
  EventQueue q;
  HeapQueue ref;
  Rng rng(11, "test.queue.served");
  std::uint64_t seq = 0;
  std::int64_t now = 0;
  auto push = [&] {
    // Within a few hundred nanoseconds: inside the 1.024 us initial slot.
    const QueueEntry e{now + static_cast<std::int64_t>(rng.below(300)),
                       (rng.below(4) << 61) | (seq++ << 24)};
    q.push(e);
    ref.push(e);
  };
  auto pop = [&] {
    ASSERT_EQ(q.top_time(), ref.top().time_ns);
    const QueueEntry a = q.pop();
    ASSERT_EQ(a.key, ref.top().key);
    ref.pop();
    now = a.time_ns;
  };
  push();
  for (int round = 0; round < 20; ++round) {
    // Steady: one in, one out, a handful pending.
    for (int i = 0; i < 4; ++i) push();
    for (int i = 0; i < 500; ++i) {
      push();
      pop();
    }
    // Filling: two in, one out, until well past the run's limit.
    for (int i = 0; i < 200; ++i) {
      push();
      push();
      pop();
    }
    while (!q.empty()) pop();
    push();
  }
  while (!q.empty()) pop();
  EXPECT_TRUE(ref.empty());
}

}  // namespace
}  // namespace waggle::core
