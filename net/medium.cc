#include "net/medium.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "net/trace.h"

namespace waggle::net {

SendStatus RadioPort::send(const Frame& frame) { return medium_->transmit(*this, frame); }

std::uint64_t MediumCounters::lost_by(std::string_view stage_name) const {
  std::uint64_t n = 0;
  for (const auto& [label, count] : lost_by_stage) {
    const std::string_view l(label);
    if (l == stage_name ||
        (l.size() > stage_name.size() && l.substr(0, stage_name.size()) == stage_name &&
         l[stage_name.size()] == '#')) {
      n += count;
    }
  }
  return n;
}

namespace {
constexpr std::uint8_t kItemCorrupted = 1;
constexpr std::uint8_t kItemDuplicate = 2;
constexpr std::uint32_t kNone = UINT32_MAX;
// Pending batches a new frame may join (a few: equal arrival times come in runs).
constexpr std::size_t kRecentBatches = 4;
// Spatial hash cells are reach / kGridSpan wide (measured: 2 or 3, with 25 or
// 49 smaller cells a query, were no faster than 1 at the paper density).
constexpr int kGridSpan = 1;
// Positions beyond this (m) are refused: they would overflow cell coordinates.
constexpr double kMaxCoordinate_m = 1e9;
// The dense grid never grows beyond this many cells.
constexpr std::int64_t kMaxCells = std::int64_t{1} << 24;

// t + latency, saturating at Time::max(): a frame due after the end of
// simulated time arrives at its last nanosecond. REQUIRES: latency >= 0.
inline std::int64_t arrival_after(std::int64_t t_ns, std::int64_t latency_ns) {
  std::int64_t at = 0;
  if (__builtin_add_overflow(t_ns, latency_ns, &at)) [[unlikely]]
    at = core::Time::max().count_ns();
  return at;
}
}  // namespace

// ---------------------------------------------------------------------------
// Spatial hash: a dense grid of square cells of side >= the reach, each cell an
// intrusive doubly linked list of nodes, so a move is O(1) and never allocates.
// The grid grows (rebuilt in O(N + cells)) when a node leaves its bounds. A
// broadcast scans the 3 x 3 cells around the sender.

class Medium::Grid {
 public:
  // Cells of side reach / span; a query scans (2 span + 1)^2 cells.
  Grid(double reach_m, int span)
      : inv_cell_(std::isfinite(reach_m) && reach_m > 0.0 ? span / reach_m : 0.0), span_(span) {}

  void add(NodeId id, double x, double y) {
    next_.push_back(kNone);
    prev_.push_back(kNone);
    cell_.push_back(kNone);
    cx_.push_back(0);
    cy_.push_back(0);
    place(id, x, y);
  }

  void move(NodeId id, double x, double y) {
    const std::int64_t cx = coord(x);
    const std::int64_t cy = coord(y);
    if (cx == cx_[id] && cy == cy_[id] && cell_[id] != kNone) return;
    unlink(id);
    place(id, x, y);
  }

  // Calls f(id) for every node in the cells the box [x0, x1] x [y0, y1]
  // touches (clamped to the grid: nodes all lie inside it), rows of cells in
  // increasing y, cells in increasing x.
  template <class F>
  void for_box(double x0, double y0, double x1, double y1, F&& f) const {
    const std::int64_t gx0 = std::max<std::int64_t>(coord(x0) - ox_, 0);
    const std::int64_t gx1 = std::min<std::int64_t>(coord(x1) - ox_, w_ - 1);
    const std::int64_t gy0 = std::max<std::int64_t>(coord(y0) - oy_, 0);
    const std::int64_t gy1 = std::min<std::int64_t>(coord(y1) - oy_, h_ - 1);
    for (std::int64_t gy = gy0; gy <= gy1; ++gy) {
      for (std::int64_t gx = gx0; gx <= gx1; ++gx) {
        for (std::uint32_t n = head_[static_cast<std::size_t>(gy * w_ + gx)]; n != kNone;
             n = next_[n])
          f(n);
      }
    }
  }

