// The medium's delivery path: a broadcast's links through the channel into
// batches by arrival time, collisions, and the delivery events that fill
// the inboxes (net/medium.h describes the costs). About 400 lines: the
// batches, the coalesced windows and collisions share the arrival bookkeeping.

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <string>
#include <string_view>

#include "net/medium.h"
#include "net/medium_internal.h"
#include "net/trace.h"

namespace waggle::net {

std::uint32_t Medium::recent_batch(std::int64_t arrival_ns) const {
  for (auto it = recent_batches_.rbegin(); it != recent_batches_.rend(); ++it) {
    if (it->first == arrival_ns) return it->second;
  }
  return kNone;
}

std::uint32_t Medium::open_batch(std::int64_t arrival_ns, const Item* first) {
  std::uint32_t b;
  if (!free_batches_.empty()) {
    b = free_batches_.back();
    free_batches_.pop_back();
  } else {
    b = static_cast<std::uint32_t>(batches_.size());
    batches_.emplace_back();
    carried_item_.emplace_back();
    if (filled_.size() * 64 < batches_.size()) filled_.push_back(0);
  }
  if (recent_batches_.size() == kRecentBatches) recent_batches_.erase(recent_batches_.begin());
  recent_batches_.emplace_back(arrival_ns, b);
  if (first != nullptr) {
    carried_item_[b] = *first;  // for for_each_in_flight only
    sim_.schedule_at(core::Time::ns(arrival_ns), core::EventClass::kDelivery,
                     [this, b, it = *first] { deliver_first(b, it); });
  } else {
    sim_.schedule_at(core::Time::ns(arrival_ns), core::EventClass::kDelivery,
                     [this, b] { deliver(b); });
  }
  return b;
}

void Medium::add_coalesced(std::int64_t arrival_ns, const Item& item) {
  // The window's event time: the arrival itself on a slot boundary, else 1 ns
  // before the next boundary (deliveries run before the runner's sample at
  // that instant and before the tick that reads them); past the last
  // boundary time can hold, a window of its own at the arrival.
  const std::int64_t slot = slot_.count_ns();
  const std::int64_t q = arrival_ns / slot;
  const bool on_boundary = arrival_ns - q * slot == 0;
  std::int64_t at = arrival_ns;
  if (!on_boundary) {
    if (__builtin_mul_overflow(q + 1, slot, &at)) [[unlikely]] at = arrival_ns;
    else --at;
  }
  // Pending windows within kWindowRing event times of one another sit in a
  // ring by event time (two per slot: the one before a boundary and the one
  // on it); farther ones, rare, in a map.
  const auto key = static_cast<std::uint64_t>(q) * 2 + (on_boundary ? 1 : 0);
  RingSlot& r = window_ring_[key % kWindowRing];
  std::uint32_t w = kNone;
  if (r.window != kNone && r.at_ns == at) {
    w = r.window;
  } else {
    const auto off_ring = window_at_.empty() ? window_at_.end() : window_at_.find(at);
    if (off_ring != window_at_.end()) {
      w = off_ring->second;  // opened while the ring slot was taken
    } else if (r.window == kNone) {
      w = open_window(at, key);
      r = RingSlot{at, w};
    } else {
      const auto [it, made] = window_at_.try_emplace(at, kNone);
      if (made) it->second = open_window(at, key);
      w = it->second;
    }
  }
  windows_[w].items.push_back(Timed{arrival_ns, item});
}

std::uint32_t Medium::open_window(std::int64_t at_ns, std::uint64_t ring_key) {
  std::uint32_t w;
  if (!free_windows_.empty()) {
    w = free_windows_.back();
    free_windows_.pop_back();
  } else {
    w = static_cast<std::uint32_t>(windows_.size());
    windows_.emplace_back();
  }
  windows_[w].at_ns = at_ns;
  windows_[w].ring_key = ring_key;
  sim_.schedule_at(core::Time::ns(at_ns), core::EventClass::kDelivery, [this, w] { deliver_window(w); });
  return w;
}

void Medium::deliver_window(std::uint32_t w) {
  Window& win = windows_[w];
  RingSlot& r = window_ring_[win.ring_key % kWindowRing];
  if (r.window == w) r.window = kNone;
  else window_at_.erase(win.at_ns);
  // Arrival order, ties in order of send (the items' order): what one event
  // per arrival time would have done. A window spans less than one slot, so
  // a stable radix sort on the offset from its start does it in a few passes.
  const std::size_t n = win.items.size();
  const std::int64_t first = win.items.front().arrival_ns;
  std::int64_t lo = first, hi = first;
  for (const Timed& t : win.items) {
    lo = std::min(lo, t.arrival_ns);
    hi = std::max(hi, t.arrival_ns);
  }
  if (lo == hi) {
    for (const Timed& t : win.items) deliver_item(t.item, t.arrival_ns);
  } else {
    sort_key_.resize(n);
    order_.resize(n);
    order_tmp_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      sort_key_[i] = static_cast<std::uint64_t>(win.items[i].arrival_ns - lo);
      order_[i] = static_cast<std::uint32_t>(i);
    }
    const auto span = static_cast<std::uint64_t>(hi - lo);
    constexpr int kBits = 9;
    constexpr std::size_t kBuckets = std::size_t{1} << kBits;
    for (int shift = 0; shift < 64 && (span >> shift) != 0; shift += kBits) {
      std::size_t count[kBuckets + 1] = {};
      for (std::uint32_t i : order_) ++count[((sort_key_[i] >> shift) & (kBuckets - 1)) + 1];
      for (std::size_t d = 1; d <= kBuckets; ++d) count[d] += count[d - 1];
      for (std::uint32_t i : order_) order_tmp_[count[(sort_key_[i] >> shift) & (kBuckets - 1)]++] = i;
      order_.swap(order_tmp_);
    }
    for (std::uint32_t i : order_) deliver_item(win.items[i].item, win.items[i].arrival_ns);
  }
  win.items.clear();
  free_windows_.push_back(w);
}

