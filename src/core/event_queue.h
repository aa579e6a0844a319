#pragma once
// EventQueue: the simulator's future-event set, a timing wheel in front of
// radix heaps (radix_queue.h), with a slot width that adapts to the workload.
//
// Time is cut into slots of 2^width ns; `cur` is the slot being served. An
// entry of slot s lives
//   * in the served slot if s <= cur (s < cur only for a push before the
//     latest removal, which the simulator never makes);
//   * in the wheel if cur < s < cur + kSlots: an unsorted array per slot, at
//     index s mod kSlots, with a bitmap of non-empty slots and a summary word
//     over the bitmap;
//   * in `far_`, a radix heap, if s >= cur + kSlots.
// Every wheel entry is later than every entry of the served slot and earlier
// than every entry of `far_`. When the served slot runs dry, cur advances to
// the next non-empty slot (two count-trailing-zeros over the bitmap), the
// entries of `far_` that the advance brought within the wheel's reach move
// onto it, and the new slot's entries move into the served slot. The served
// slot is a run sorted by (time, key) if it held at most kCrowded entries
// when drained (removal is then a read, and a push, usually the latest entry,
// an append), else a radix heap, whose cost per entry does not grow with the
// count. Both order equal times by key, so ties keep (class, first in, first
// out) order (queue_entry.h).
//
// An entry whose delay is within the wheel's reach, kSlots * 2^width ns, thus
// moves twice (onto its slot, then into the served slot) however far ahead it
// is, where a radix heap alone moves it once per 6-bit digit of its delay.
// The width adapts. Every max(kTuneEpoch, size()) removals the queue looks at
// what it saw since the last look and, if the width should change by a step,
// rebuilds itself around the new one (O(size()), so O(1) amortised):
//   * one step wider if more than 1 push in 8 overshot the reach into `far_`;
//   * one step narrower if removals at distinct times outnumbered advances of
//     cur more than twice over (slots hold several distinct times) and a
//     reach of half would still have held at least 15 pushes in 16.
// The two rules cannot undo each other's step: after a widening, half the
// new reach is the old reach, which more than 1 push in 8 overshot.
//
// Complexity: push O(1); pop amortised O(1) for delays within the reach, plus
// the radix cost of entries beyond it and in crowded slots; top_time and
// next_key_hint amortised O(1) (they may advance cur, so they are not const).
// Not thread-safe.

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "core/queue_entry.h"
#include "core/radix_queue.h"

namespace waggle::core {

class EventQueue {
 public:
  static constexpr int kSlotBits = 11;
  static constexpr std::int64_t kSlots = std::int64_t{1} << kSlotBits;
  static constexpr int kInitialWidth = 10;  // 1.024 us slots: a 2.1 ms reach
  static constexpr int kMaxWidth = 40;      // 18-minute slots: a 26-day reach
  static constexpr std::uint64_t kTuneEpoch = 4096;
  static constexpr std::uint32_t kCrowded = 32;

  EventQueue() = default;
  EventQueue(const EventQueue&) = delete;
  EventQueue& operator=(const EventQueue&) = delete;
  ~EventQueue() {
    for (Slot& s : slots_) std::free(s.data);
  }

  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  // log2 of the slot width in nanoseconds, as adapted so far.
  int slot_width_log2() const { return width_; }

  // Time of the smallest entry. REQUIRES: !empty().
  std::int64_t top_time() {
    settle();
    return crowded_ ? crowd_.top_time() : run_[head_].time_ns;
  }

  // The key of the entry most likely to leave next (exact unless several
  // entries share the smallest time), for prefetching its payload.
  // REQUIRES: !empty().
  std::uint64_t next_key_hint() {
    settle();
    return crowded_ ? crowd_.next_key_hint() : run_[head_].key;
  }

  void push(QueueEntry e) {
    ++size_;
    const std::int64_t ahead = (e.time_ns >> width_) - cur_;
    stats_.beyond_half += static_cast<std::uint64_t>(ahead >= kSlots / 2);
    place(e, ahead);
  }

  // Removes and returns the smallest entry. REQUIRES: !empty().
  QueueEntry pop() {
    settle();
    --size_;
    const QueueEntry e = pop_now();
    stats_.distinct += static_cast<std::uint64_t>(e.time_ns != last_pop_);
    last_pop_ = e.time_ns;
    if (++stats_.pops >= std::max<std::uint64_t>(kTuneEpoch, size_)) [[unlikely]] {
      retune();
    }
    return e;
  }