  // Calls f(id) for every node in the 3 x 3 cells around (x, y).
  template <class F>
  void for_near(double x, double y, F&& f) const {
    const std::int64_t cx = coord(x) - ox_;
    const std::int64_t cy = coord(y) - oy_;
    const std::int64_t x0 = std::max<std::int64_t>(cx - span_, 0);
    const std::int64_t x1 = std::min<std::int64_t>(cx + span_, w_ - 1);
    const std::int64_t y0 = std::max<std::int64_t>(cy - span_, 0);
    const std::int64_t y1 = std::min<std::int64_t>(cy + span_, h_ - 1);
    for (std::int64_t gy = y0; gy <= y1; ++gy) {
      for (std::int64_t gx = x0; gx <= x1; ++gx) {
        for (std::uint32_t n = head_[static_cast<std::size_t>(gy * w_ + gx)]; n != kNone;
             n = next_[n])
          f(n);
      }
    }
  }

 private:
  std::int64_t coord(double v) const {
    return static_cast<std::int64_t>(std::floor(v * inv_cell_));
  }

  void unlink(NodeId id) {
    const std::uint32_t c = cell_[id];
    if (prev_[id] != kNone) {
      next_[prev_[id]] = next_[id];
    } else {
      head_[c] = next_[id];
    }
    if (next_[id] != kNone) prev_[next_[id]] = prev_[id];
    next_[id] = prev_[id] = cell_[id] = kNone;
  }

  void link(NodeId id) {
    const auto c = static_cast<std::uint32_t>((cy_[id] - oy_) * w_ + (cx_[id] - ox_));
    cell_[id] = c;
    prev_[id] = kNone;
    next_[id] = head_[c];
    if (head_[c] != kNone) prev_[head_[c]] = id;
    head_[c] = id;
  }

  void place(NodeId id, double x, double y) {
    cx_[id] = coord(x);
    cy_[id] = coord(y);
    if (w_ == 0 || cx_[id] < ox_ || cx_[id] >= ox_ + w_ || cy_[id] < oy_ || cy_[id] >= oy_ + h_) {
      regrow(cx_[id], cy_[id]);
    }
    link(id);
  }

  // Grows the bounds to include cell (cx, cy) with a margin, and relinks
  // every placed node (in id order, so the result does not depend on history).
  void regrow(std::int64_t cx, std::int64_t cy) {
    std::int64_t x0 = cx, x1 = cx, y0 = cy, y1 = cy;
    if (w_ > 0) {
      x0 = std::min(x0, ox_);
      x1 = std::max(x1, ox_ + w_ - 1);
      y0 = std::min(y0, oy_);
      y1 = std::max(y1, oy_ + h_ - 1);
    }
    const std::int64_t mx = std::max<std::int64_t>(4, (x1 - x0 + 1) / 2);
    const std::int64_t my = std::max<std::int64_t>(4, (y1 - y0 + 1) / 2);
    x0 -= mx;
    x1 += mx;
    y0 -= my;
    y1 += my;
    const std::int64_t w = x1 - x0 + 1;
    const std::int64_t h = y1 - y0 + 1;
    if (w > kMaxCells / h) {
      throw std::invalid_argument(
          "node positions span too large an area for the medium's spatial hash (" +
          std::to_string(w) + " x " + std::to_string(h) + " cells)");
    }
    ox_ = x0;
    oy_ = y0;
    w_ = w;
    h_ = h;
    head_.assign(static_cast<std::size_t>(w * h), kNone);
    // The node being placed is unlinked (cell kNone); place() links it.
    for (std::uint32_t id = 0; id < next_.size(); ++id) {
      if (cell_[id] != kNone) link(id);
    }
  }

