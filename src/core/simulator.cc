#include "core/simulator.h"

namespace waggle::core {

std::uint32_t Simulator::grow_slots() {
  if (records_.size() > kSlotMask) throw_capacity("pending events (16M)");
  records_.emplace_back();
  return static_cast<std::uint32_t>(records_.size() - 1);
}

void Simulator::free_slot(std::uint32_t slot) {
  Record& r = records_[slot];
  r.invoke = nullptr;
  ++r.generation;  // stale handles no longer match
  free_slots_.push_back(slot);
}

bool Simulator::cancel(EventHandle h) {
  if (h.slot >= records_.size()) return false;
  Record& r = records_[h.slot];
  if (r.generation != h.generation || r.invoke == nullptr) return false;
  r.invoke = nullptr;  // the queue entry stays; it is skipped and freed when popped
  ++cancelled_total_;
  ++cancelled_in_queue_;
  return true;
}

bool Simulator::execute_next() {
  const QueueEntry e = queue_.pop();
  // Start fetching the next event's record now: past about 700 pending events
  // the slot table outgrows the first-level cache, and this hides most of
  // the miss behind the current handler.
  if (!queue_.empty()) __builtin_prefetch(&records_[queue_.next_key_hint() & kSlotMask]);
  const auto slot = static_cast<std::uint32_t>(e.key & kSlotMask);
  Record& r = records_[slot];
  void (*invoke)(void*) = r.invoke;
  if (invoke == nullptr) {  // cancelled
    --cancelled_in_queue_;
    free_slot(slot);
    return false;
  }
  // Copy the callable out and free its slot before running it: the handler
  // may schedule (reusing this slot, or growing the table).
  alignas(16) unsigned char local[kInlineBytes];
  std::memcpy(local, r.storage, kInlineBytes);
  r.invoke = nullptr;
  ++r.generation;                             // stale handles no longer match
  if (spare_slot_ != kNoSlot) [[unlikely]] {  // the last handler scheduled nothing
    free_slots_.push_back(spare_slot_);
  }
  spare_slot_ = slot;
  now_ = Time::ns(e.time_ns);
  ++executed_by_class_[e.key >> (kSeqBits + kSlotBits)];
  invoke(local);
  return true;
}

bool Simulator::step() {
  while (!queue_.empty()) {
    if (execute_next()) return true;
  }
  return false;
}

void Simulator::run_until(Time until) {
  stopped_ = false;
  while (!queue_.empty() && !stopped_) {
    if (queue_.top_time() > until.count_ns()) break;
    execute_next();
  }
  if (!stopped_ && until != Time::max() && now_ < until) now_ = until;
}

void Simulator::throw_past(Time at) const {
  throw std::invalid_argument("cannot schedule an event in the past: at " + at.to_string() +
                              " but now is " + now_.to_string());
}

void Simulator::throw_capacity(const char* what) {
  throw std::length_error(std::string("event kernel capacity exceeded: ") + what);
}

}  // namespace waggle::core