  void clear() {
    run_.clear();
    head_ = 0;
    crowd_.clear();
    crowded_ = false;
    far_.clear();
    for (Slot& s : slots_) s.size = 0;
    occupied_.fill(0);
    summary_ = 0;
    wheel_size_ = 0;
    size_ = 0;
    cur_ = 0;
    last_pop_ = 0;
    stats_ = {};
    stats_size_ = 0;
  }

 private:
  static constexpr std::size_t kWords = static_cast<std::size_t>(kSlots / 64);
  static_assert(kWords <= 64, "the summary is one word");
  static constexpr std::int64_t kIndexMask = kSlots - 1;

  struct Slot {
    QueueEntry* data = nullptr;
    std::uint32_t size = 0;
    std::uint32_t capacity = 0;
  };

  // What the removals since the last retune saw.
  struct Stats {
    std::uint64_t pops = 0;
    std::uint64_t pushes = 0;       // filled in by retune() from pops and the size change
    std::uint64_t beyond = 0;       // pushes past the wheel's reach
    std::uint64_t beyond_half = 0;  // pushes past half of it
    std::uint64_t advances = 0;     // moves of cur_ to a later slot
    std::uint64_t distinct = 0;     // removals at a later time than the one before
  };

  // `ahead` is e's slot minus cur_.
  void place(const QueueEntry& e, std::int64_t ahead) {
    if (ahead <= 0) {
      push_now(e);
    } else if (ahead < kSlots) {
      append(e, static_cast<std::size_t>((cur_ + ahead) & kIndexMask));
    } else {
      ++stats_.beyond;
      far_.push(e);
    }
  }

  void append(const QueueEntry& e, std::size_t index) {
    Slot& s = slots_[index];
    if (s.size == s.capacity) grow_entries(s.data, s.capacity, 4);
    s.data[s.size++] = e;
    occupied_[index / 64] |= std::uint64_t{1} << (index % 64);
    summary_ |= std::uint64_t{1} << (index / 64);
    ++wheel_size_;
  }

  // Makes the served slot non-empty unless the whole queue is empty.
  void settle() {
    if (!now_empty() || size_ == 0) [[likely]] {
      return;
    }
    ++stats_.advances;
    cur_ = wheel_size_ > 0 ? cur_ + distance_to_next() : far_.top_time() >> width_;
    // The advance brings far_'s earliest entries within reach (and, after a
    // jump, into the slot itself).
    while (!far_.empty() && (far_.top_time() >> width_) < cur_ + kSlots) {
      const QueueEntry e = far_.pop();
      append(e, static_cast<std::size_t>((e.time_ns >> width_) & kIndexMask));
    }
    drain(static_cast<std::size_t>(cur_ & kIndexMask));
  }

  // Slots from cur_ to the next non-empty one. REQUIRES: wheel_size_ > 0.
  std::int64_t distance_to_next() const {
    const auto here = static_cast<std::size_t>(cur_ & kIndexMask);
    const std::size_t start = (here + 1) & static_cast<std::size_t>(kIndexMask);
    const std::size_t word = start / 64;
    const std::uint64_t rest = occupied_[word] & (~std::uint64_t{0} << (start % 64));
    std::size_t index;
    if (rest != 0) {
      index = word * 64 + static_cast<std::size_t>(std::countr_zero(rest));
    } else {
      // Later words first, then wrap around to the lowest non-empty one.
      const std::uint64_t later = word + 1 < 64 ? summary_ & (~std::uint64_t{0} << (word + 1)) : 0;
      const auto w = static_cast<std::size_t>(std::countr_zero(later != 0 ? later : summary_));
      index = w * 64 + static_cast<std::size_t>(std::countr_zero(occupied_[w]));
    }
    return static_cast<std::int64_t>((index - here) & static_cast<std::size_t>(kIndexMask));
  }

  // Moves every entry of wheel slot `index` into the served slot.
  // REQUIRES: the slot is non-empty and the served slot empty.
  void drain(std::size_t index) {
    Slot& s = slots_[index];
    const std::uint32_t n = s.size;
    s.size = 0;
    wheel_size_ -= n;
    occupied_[index / 64] &= ~(std::uint64_t{1} << (index % 64));
    summary_ &= ~(static_cast<std::uint64_t>(occupied_[index / 64] == 0) << (index / 64));
    crowded_ = n > kCrowded;
    if (crowded_) {
      crowd_.restart(cur_ << width_);  // the slot's start
      for (std::uint32_t i = 0; i < n; ++i) crowd_.push(s.data[i]);
      return;
    }
    run_.assign(s.data, s.data + n);
    head_ = 0;
    // Insertion sort: n is at most kCrowded, and usually one or two.
    for (std::size_t i = 1; i < n; ++i) {
      const QueueEntry e = run_[i];
      std::size_t j = i;
      for (; j > 0 && entry_less(e, run_[j - 1]); --j) run_[j] = run_[j - 1];
      run_[j] = e;
    }
  }

