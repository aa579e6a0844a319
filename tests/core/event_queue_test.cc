#include "core/event_queue.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "core/heap_queue.h"
#include "core/rng.h"

namespace waggle::core {
namespace {

TEST(EventQueue, PopsInKeyOrderAcrossGrowth) {
  EventQueue q;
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

TEST(EventQueue, KeyBreaksTimeTies) {
  EventQueue q;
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
TEST(EventQueue, MatchesHeapOnMonotoneWorkload) {
  EventQueue radix;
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
  while (!radix.empty()) {
    ASSERT_EQ(radix.pop().key, heap.top().key);
    heap.pop();
  }
  EXPECT_TRUE(heap.empty());
}

// Pushing before the most recent removal is not what the simulator does, but
// the queue must still order it correctly (through its slow path).
TEST(EventQueue, PushBeforeLastRemovalStillOrders) {
  EventQueue q;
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

TEST(EventQueue, ClearEmptiesAndRestarts) {
  EventQueue q;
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

}  // namespace
}  // namespace waggle::core