void Medium::add_item(std::int64_t arrival_ns, const Item& item, core::Time airtime) {
  if (coalesce_) {  // never with collisions (coalesce_deliveries)
    add_coalesced(arrival_ns, item);
    return;
  }
  std::uint32_t b = recent_batch(arrival_ns);
  if (b == kNone) {
    if (airtime <= core::Time{}) {
      open_batch(arrival_ns, &item);  // the event carries the frame
      return;
    }
    // A colliding frame may be killed after it is queued, so it lives in the
    // batch where collide_at can reach it.
    b = open_batch(arrival_ns, nullptr);
  } else if (!is_filled(b)) {
    batches_[b].carried = true;  // opened with a frame in its event (others fill at once)
  }
  mark_filled(b);
  std::vector<Item>& items = batches_[b].items;
  const auto index = static_cast<std::uint32_t>(items.size());
  items.push_back(item);
  if (airtime > core::Time{}) {
    const std::int64_t start = std::max(item.sent_ns, arrival_ns - airtime.count_ns());
    collide_at(item.receiver, start, arrival_ns, b, index);
  }
}

void Medium::collide_at(NodeId receiver, std::int64_t start_ns, std::int64_t end_ns,
                        std::uint32_t batch, std::uint32_t item) {
  std::vector<Airborne>& air = airborne_[receiver];
  const std::int64_t now = sim_.now().count_ns();
  // Frames that ended by now cannot overlap a frame starting at or after now.
  std::erase_if(air, [now](const Airborne& a) { return a.end_ns <= now; });
  bool hit = false;
  auto kill = [this](std::uint32_t b, std::uint32_t i, std::int64_t arrival_ns) {
    Item& it = batches_[b].items[i];
    it.alive = false;
    ++counters_.collided;
    if (watched_) {
      report(LinkEvent{it.sent_ns, it.sender, it.receiver, LinkFate::kCollided, 0, 0, arrival_ns - it.sent_ns});
    }
  };
  for (Airborne& a : air) {
    if (a.start_ns < end_ns && start_ns < a.end_ns) {
      hit = true;
      if (a.batch != kNone) {
        kill(a.batch, a.item, a.end_ns);
        a.batch = kNone;
      }
    }
  }
  if (hit) {
    kill(batch, item, end_ns);
    air.push_back(Airborne{start_ns, end_ns, kNone, 0});
  } else {
    air.push_back(Airborne{start_ns, end_ns, batch, item});
  }
}