  // Picks the slot width from stats_ and, if it changed, rebuilds the queue
  // around it: O(size()).
  void retune() {
    Stats s = stats_;
    s.pushes = s.pops + size_ - stats_size_;
    stats_ = {};
    stats_size_ = size_;
    int width = width_;
    if (s.beyond * 8 > s.pushes) {
      width = std::min(width_ + 1, kMaxWidth);
    } else if (width_ > 0 && s.distinct > 2 * s.advances + 2 && s.beyond_half * 16 < s.pushes) {
      width = width_ - 1;
    }
    if (width == width_) return;
    std::vector<QueueEntry> all;
    all.reserve(size_);
    all.insert(all.end(), run_.begin() + static_cast<std::ptrdiff_t>(head_), run_.end());
    run_.clear();
    head_ = 0;
    crowd_.drain_into(all, last_pop_);
    for (Slot& slot : slots_) {
      all.insert(all.end(), slot.data, slot.data + slot.size);
      slot.size = 0;
    }
    occupied_.fill(0);
    summary_ = 0;
    wheel_size_ = 0;
    width_ = width;
    // Entries up to the end of the latest removal's slot go back to the
    // served slot.
    cur_ = last_pop_ >> width_;
    // far_ keeps what lies past the reach; saturate where that is past the
    // end of time (then nothing does).
    const std::int64_t reach_end =
        cur_ + kSlots <= (INT64_MAX >> width_) ? (cur_ + kSlots) << width_ : INT64_MAX;
    far_.drain_into(all, reach_end);
    for (const QueueEntry& e : all) place(e, (e.time_ns >> width_) - cur_);
  }

  bool now_empty() const { return crowded_ ? crowd_.empty() : head_ == run_.size(); }

  void push_now(const QueueEntry& e) {
    if (crowded_) {
      crowd_.push(e);
      return;
    }
    if (run_.size() >= 2 * kCrowded) [[unlikely]] {
      if (run_.size() - head_ >= kCrowded) {
        crowd_from_run(e);
        return;
      }
      // Drop the removed prefix: at least kCrowded entries, for fewer moved.
      run_.erase(run_.begin(), run_.begin() + static_cast<std::ptrdiff_t>(head_));
      head_ = 0;
    }
    // Usually the latest entry: the insertion stops at once.
    run_.push_back(e);
    std::size_t j = run_.size() - 1;
    for (; j > head_ && entry_less(e, run_[j - 1]); --j) run_[j] = run_[j - 1];
    run_[j] = e;
  }

  QueueEntry pop_now() {
    if (crowded_) return crowd_.pop();
    const QueueEntry e = run_[head_];
    if (++head_ == run_.size()) {
      run_.clear();
      head_ = 0;
    }
    return e;
  }

  // The served slot outgrew the run: moves the run and `e` into crowd_.
  void crowd_from_run(const QueueEntry& e) {
    crowd_.restart(std::min(run_[head_].time_ns, e.time_ns));
    for (std::size_t i = head_; i < run_.size(); ++i) crowd_.push(run_[i]);
    crowd_.push(e);
    run_.clear();
    head_ = 0;
    crowded_ = true;
  }

  // The served slot: run_[head_..], sorted by (time, key), or crowd_ if
  // crowded_. A slot is crowded if it drains with more than kCrowded entries,
  // or if its run reaches 2 * kCrowded entries of which kCrowded or more are
  // pending; else the removed prefix is dropped there. So run_ never exceeds
  // 2 * kCrowded entries, and an insertion shifts fewer than that.
  std::vector<QueueEntry> run_;
  std::size_t head_ = 0;
  RadixQueue crowd_;
  bool crowded_ = false;
  std::array<Slot, static_cast<std::size_t>(kSlots)> slots_{};
  std::array<std::uint64_t, kWords> occupied_{};  // bit i: slot i is non-empty
  std::uint64_t summary_ = 0;                     // bit w: occupied_[w] != 0
  RadixQueue far_;
  std::int64_t cur_ = 0;  // the slot being served
  int width_ = kInitialWidth;
  std::size_t wheel_size_ = 0;
  std::size_t size_ = 0;
  std::int64_t last_pop_ = 0;
  Stats stats_;
  std::size_t stats_size_ = 0;  // size() when stats_ was last reset
};

}  // namespace waggle::core