  double inv_cell_;
  int span_;
  std::int64_t ox_ = 0, oy_ = 0, w_ = 0, h_ = 0;
  std::vector<std::uint32_t> head_;
  std::vector<std::uint32_t> next_, prev_, cell_;
  std::vector<std::int64_t> cx_, cy_;
};

// ---------------------------------------------------------------------------

Medium::Medium(core::Simulator& sim, std::unique_ptr<Channel> channel, std::uint64_t run_seed,
               core::Time slot)
    : sim_(sim), channel_(std::move(channel)), slot_(slot) {
  if (channel_ == nullptr) throw std::invalid_argument("Medium: null channel");
  if (slot_ <= core::Time{})
    throw std::invalid_argument("Medium: slot must be > 0, got " + slot_.to_string());
  channel_->reset(run_seed);
  reach_m_ = channel_->reach_m();
  reach_sq_m2_ = reach_m_ * reach_m_;
  grid_ = std::make_unique<Grid>(reach_m_, kGridSpan);
  lost_by_stage_.assign(channel_->stage_count(), 0);
  for (std::size_t i = 0; i < channel_->stage_count(); ++i) {
    const std::string name(channel_->stage(i).name());
    int k = 1;
    for (std::size_t j = 0; j < i; ++j) k += channel_->stage(j).name() == name;
    counters_.lost_by_stage.emplace_back(k == 1 ? name : name + "#" + std::to_string(k), 0);
  }
}

Medium::~Medium() = default;

RadioPort& Medium::add_node() {
  const auto id = static_cast<NodeId>(ports_.size());
  RadioPort& p = port_store_.emplace_back(*this, id);
  ports_.push_back(&p);
  pos_.push_back(Pos{});
  radius_.push_back(0.0);
  ++layout_version_;
  airborne_.emplace_back();
  candidates_.resize(ports_.size() + 1);  // room for every node, and one spare write
  grid_->add(id, 0.0, 0.0);
  return p;
}

void Medium::set_position(NodeId id, double x_m, double y_m) {
  if (id >= ports_.size()) {
    throw std::invalid_argument("Medium::set_position: unknown node " + std::to_string(id));
  }
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || std::fabs(x_m) > kMaxCoordinate_m ||
      std::fabs(y_m) > kMaxCoordinate_m) {
    throw std::invalid_argument("Medium::set_position: node " + std::to_string(id) +
                                " has a non-finite or absurd position");
  }
  pos_[id] = Pos{x_m, y_m};
  ++layout_version_;
  grid_->move(id, x_m, y_m);
}

void Medium::set_body_radius(NodeId id, double radius_m) {
  if (id >= ports_.size()) {
    throw std::invalid_argument("Medium::set_body_radius: unknown node " + std::to_string(id));
  }
  if (!(radius_m >= 0.0) || !(radius_m <= kMaxCoordinate_m)) {
    throw std::invalid_argument("Medium::set_body_radius: node " + std::to_string(id) +
                                ": radius must be in [0, 1e9] m, got " + std::to_string(radius_m));
  }
  radius_[id] = radius_m;
  ++layout_version_;
  max_radius_m_ = std::max(max_radius_m_, radius_m);
}

Body Medium::Layout::body(NodeId id) const {
  return Body{id, m_.pos_[id].x, m_.pos_[id].y, m_.radius_[id]};
}

void Medium::Layout::bodies_in_box(double x0_m, double y0_m, double x1_m, double y1_m,
                                   std::vector<Body>& out) const {
  out.clear();
  // Bounds beyond every position (infinite ones too) clamp to the grid.
  constexpr double kFar = 4 * kMaxCoordinate_m;
  x0_m = std::max(x0_m, -kFar);
  y0_m = std::max(y0_m, -kFar);
  x1_m = std::min(x1_m, kFar);
  y1_m = std::min(y1_m, kFar);
  // The cells are the reach wide, most of their nodes outside a short link's
  // box: only those inside are returned.
  m_.grid_->for_box(x0_m, y0_m, x1_m, y1_m, [&](NodeId n) {
    const double r = m_.radius_[n];
    const Pos p = m_.pos_[n];
    if (r > 0.0 && p.x >= x0_m && p.x <= x1_m && p.y >= y0_m && p.y <= y1_m)
      out.push_back(Body{n, p.x, p.y, r});
  });
}

const MediumCounters& Medium::counters() const {
  for (std::size_t i = 0; i < lost_by_stage_.size(); ++i)
    counters_.lost_by_stage[i].second = lost_by_stage_[i];
  counters_.in_flight = frames_in_flight();
  return counters_;
}

// Counted from the pending batches themselves, not as the difference of the
// other counters, so the identity in medium.h checks them. A pending batch is
// one not on the free list. One without the filled bit holds just the frame
// its event carries; a filled one holds its casts' receivers and its live
// items, plus the carried frame if it was opened with one.
std::uint64_t Medium::frames_in_flight() const {
  const std::uint64_t pending = batches_.size() - free_batches_.size();
  std::uint64_t filled = 0;
  std::uint64_t frames = 0;
  for (std::size_t w = 0; w < filled_.size(); ++w) {
    for (std::uint64_t bits = filled_[w]; bits != 0; bits &= bits - 1) {
      const Batch& batch = batches_[w * 64 + static_cast<std::size_t>(std::countr_zero(bits))];
      ++filled;
      frames += batch.carried ? 1 : 0;
      for (const Cast& c : batch.casts) frames += c.count;
      for (const Item& it : batch.items) frames += it.alive ? 1 : 0;
    }
  }
  return frames + (pending - filled);
}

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
    if (filled_.size() * 64 < batches_.size()) filled_.push_back(0);
  }
  if (recent_batches_.size() == kRecentBatches) recent_batches_.erase(recent_batches_.begin());
  recent_batches_.emplace_back(arrival_ns, b);
  if (first != nullptr) {
    sim_.schedule_at(core::Time::ns(arrival_ns), core::EventClass::kDelivery,
                     [this, b, it = *first] { deliver_first(b, it); });
  } else {
    sim_.schedule_at(core::Time::ns(arrival_ns), core::EventClass::kDelivery,
                     [this, b] { deliver(b); });
  }
  return b;
}

