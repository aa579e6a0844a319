#include "core/event_queue.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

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
  std::sort(ref.begin(), ref.end(), EventQueue::less);
  for (const QueueEntry& want : ref) {
    ASSERT_FALSE(q.empty());
    EXPECT_EQ(q.top().time_ns, want.time_ns);
    EXPECT_EQ(q.top().key, want.key);
    q.pop();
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
  while (!q.empty()) {
    keys.push_back(q.top().key);
    q.pop();
  }
  EXPECT_EQ(keys, (std::vector<std::uint64_t>{9, 1, 2, 3}));
}

}  // namespace
}  // namespace waggle::core
