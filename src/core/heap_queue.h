#pragma once
// HeapQueue: a 4-ary min-heap of 16-byte (time, key) entries.
//
// This was the simulator's future-event set before the radix queue
// (radix_queue.h) and the timing wheel in front of it (event_queue.h). It
// stays as the reference implementation: the tests check both against it on
// random workloads, and the hold benchmark runs all three so the gains are
// measured in one binary.
//
// An entry is (time, key) where key packs, from the most significant bit:
//   [ class : 3 bits | sequence : 37 bits | slot : 24 bits ]
// so comparing (time, key) as one unsigned 128-bit number orders events by
// time, then by class, then first in, first out (sequence numbers are unique
// and increasing). The slot names where the event's payload lives; it never
// decides order because sequence numbers never tie.
//
// Layout: four children of a node share one 64-byte cache line (the array is
// offset so that index 1 starts a line), which keeps a pop at about one cache
// miss per level of the heap once it outgrows the caches.
//
// Complexity: push O(log4 n) worst case, O(1) expected for random keys;
// pop O(log4 n); top O(1). Not thread-safe.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <utility>

#include "core/queue_entry.h"

namespace waggle::core {

class HeapQueue {
  __extension__ using U128 = unsigned __int128;
  // Times are never negative (the simulator refuses the past and starts at 0),
  // so the signed time orders the same as its unsigned bits.
  static U128 key_of(const QueueEntry& e) {
    return (static_cast<U128>(static_cast<std::uint64_t>(e.time_ns)) << 64) | e.key;
  }

 public:
  HeapQueue() = default;
  HeapQueue(const HeapQueue&) = delete;
  HeapQueue& operator=(const HeapQueue&) = delete;
  ~HeapQueue() { release(); }

  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }

  // REQUIRES: !empty().
  const QueueEntry& top() const { return data_[0]; }

  void push(QueueEntry e) {
    if (size_ == capacity_) grow();
    std::size_t hole = size_++;
    while (hole > 0) {
      const std::size_t parent = (hole - 1) >> 2;
      if (!less(e, data_[parent])) break;
      data_[hole] = data_[parent];
      hole = parent;
    }
    data_[hole] = e;
  }

  // Removes the smallest entry. REQUIRES: !empty().
  void pop() {
    const QueueEntry last = data_[--size_];
    const std::size_t n = size_;
    if (n == 0) return;
    // Bottom-up: walk the hole down to a leaf along the smallest children,
    // then sift the former last entry up from there. The last entry usually
    // belongs near the bottom, so this saves a comparison per level. The
    // minimum of four children is found with selects, not branches: with
    // random keys a branch there mispredicts half the time.
    std::size_t hole = 0;
    for (;;) {
      const std::size_t first = 4 * hole + 1;
      std::size_t best;
      if (first + 3 < n) {
        // While the four children are compared, fetch their children's lines
        // (one per child): past the caches this hides most of the next level's miss.
        const std::size_t grand = 4 * first + 1;
        if (grand + 15 < n) {
          __builtin_prefetch(&data_[grand]);
          __builtin_prefetch(&data_[grand + 4]);
          __builtin_prefetch(&data_[grand + 8]);
          __builtin_prefetch(&data_[grand + 12]);
        }
        const U128 k0 = key_of(data_[first]), k1 = key_of(data_[first + 1]);
        const U128 k2 = key_of(data_[first + 2]), k3 = key_of(data_[first + 3]);
        const bool c01 = k1 < k0, c23 = k3 < k2;
        const std::size_t b01 = first + c01, b23 = first + 2 + c23;
        const U128 m01 = c01 ? k1 : k0, m23 = c23 ? k3 : k2;
        best = m23 < m01 ? b23 : b01;
      } else if (first < n) {
        best = first;
        for (std::size_t c = first + 1; c < n; ++c) {
          if (less(data_[c], data_[best])) best = c;
        }
      } else {
        break;
      }
      data_[hole] = data_[best];
      hole = best;
    }
    while (hole > 0) {
      const std::size_t parent = (hole - 1) >> 2;
      if (!less(last, data_[parent])) break;
      data_[hole] = data_[parent];
      hole = parent;
    }
    data_[hole] = last;
  }

  void clear() { size_ = 0; }
  void reserve(std::size_t n) {
    while (capacity_ < n) grow();
  }

  static bool less(const QueueEntry& a, const QueueEntry& b) { return key_of(a) < key_of(b); }

 private:
  static constexpr std::size_t kOffset = 3;  // entries before index 0 in the line

  void grow() {
    const std::size_t cap = capacity_ == 0 ? 1024 - kOffset : 2 * (capacity_ + kOffset) - kOffset;
    auto* raw = static_cast<QueueEntry*>(
        ::operator new[]((cap + kOffset) * sizeof(QueueEntry), std::align_val_t{64}));
    QueueEntry* data = raw + kOffset;
    for (std::size_t i = 0; i < size_; ++i) data[i] = data_[i];
    release();
    raw_ = raw;
    data_ = data;
    capacity_ = cap;
  }
  void release() {
    if (raw_ != nullptr) ::operator delete[](raw_, std::align_val_t{64});
    raw_ = nullptr;
    data_ = nullptr;
  }

  QueueEntry* raw_ = nullptr;
  QueueEntry* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

}  // namespace waggle::core
