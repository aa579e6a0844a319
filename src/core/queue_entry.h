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

namespace waggle::core {

struct QueueEntry {
  std::int64_t time_ns;  // never negative
  std::uint64_t key;
};
static_assert(sizeof(QueueEntry) == 16);

inline bool entry_less(const QueueEntry& a, const QueueEntry& b) {
  return a.time_ns != b.time_ns ? a.time_ns < b.time_ns : a.key < b.key;
}

}  // namespace waggle::core