template <class Lost>
std::pair<std::size_t, std::size_t> Medium::reach(NodeId s, core::Time now, NodeId* out, std::uint8_t* cause,
                                                  Lost&& lost) const {
  const Pos p = pos_[s];
  std::size_t k = 0;
  if (channel_->geometric() && channel_->uses_layout() && max_radius_m_ > 0.0) {
    // One pass gathers both the receivers and the sender's neighbourhood
    // (bodies that can block a link of this broadcast: within reach^2 + the
    // largest radius^2), relative to the sender, for the geometric stages.
    // The box's cells are visited in the order for_near visits its own, so
    // the receivers come out in the same order. Scratch of this thread: room
    // for every node and one spare write.
    thread_local std::vector<double> rx, ry, bx, by, bd2, br2;
    thread_local std::vector<NodeId> bid;
    const std::size_t room = ports_.size() + 1;
    if (rx.size() < room) {
      for (auto* v : {&rx, &ry, &bx, &by, &bd2, &br2}) v->resize(room);
      bid.resize(room);
    }
    const double w = reach_m_ + max_radius_m_;
    const double body_sq = reach_sq_m2_ + max_radius_m_ * max_radius_m_;
    std::size_t m = 0;
    layout_.for_box(p.x - w, p.y - w, p.x + w, p.y + w, [&](NodeId r) {
      const double dx = pos_[r].x - p.x;
      const double dy = pos_[r].y - p.y;
      const double d2 = dx * dx + dy * dy;
      const double rad = radius_[r];
      out[k] = r;
      rx[k] = dx;
      ry[k] = dy;
      k += static_cast<std::size_t>((d2 < reach_sq_m2_) & (r != s));
      bx[m] = dx;
      by[m] = dy;
      bd2[m] = d2;
      br2[m] = rad * rad;
      bid[m] = r;
      m += static_cast<std::size_t>((d2 < body_sq) & (rad > 0.0) & (r != s));
    });
    const std::size_t offered = k;
    if (k > 0) {
      const Neighbourhood near{{bx.data(), m}, {by.data(), m}, {bd2.data(), m}, {br2.data(), m},
                               {bid.data(), m}, {rx.data(), k}, {ry.data(), k}};
      LinkInput cast{s, s, 0.0, now, &layout_};
      cast.near = &near;
      k = keep_unblocked(cast, out, k, cause, lost);
    }
    return {offered, k};
  }
  // Receivers are gathered without branches (whether a candidate is in
  // range is a coin flip to the branch predictor), then appended in bulk.
  grid_->for_near(p.x, p.y, [&](NodeId r) {
    const double dx = pos_[r].x - p.x;
    const double dy = pos_[r].y - p.y;
    out[k] = r;
    k += static_cast<std::size_t>((dx * dx + dy * dy < reach_sq_m2_) & (r != s));
  });
  const std::size_t offered = k;
  if (k > 0 && channel_->geometric()) k = keep_unblocked(LinkInput{s, s, 0.0, now, &layout_}, out, k, cause, lost);
  return {offered, k};
}

