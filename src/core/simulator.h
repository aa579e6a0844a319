#pragma once
// Simulator: the discrete-event kernel. It owns the clock and the future-event
// set and runs events in order of (time, class, insertion).
//
// Events are small inline callables (a lambda capturing a few pointers and
// integers, at most kInlineBytes, trivially copyable and destructible); they
// are stored in a slot table, never on the heap per event, and the queue holds
// only 16-byte keys. Scheduling in the past throws std::invalid_argument; time
// never runs backwards. Cancellation is lazy: a cancelled event stays queued
// and is skipped when it reaches the front.
//
// A Simulator belongs to one run and one thread; it is not thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/event_queue.h"
#include "core/time.h"

namespace waggle::core {

// Kinds of events that fall at the same instant run in this order. Within a
// class, equal-time events run first in, first out.
enum class EventClass : std::uint8_t {
  kDelivery = 0,  // radio deliveries: a packet arriving at tick t is read at tick t
  kTick = 1,      // robot motion / controller ticks
  kSample = 2,    // metric sampling, after the tick it samples
  kControl = 3,   // stop requests, progress, anything that must run last
};
inline constexpr int kEventClassCount = 4;

// Names a scheduled event so it can be cancelled. A handle outlives its event
// harmlessly: cancelling an event that already ran (or was cancelled) is a no-op.
struct EventHandle {
  std::uint32_t slot = UINT32_MAX;
  std::uint32_t generation = 0;
};

class Simulator {
 public:
  static constexpr std::size_t kInlineBytes = 48;

  Simulator() = default;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  Time now() const { return now_; }

  // Schedules `fn()` at absolute time `at`. REQUIRES: at >= now() (else throws
  // std::invalid_argument naming both times). O(1) (see event_queue.h).
  template <class F>
  EventHandle schedule_at(Time at, EventClass cls, F&& fn);

  // Schedules `fn()` after `delay` (>= 0).
  template <class F>
  EventHandle schedule_in(Time delay, EventClass cls, F&& fn) {
    return schedule_at(now_ + delay, cls, std::forward<F>(fn));
  }

  // Cancels a pending event. Returns true if it was pending, false if it had
  // already run or been cancelled. O(1).
  bool cancel(EventHandle h);

  // Runs events until the queue is empty or stop() is called.
  void run() { run_until(Time::max()); }
  // Runs every event with time <= until (an event exactly at `until` runs),
  // then sets now() to `until` if it was not stopped and until is finite.
  void run_until(Time until);
  // Runs the next event (skipping cancelled ones), if any. Returns false when
  // nothing was left to run.
  bool step();
  // Makes run()/run_until() return after the current event.
  void stop() { stopped_ = true; }
  // True after stop() until the next run()/run_until().
  bool stopped() const { return stopped_; }
  // The time of the next event in the queue, or Time::max() when it is empty
  // (a cancelled event may be the one reported: running to it runs nothing).
  Time next_time() { return queue_.empty() ? Time::max() : Time::ns(queue_.top_time()); }

  std::uint64_t executed() const {
    std::uint64_t total = 0;
    for (const std::uint64_t n : executed_by_class_) total += n;
    return total;
  }
  std::uint64_t executed(EventClass cls) const { return executed_by_class_[static_cast<int>(cls)]; }
  std::uint64_t cancelled() const { return cancelled_total_; }
  // Events scheduled and neither run nor cancelled.
  std::size_t pending() const { return queue_.size() - cancelled_in_queue_; }

  void reserve(std::size_t events) {
    records_.reserve(events);
    free_slots_.reserve(events);
  }

 private:
  struct alignas(16) Record {
    void (*invoke)(void* storage) = nullptr;  // nullptr: free or cancelled
    std::uint32_t generation = 0;
    alignas(16) unsigned char storage[kInlineBytes];
  };
  static_assert(sizeof(Record) == 64);

  static constexpr int kSlotBits = 24;
  static constexpr int kSeqBits = 37;
  static constexpr std::uint64_t kSlotMask = (std::uint64_t{1} << kSlotBits) - 1;
  static constexpr std::uint64_t kMaxSeq = (std::uint64_t{1} << kSeqBits) - 1;

  static constexpr std::uint32_t kNoSlot = UINT32_MAX;

  // Pops the earliest queued event and runs it unless cancelled. Returns
  // whether it ran.
  bool execute_next();
  std::uint32_t alloc_slot() {
    if (spare_slot_ != kNoSlot) [[likely]] {
      const std::uint32_t slot = spare_slot_;
      spare_slot_ = kNoSlot;
      return slot;
    }
    if (!free_slots_.empty()) {
      const std::uint32_t slot = free_slots_.back();
      free_slots_.pop_back();
      return slot;
    }
    return grow_slots();
  }
  std::uint32_t grow_slots();
  void free_slot(std::uint32_t slot);
  [[noreturn]] void throw_past(Time at) const;
  [[noreturn]] static void throw_capacity(const char* what);

  EventQueue queue_;
  std::vector<Record> records_;
  // Free slots as a stack of ids, not a list threaded through the records:
  // when one event schedules many (a broadcast's deliveries), walking such a
  // list would miss the cache once per event in a large table.
  std::vector<std::uint32_t> free_slots_;
  // A free slot kept off free_slots_: the slot of the event last run, so that
  // its handler's first schedule takes it back without touching the stack
  // (most handlers schedule a successor). kNoSlot once taken; if the handler
  // took none, the next event puts it on the stack.
  std::uint32_t spare_slot_ = kNoSlot;
  Time now_;
  std::uint64_t next_seq_ = 0;
  std::array<std::uint64_t, kEventClassCount> executed_by_class_{};
  std::uint64_t cancelled_total_ = 0;
  std::size_t cancelled_in_queue_ = 0;
  bool stopped_ = false;
};

template <class F>
EventHandle Simulator::schedule_at(Time at, EventClass cls, F&& fn) {
  using Fn = std::decay_t<F>;
  static_assert(sizeof(Fn) <= kInlineBytes,
                "event callable too large: capture less (a pointer and ids)");
  static_assert(alignof(Fn) <= 16, "event callable over-aligned");
  static_assert(
      std::is_trivially_copyable_v<Fn> && std::is_trivially_destructible_v<Fn>,
      "event callable must be trivially copyable and destructible (capture pointers and values)");
  static_assert(std::is_invocable_v<Fn&>, "event callable must be callable with no arguments");
  if (at < now_) throw_past(at);
  if (next_seq_ > kMaxSeq) throw_capacity("sequence numbers");
  const std::uint32_t slot = alloc_slot();
  Record& r = records_[slot];
  ::new (static_cast<void*>(r.storage)) Fn(std::forward<F>(fn));
  r.invoke = [](void* p) { (*static_cast<Fn*>(p))(); };
  const std::uint64_t key = (static_cast<std::uint64_t>(cls) << (kSeqBits + kSlotBits)) |
                            (next_seq_++ << kSlotBits) | slot;
  queue_.push(QueueEntry{at.count_ns(), key});
  return EventHandle{slot, r.generation};
}

}  // namespace waggle::core
