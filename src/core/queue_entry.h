#pragma once
// QueueEntry: one pending event as the future-event set sees it.
//
// key packs, from the most significant bit:
//   [ class : 3 bits | sequence : 37 bits | slot : 24 bits ]
// so ordering entries by (time, key) orders events by time, then by class,
// then first in, first out (sequence numbers are unique and increasing). The
// slot names where the event's payload lives; it never decides order because
// sequence numbers never tie.

#include <cstdint>
#include <cstdlib>
#include <new>

namespace waggle::core {

struct QueueEntry {
  std::int64_t time_ns;  // never negative
  std::uint64_t key;
};
static_assert(sizeof(QueueEntry) == 16);

inline bool entry_less(const QueueEntry& a, const QueueEntry& b) {
  return a.time_ns != b.time_ns ? a.time_ns < b.time_ns : a.key < b.key;
}

// Doubles an array of entries kept with realloc (to `initial` when empty):
// the queues' buckets and slots, which only ever hold trivially copyable
// entries. Throws std::bad_alloc, leaving the array as it was.
inline void grow_entries(QueueEntry*& data, std::uint32_t& capacity, std::uint32_t initial) {
  const std::uint32_t grown = capacity == 0 ? initial : 2 * capacity;
  void* p = std::realloc(data, grown * sizeof(QueueEntry));
  if (p == nullptr) throw std::bad_alloc();
  data = static_cast<QueueEntry*>(p);
  capacity = grown;
}

}  // namespace waggle::core