template <class Lost>
std::size_t Medium::keep_unblocked(const LinkInput& cast, NodeId* out, std::size_t k, std::uint8_t* cause,
                                   Lost&& lost) const {
  // The links the geometric stages drop are lost at the send, in the order
  // the per-link path meets them; the others stay, in order.
  channel_->block_links(cast, {out, k}, {cause, k});
  std::size_t kept = 0;
  for (std::size_t j = 0; j < k; ++j) {
    if (cause[j] == Stage::kKept) out[kept++] = out[j];
    else lost(out[j], cause[j]);
  }
  return kept;
}

void Medium::prepare(RadioPort& port) const {
  if (pool_ == nullptr || watched_ || !(channel_->deterministic() || channel_->geometric())) return;
  // Scratch of this thread: room for every node and one spare write.
  thread_local std::vector<NodeId> candidates;
  thread_local std::vector<std::uint8_t> cause;
  candidates.resize(ports_.size() + 1);
  cause.resize(ports_.size());
  port.prepared_lost_.clear();
  const auto [offered, kept] = reach(port.id(), sim_.now(), candidates.data(), cause.data(),
                                     [&port](NodeId, std::uint8_t c) { port.prepared_lost_.push_back(c); });
  port.prepared_offered_ = offered;
  port.prepared_to_.assign(candidates.data(), candidates.data() + kept);
  port.prepared_at_ns_ = sim_.now().count_ns();
  port.prepared_version_ = layout_.version();
}

// A send under a channel with per-link draws: each link in reach judged by
// the channel, its copy queued for delivery at its own latency. Returns the
// links offered. Inlined into transmit(): as a call of its own the per-link
// loop took about 1% more instructions (callgrind, set 9 on a bernoulli
// channel).
[[gnu::always_inline]] inline std::uint64_t Medium::send_each_link(NodeId s, Pos p, const Frame& frame,
                                                                 core::Time now) {
  const std::int64_t now_ns = now.count_ns();
  std::uint64_t offered = 0;
  const core::Time airtime = channel_->collide_airtime();
  std::uint32_t shared = kNone;
  grid_->for_near(p.x, p.y, [&](NodeId r) {
    if (r == s) return;
    const double dx = pos_[r].x - p.x;
    const double dy = pos_[r].y - p.y;
    const double d2 = dx * dx + dy * dy;
    if (!(d2 < reach_sq_m2_)) return;
    ++offered;
    Verdict v;
    v.bytes = frame;
    channel_->evaluate(LinkInput{s, r, d2, now, &layout_}, v);
    if (!v.delivered) {
      ++lost_by_stage_[v.cause];
      ++counters_.lost;
      if (watched_) report(LinkEvent{now_ns, s, r, LinkFate::kLost, 0, static_cast<std::uint32_t>(v.cause), -1});
      return;
    }
    // Uncorrupted copies share the broadcast's frame.
    std::uint32_t h;
    if (v.corrupted) {
      h = new_frame(v.bytes);
    } else {
      if (shared == kNone) shared = new_frame(frame);
      h = shared;
    }
    ++frame_refs_[h];
    Item it{h, true, static_cast<std::uint8_t>(v.corrupted ? kItemCorrupted : 0), r, s, now_ns};
    const std::int64_t arrival = arrival_after(now_ns, v.latency.count_ns());
    add_item(arrival, it, v.airtime > core::Time{} ? v.airtime : airtime);
    if (v.duplicated) {
      ++counters_.duplicated;
      it.flags |= kItemDuplicate;
      ++frame_refs_[h];
      add_item(arrival_after(arrival, v.duplicate_extra.count_ns()), it,
               v.airtime > core::Time{} ? v.airtime : airtime);
    }
  });
  return offered;
}

