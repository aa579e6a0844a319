#include "net/medium.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "net/medium_internal.h"
#include "net/trace.h"

namespace waggle::net {

SendStatus RadioPort::send(const Frame& frame) { return medium_->transmit(*this, frame); }
void RadioPort::prepare_send() { medium_->prepare(*this); }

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
  cause_.resize(ports_.size());
  grid_->add(id, 0.0, 0.0);
  return p;
}

void Medium::set_on_air(NodeId id, bool on) {
  if (id >= ports_.size()) {
    throw std::invalid_argument("Medium::set_on_air: unknown node " + std::to_string(id));
  }
  grid_->set_hidden(id, !on, pos_[id].x, pos_[id].y);
  ++layout_version_;
}

bool Medium::on_air(NodeId id) const { return !grid_->hidden(id); }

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
  // The cells are the reach wide, most of their nodes outside a short link's
  // box: only those inside are returned.
  for_box(x0_m, y0_m, x1_m, y1_m, [&](NodeId n) {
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
  for (const Window& w : windows_) frames += w.items.size();  // free ones are empty
  return frames + (pending - filled);
}

void Medium::for_each_in_flight(const std::function<void(const LinkEvent&)>& f) const {
  std::vector<bool> free(batches_.size(), false);
  for (std::uint32_t b : free_batches_) free[b] = true;
  const auto item_event = [&](const Item& it) {
    f(LinkEvent{it.sent_ns, it.sender, it.receiver, LinkFate::kDelivered, static_cast<std::uint8_t>(it.flags & 3), 0,
                -1});
  };
  // As frames_in_flight counts them: an unfilled pending batch holds the
  // frame its event carries; a filled one its casts, its live items and
  // the carried frame if it was opened with one.
  for (std::size_t b = 0; b < batches_.size(); ++b) {
    if (free[b]) continue;
    const bool filled = is_filled(static_cast<std::uint32_t>(b));
    const Batch& batch = batches_[b];
    if (!filled || batch.carried) item_event(carried_item_[b]);
    if (!filled) continue;
    for (const Cast& c : batch.casts) {
      for (std::uint32_t i = 0; i < c.count; ++i) {
        f(LinkEvent{c.sent_ns, c.sender, batch.receivers[c.first + i], LinkFate::kDelivered, 0, 0, -1});
      }
    }
    for (const Item& it : batch.items) {
      if (it.alive) item_event(it);
    }
  }
  for (const Window& w : windows_) {
    for (const Timed& t : w.items) item_event(t.item);
  }
}

void Medium::coalesce_deliveries(bool on) {
  if (counters_.sent != 0 || counters_.refused_same_slot != 0) {
    throw std::logic_error("Medium::coalesce_deliveries: call it before the first send");
  }
  coalesce_ = on && !(channel_->collide_airtime() > core::Time{});
}

void Medium::open_pcap(const std::string& path) {
  pcap_.reset();
  pcap_ = std::make_unique<PcapWriter>(path);
}

void Medium::open_trace(const std::string& path) {
  trace_.reset();
  trace_ = std::make_unique<TraceWriter>(path);
  watched_ = true;
}

void Medium::close_traces() {
  if (pcap_) pcap_->commit();
  if (trace_) trace_->commit();
}

}  // namespace waggle::net