void Medium::add_item(std::int64_t arrival_ns, const Item& item, core::Time airtime) {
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
    if (trace_)
      trace_row(it.sent_ns, it.sender, it.receiver, "collided", "collide", arrival_ns - it.sent_ns);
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

SendStatus Medium::transmit(RadioPort& port, const Frame& frame) {
  const core::Time now = sim_.now();
  const std::int64_t slot_index = now.whole_ticks(slot_);
  if (port.last_send_slot_ == slot_index) {
    ++counters_.refused_same_slot;
    return SendStatus::kRefusedSameSlot;
  }
  port.last_send_slot_ = slot_index;
  ++counters_.sent;
  const std::int64_t now_ns = now.count_ns();
  if (pcap_) pcap_->write(now_ns, frame);

  const NodeId s = port.id();
  const Pos p = pos_[s];
  std::uint64_t offered = 0;
  if (channel_->deterministic()) {
    // Every link shorter than the reach delivers the frame unchanged after a
    // fixed latency: one batch, no channel calls.
    const std::int64_t arrival = arrival_after(now_ns, channel_->constant_latency().count_ns());
    // Receivers are gathered without branches (whether a candidate is in
    // range is a coin flip to the branch predictor), then appended in bulk.
    NodeId* out = candidates_.data();
    std::size_t k = 0;
    grid_->for_near(p.x, p.y, [&](NodeId r) {
      const double dx = pos_[r].x - p.x;
      const double dy = pos_[r].y - p.y;
      out[k] = r;
      k += static_cast<std::size_t>((dx * dx + dy * dy < reach_sq_m2_) & (r != s));
    });
    offered = k;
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
        if (trace_) trace_row(now_ns, s, r, "lost", channel_->stage(v.cause).name(), -1);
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
  }
  counters_.offered += offered;
  counters_.out_of_range += (ports_.size() - 1) - offered;
  return SendStatus::kSent;
}

void Medium::deliver(std::uint32_t b) {
  Batch& batch = batches_[b];
  const core::Time arrived = sim_.now();
  const std::int64_t arrival_ns = arrived.count_ns();
  for (const Cast& c : batch.casts) {
    const NodeId* r = batch.receivers.data() + c.first;
    for (std::uint32_t i = 0; i < c.count; ++i) {
      Received& in = ports_[r[i]]->inbox_.emplace_back();
      in.bytes = c.bytes;
      in.arrived = arrived;
    }
    counters_.delivered += c.count;
    if (trace_) {
      for (std::uint32_t i = 0; i < c.count; ++i) {
        trace_row(c.sent_ns, c.sender, r[i], "delivered", "", arrival_ns - c.sent_ns);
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
  in.arrived = core::Time::ns(arrival_ns);
  ++counters_.delivered;
  if ((it.flags & kItemCorrupted) != 0) ++counters_.corrupted;
  if (trace_) {
    static constexpr std::string_view kCause[] = {"", "corrupt", "duplicate", "corrupt+duplicate"};
    trace_row(it.sent_ns, it.sender, it.receiver, "delivered", kCause[it.flags & 3],
              arrival_ns - it.sent_ns);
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

void Medium::trace_row(std::int64_t sent_ns, NodeId sender, NodeId receiver,
                       std::string_view verdict, std::string_view cause, std::int64_t latency_ns) {
  trace_->row(sent_ns, sender, receiver, verdict, cause, latency_ns);
}

void Medium::open_pcap(const std::string& path) {
  pcap_.reset();
  pcap_ = std::make_unique<PcapWriter>(path);
}

void Medium::open_trace(const std::string& path) {
  trace_.reset();
  trace_ = std::make_unique<TraceWriter>(path);
}

void Medium::close_traces() {
  if (pcap_) pcap_->commit();
  if (trace_) trace_->commit();
}

}  // namespace waggle::net