SendStatus Medium::transmit(RadioPort& port, const Frame& frame) {
  const core::Time now = sim_.now();
  if (coalesce_ && now.count_ns() % slot_.count_ns() != 0) [[unlikely]] {
    throw std::logic_error("Medium::transmit: coalesced deliveries need sends at slot boundaries, got one at " +
                           now.to_string());
  }
  const std::int64_t slot_index = now.whole_ticks(slot_);
  if (port.last_send_slot_ == slot_index) {
    ++counters_.refused_same_slot;
    return SendStatus::kRefusedSameSlot;
  }
  port.last_send_slot_ = slot_index;
  ++counters_.sent;
  const std::int64_t now_ns = now.count_ns();

  const NodeId s = port.id();
  const Pos p = pos_[s];
  std::uint64_t offered = 0;
  const std::uint64_t duplicated0 = counters_.duplicated;
  if (channel_->deterministic() || channel_->geometric()) {
    // Every link shorter than the reach delivers the frame unchanged after a
    // fixed latency (or, for a geometric channel, is dropped by a stage that
    // reads the layout and draws nothing): one batch, no verdicts.
    const std::int64_t arrival = arrival_after(now_ns, channel_->constant_latency().count_ns());
    NodeId* out = candidates_.data();
    std::size_t k = 0;
    if (port.prepared_at_ns_ == now_ns && port.prepared_version_ == layout_.version() && !watched_) {
      // Decided ahead (prepare): the same receivers and drops, counted here.
      port.prepared_at_ns_ = INT64_MIN;
      offered = port.prepared_offered_;
      for (const std::uint8_t cause : port.prepared_lost_) ++lost_by_stage_[cause];
      counters_.lost += port.prepared_lost_.size();
      out = port.prepared_to_.data();
      k = port.prepared_to_.size();
    } else {
      const auto [reached, kept] =
          reach(s, now, out, cause_.data(), [&](NodeId r, std::uint8_t cause) {
            ++lost_by_stage_[cause];
            ++counters_.lost;
            if (watched_) report(LinkEvent{now_ns, s, r, LinkFate::kLost, 0, cause, -1});
          });
      offered = reached;
      k = kept;
    }
    if (k > 0) {
      // 4 bytes per link, the frame once per broadcast: at tens of neighbours
      // the batch stays in cache.
      // (Every batch here was opened without a frame in its event: a
      // deterministic channel never queues one, so none is carried.)
      std::uint32_t b = recent_batch(arrival);
      if (b == kNone) b = open_batch(arrival, nullptr);
      mark_filled(b);
      Batch& batch = batches_[b];
      Cast& c = batch.casts.emplace_back();
      c.bytes = frame;
      c.sender = s;
      c.first = static_cast<std::uint32_t>(batch.receivers.size());
      c.count = static_cast<std::uint32_t>(k);
      c.sent_ns = now_ns;
      batch.receivers.insert(batch.receivers.end(), out, out + k);
    }
  } else {
    offered = send_each_link(s, p, frame, now);
  }
  counters_.offered += offered;
  counters_.out_of_range += (ports_.size() - 1) - offered;
  if (pcap_) pcap_->write(now_ns, s, static_cast<std::uint32_t>(offered), frame);
  if (observer_ != nullptr) observer_->on_send(now_ns, s, frame, offered + (counters_.duplicated - duplicated0));
  return SendStatus::kSent;
}

