#pragma once
// RadixQueue: a radix heap on event time, the tiers of the simulator's
// future-event set behind its timing wheel (event_queue.h).
//
// A discrete-event kernel only removes the earliest event and never schedules
// before the current time, so the times it removes never decrease. A radix
// heap (Ahuja, Mehlhorn, Orlin and Tarjan, 1990) exploits exactly that. With
// `last` the time of the most recent removal, an entry of time t lives
//   * in bucket 0 if t == last;
//   * else in bucket (L, d), where digit L (6 bits: bits 6L..6L+5) holds the
//     highest bit in which t and last differ, and d is t's value of digit L.
// Every entry of (L, d) is earlier than every entry of (L, d') for d < d', and
// of any level above L, so the lowest non-empty bucket, found from two masks,
// holds the minimum. Buckets are unsorted arrays. When bucket 0 is empty, the
// lowest bucket is emptied: `last` becomes its smallest time (kept per bucket)
// and each of its entries moves to a lower level; a bucket holding a single
// entry is popped directly instead, since that entry is the minimum. An entry
// thus moves at most 11 times and in practice once per 6-bit digit of its
// delay (two or three times for a millisecond), each move a sequential append:
// no comparisons between entries, and past the caches the traffic is
// streaming rather than a miss per level of a heap.
//
// Bucket 0 holds the entries of one instant as a small binary heap ordered by
// key, so equal times still leave in (class, first in, first out) order (see
// queue_entry.h). An entry pushed at time == last goes straight there,
// whatever its class.
//
// `last` starts at 0. Pushing a time before `last` into a non-empty queue is
// allowed but slow (every entry is re-bucketed, O(n)). The simulator never does
// it: it refuses the past, and `last` never passes its clock while events are
// pending.
//
// Complexity: push O(1) (plus O(log m) for m entries at the current instant);
// pop amortised O(digits of the delay), top_time and next_key_hint O(1).
// Not thread-safe.

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

#include "core/queue_entry.h"

namespace waggle::core {

class RadixQueue {
 public:
  RadixQueue() = default;
  RadixQueue(const RadixQueue&) = delete;
  RadixQueue& operator=(const RadixQueue&) = delete;
  ~RadixQueue() {
    for (Bucket& b : buckets_) std::free(b.data);
  }

  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }

  // Time of the smallest entry, without moving anything. REQUIRES: !empty().
  std::int64_t top_time() const {
    return !near_.empty() ? near_.front().time_ns : buckets_[lowest()].min;
  }

  // The key of the entry most likely to leave next, without moving anything:
  // exact unless several pending entries share the smallest time. For
  // prefetching that event's payload a whole event ahead. REQUIRES: !empty().
  std::uint64_t next_key_hint() const {
    if (!near_.empty()) return near_.front().key;
    const Bucket& b = buckets_[lowest()];
    return b.data[b.argmin].key;
  }

  void push(QueueEntry e) {
    if (e.time_ns < last_) {
      if (size_ == 0) {
        last_ = e.time_ns;  // nothing to re-bucket
      } else {
        rebase(e.time_ns);
      }
    }
    ++size_;
    place(e);
  }

  // Removes and returns the smallest entry. REQUIRES: !empty().
  QueueEntry pop() {
    if (near_.empty()) {
      const std::size_t index = lowest();
      Bucket& b = buckets_[index];
      if (b.size == 1) {
        // A lone entry is the minimum: take it without moving it to bucket 0.
        // Its time becomes last_, which leaves every other entry's bucket valid.
        last_ = b.min;
        unlink(b, index);
        --size_;
        return b.data[0];
      }
      settle(index);
    }
    const QueueEntry e = near_.front();
    if (near_.size() > 1) std::pop_heap(near_.begin(), near_.end(), later);
    near_.pop_back();
    --size_;
    return e;
  }

  // Empties the queue and measures later pushes from `origin`: pushes at or
  // after it stay on the fast path, and the closer they are to it the fewer
  // times they move.
  void clear(std::int64_t origin = 0) {
    last_ = origin;
    near_.clear();
    for (Bucket& b : buckets_) {
      b.size = 0;
      b.min = kNoTime;
    }
    digit_mask_.fill(0);
    level_mask_ = 0;
    size_ = 0;
  }

  // Measures later pushes from `origin`, as clear(origin) does, without
  // touching the buckets. REQUIRES: empty().
  void restart(std::int64_t origin) { last_ = origin; }

  // Appends every entry, in no particular order, to `out` and empties the
  // queue (as clear(origin)).
  void drain_into(std::vector<QueueEntry>& out, std::int64_t origin) {
    out.insert(out.end(), near_.begin(), near_.end());
    for (const Bucket& b : buckets_) out.insert(out.end(), b.data, b.data + b.size);
    clear(origin);
  }

 private:
  // Digits of kDigitBits bits: level L holds entries whose highest bit
  // differing from last_ lies in digit L, one bucket per value of that digit.
  static constexpr int kDigitBits = 6;  // 64 buckets a level: one mask word
  static constexpr int kDigits = 1 << kDigitBits;
  static constexpr int kLevels = (64 + kDigitBits - 1) / kDigitBits;
  static constexpr std::int64_t kNoTime = std::numeric_limits<std::int64_t>::max();

  struct Bucket {
    QueueEntry* data = nullptr;
    std::uint32_t size = 0;
    std::uint32_t capacity = 0;
    std::int64_t min = kNoTime;  // smallest time in the bucket
    std::uint32_t argmin = 0;    // where that time first sits
  };

  std::size_t lowest() const {
    const int level = std::countr_zero(level_mask_);
    return static_cast<std::size_t>(level * kDigits + std::countr_zero(digit_mask_[level]));
  }

  // REQUIRES: e.time_ns >= last_.
  void place(const QueueEntry& e) {
    const std::uint64_t diff =
        static_cast<std::uint64_t>(e.time_ns) ^ static_cast<std::uint64_t>(last_);
    if (diff == 0) {
      near_.push_back(e);
      if (near_.size() > 1) std::push_heap(near_.begin(), near_.end(), later);
      return;
    }
    const int level = (63 - std::countl_zero(diff)) / kDigitBits;
    const auto digit = static_cast<int>(
        (static_cast<std::uint64_t>(e.time_ns) >> (level * kDigitBits)) & (kDigits - 1));
    Bucket& b = buckets_[static_cast<std::size_t>(level * kDigits + digit)];
    if (b.size == b.capacity) grow_entries(b.data, b.capacity, 16);
    // Selects, not a branch: whether an entry is its bucket's earliest is a
    // coin toss the predictor cannot learn.
    const bool earliest = e.time_ns < b.min;
    b.min = earliest ? e.time_ns : b.min;
    b.argmin = earliest ? b.size : b.argmin;
    b.data[b.size++] = e;
    digit_mask_[static_cast<std::size_t>(level)] |= std::uint64_t{1} << digit;
    level_mask_ |= 1u << level;
  }

  // Marks bucket `index` empty.
  void unlink(Bucket& b, std::size_t index) {
    b.size = 0;
    b.min = kNoTime;
    const auto level = index / kDigits;
    digit_mask_[level] &= ~(std::uint64_t{1} << (index % kDigits));
    level_mask_ &= ~(static_cast<std::uint32_t>(digit_mask_[level] == 0) << level);
  }

  // Empties the lowest bucket, `index`, into lower levels and bucket 0.
  // REQUIRES: bucket 0 is empty and `index` == lowest().
  void settle(std::size_t index) {
    Bucket& from = buckets_[index];
    last_ = from.min;
    const std::uint32_t n = from.size;
    unlink(from, index);
    // Every entry agrees with the new last_ above this level, so it lands in
    // a lower level (or in bucket 0): never back in `from`.
    for (std::uint32_t i = 0; i < n; ++i) place(from.data[i]);
  }

  // Restarts the buckets from a time before last_: the slow path for a push
  // into the past of the most recent removal.
  void rebase(std::int64_t time) {
    std::vector<QueueEntry> all;
    all.reserve(size_);
    all.insert(all.end(), near_.begin(), near_.end());
    for (const Bucket& b : buckets_) all.insert(all.end(), b.data, b.data + b.size);
    const std::size_t n = size_;
    clear();
    size_ = n;
    last_ = time;
    for (const QueueEntry& e : all) place(e);
  }

  static bool later(const QueueEntry& a, const QueueEntry& b) { return entry_less(b, a); }

  std::vector<QueueEntry> near_;  // bucket 0: the entries at time last_, a min-heap by key
  std::array<Bucket, static_cast<std::size_t>(kLevels* kDigits)> buckets_{};
  std::array<std::uint64_t, kLevels> digit_mask_{};  // bit d of [L]: bucket (L, d) is non-empty
  std::uint32_t level_mask_ = 0;                     // bit L: some bucket of level L is non-empty
  std::int64_t last_ = 0;
  std::size_t size_ = 0;
};

}  // namespace waggle::core