void Medium::deliver(std::uint32_t b) {
  Batch& batch = batches_[b];
  const core::Time arrived = sim_.now();
  const std::int64_t arrival_ns = arrived.count_ns();
  // Fills the inboxes of nodes lo..hi-1, broadcast by broadcast.
  const auto fill = [&](NodeId lo, NodeId hi) {
    for (const Cast& c : batch.casts) {
      const NodeId* r = batch.receivers.data() + c.first;
      for (std::uint32_t i = 0; i < c.count; ++i) {
        if (r[i] < lo || r[i] >= hi) continue;
        Received& in = ports_[r[i]]->inbox_.emplace_back();
        in.bytes = c.bytes;
        in.sender = c.sender;
        in.arrived = arrived;
      }
    }
  };
  if (pool_ != nullptr && !watched_ && batch.receivers.size() >= pool_min_links_) {
    // Each thread fills only its own nodes' inboxes, in broadcast order: the
    // inboxes come out as one thread fills them.
    pool_->run(static_cast<int>(ports_.size()),
               [&](int begin, int end) { fill(static_cast<NodeId>(begin), static_cast<NodeId>(end)); });
  } else {
    fill(0, static_cast<NodeId>(ports_.size()));
  }
  counters_.delivered += batch.receivers.size();
  if (watched_) {
    for (const Cast& c : batch.casts) {
      const NodeId* r = batch.receivers.data() + c.first;
      for (std::uint32_t i = 0; i < c.count; ++i) {
        report(LinkEvent{c.sent_ns, c.sender, r[i], LinkFate::kDelivered, 0, 0, arrival_ns - c.sent_ns});
      }
    }
  }
  for (const Item& it : batch.items) deliver_item(it, arrival_ns);
  release(b);
}

void Medium::deliver_first(std::uint32_t b, const Item& first) {
  const std::int64_t arrival_ns = sim_.now().count_ns();
  deliver_item(first, arrival_ns);
  if (is_filled(b)) {
    for (const Item& it : batches_[b].items) deliver_item(it, arrival_ns);
  }
  release(b);
}

std::uint32_t Medium::new_frame(const Frame& f) {
  std::uint32_t h;
  if (!free_frames_.empty()) {
    h = free_frames_.back();
    free_frames_.pop_back();
    frames_[h] = f;
  } else {
    h = static_cast<std::uint32_t>(frames_.size());
    frames_.push_back(f);
    frame_refs_.push_back(0);
  }
  return h;
}

void Medium::deliver_item(const Item& it, std::int64_t arrival_ns) {
  if (!it.alive) {  // collided
    release_frame(it.frame);
    return;
  }
  Received& in = ports_[it.receiver]->inbox_.emplace_back();
  in.bytes = frames_[it.frame];
  release_frame(it.frame);
  in.corrupted = (it.flags & kItemCorrupted) != 0;
  in.sender = it.sender;
  in.arrived = core::Time::ns(arrival_ns);
  ++counters_.delivered;
  if ((it.flags & kItemCorrupted) != 0) ++counters_.corrupted;
  if (watched_) {
    static_assert(kItemCorrupted == kLinkCorrupted && kItemDuplicate == kLinkDuplicate);
    report(LinkEvent{it.sent_ns, it.sender, it.receiver, LinkFate::kDelivered,
                     static_cast<std::uint8_t>(it.flags & 3), 0, arrival_ns - it.sent_ns});
  }
}

void Medium::release(std::uint32_t b) {
  if (is_filled(b)) {
    Batch& batch = batches_[b];
    batch.casts.clear();
    batch.receivers.clear();
    batch.items.clear();
    batch.carried = false;
    filled_[b / 64] &= ~(std::uint64_t{1} << (b % 64));
  }
  std::erase_if(recent_batches_, [b](const auto& e) { return e.second == b; });
  free_batches_.push_back(b);
}

void Medium::report(const LinkEvent& e) {
  if (trace_) {
    static constexpr std::string_view kCause[] = {"", "corrupt", "duplicate", "corrupt+duplicate"};
    switch (e.fate) {
      case LinkFate::kDelivered:
        trace_->row(e.sent_ns, e.sender, e.receiver, "delivered", kCause[e.flags & 3], e.latency_ns);
        break;
      case LinkFate::kLost:
        trace_->row(e.sent_ns, e.sender, e.receiver, "lost", channel_->stage(e.stage).name(), -1);
        break;
      case LinkFate::kCollided:
        trace_->row(e.sent_ns, e.sender, e.receiver, "collided", "collide", e.latency_ns);
        break;
    }
  }
  if (observer_ != nullptr) observer_->on_link(e);
}

}  // namespace waggle::net
