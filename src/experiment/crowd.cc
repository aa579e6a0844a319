#include "experiment/crowd.h"

#include <algorithm>
#include <limits>

namespace waggle::experiment {
namespace {

using robots::ForagerState;

bool moving(ForagerState s) {
  // In the nest a robot steers to the nest's centre and may stand on it:
  // standing still there is arrival, not a jam, so kInNest does not count.
  return s == ForagerState::kExplore || s == ForagerState::kToBlock || s == ForagerState::kToNest;
}

double ratio(std::uint64_t a, std::uint64_t b) {
  return b == 0 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(a) / static_cast<double>(b);
}

}  // namespace

CrowdProbe::CrowdProbe(double radius_m, const world::GridGeometry& grid) : radius_m_(radius_m), grid_(&grid) {}

int CrowdProbe::others_within(const world::Swarm& swarm, int id, double x, double y) const {
  int n = 0;
  const double r2 = radius_m_ * radius_m_;
  swarm.for_each_near(x, y, radius_m_, id, [&](int j) {
    const double dx = swarm.x(j) - x, dy = swarm.y(j) - y;
    if (dx * dx + dy * dy <= r2) ++n;
  });
  return n;
}

void CrowdProbe::on_tick(const std::vector<robots::Forager>& foragers, const world::Swarm& swarm) {
  const std::size_t n = foragers.size();
  if (first_) {
    px_.assign(n, 0.0);
    py_.assign(n, 0.0);
    pstate_.assign(n, ForagerState::kExplore);
    pcarry_.assign(n, 0);
    carry_.assign(n, Carry{});
  }
  const double r2 = radius_m_ * radius_m_;
  targets_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const robots::Forager& f = foragers[i];
    const int id = static_cast<int>(i);
    const double x = swarm.x(id), y = swarm.y(id);
    const ForagerState s = f.state();
    if (!first_) {
      if (moving(pstate_[i]) && s == pstate_[i]) {
        ++cur_.moving;
        if (x == px_[i] && y == py_[i]) ++cur_.blocked;
        if (f.avoided()) ++cur_.avoiding;
      }
      if (pcarry_[i] == 0 && f.carrying() != 0) {  // picked a block up this tick
        ++cur_.pickups;
        if (others_within(swarm, id, x, y) >= kCrowdOthers) ++cur_.crowded_pickups;
        carry_[i] = Carry{true, x, y, 0};
      } else if (carry_[i].tracking) {
        Carry& c = carry_[i];
        if (s == ForagerState::kToNest) ++c.ticks;
        const double dx = x - c.x, dy = y - c.y;
        if (dx * dx + dy * dy > r2 || f.carrying() == 0) {
          ++cur_.escapes;
          cur_.escape_ticks += c.ticks;
          c.tracking = false;
        }
      }
    }
    if (s == ForagerState::kToBlock && f.target_cell() >= 0) targets_.push_back(f.target_cell());
    px_[i] = x;
    py_[i] = y;
    pstate_[i] = s;
    pcarry_[i] = f.carrying();
  }
  first_ = false;
  if (targets_.empty()) return;
  std::sort(targets_.begin(), targets_.end());
  int best = targets_.front(), best_count = 0;
  for (std::size_t a = 0; a < targets_.size();) {
    std::size_t b = a;
    while (b < targets_.size() && targets_[b] == targets_[a]) ++b;
    if (static_cast<int>(b - a) > best_count) {  // strictly more: ties keep the lowest index
      best = targets_[a];
      best_count = static_cast<int>(b - a);
    }
    a = b;
  }
  const world::CellXY c = grid_->cell_of_index(best);
  const double cx = grid_->center_x_m(c.x), cy = grid_->center_y_m(c.y);
  ++cur_.target_ticks;
  cur_.targeting_sum += static_cast<std::uint64_t>(best_count);
  cur_.crowd_sum += static_cast<std::uint64_t>(others_within(swarm, -1, cx, cy));
}

void CrowdProbe::on_sample(std::int64_t end_tick, const net::MediumCounters* medium) {
  cur_.tick = end_tick;
  const std::uint64_t sent = medium ? medium->sent : 0, delivered = medium ? medium->delivered : 0,
                      offered = medium ? medium->offered : 0;
  cur_.broadcasts = sent - prev_sent_;
  cur_.delivered = delivered - prev_delivered_;
  cur_.offered = offered - prev_offered_;
  prev_sent_ = sent;
  prev_delivered_ = delivered;
  prev_offered_ = offered;
  rows_.push_back(cur_);
  cur_ = CrowdRow{};
}

CrowdRow& CrowdRow::operator+=(const CrowdRow& o) {
  tick = std::max(tick, o.tick);
  target_ticks += o.target_ticks;
  crowd_sum += o.crowd_sum;
  targeting_sum += o.targeting_sum;
  moving += o.moving;
  blocked += o.blocked;
  avoiding += o.avoiding;
  pickups += o.pickups;
  crowded_pickups += o.crowded_pickups;
  escapes += o.escapes;
  escape_ticks += o.escape_ticks;
  broadcasts += o.broadcasts;
  delivered += o.delivered;
  offered += o.offered;
  return *this;
}

CrowdMeasures crowd_measures(const CrowdRow& r) {
  return CrowdMeasures{ratio(r.crowd_sum, r.target_ticks), ratio(r.targeting_sum, r.target_ticks),
                       ratio(r.blocked, r.moving),         ratio(r.avoiding, r.moving),
                       ratio(r.crowded_pickups, r.pickups),
                       ratio(r.escape_ticks, r.escapes),   ratio(r.delivered, r.broadcasts),
                       ratio(r.offered, r.broadcasts)};
}

const CrowdMeasureInfo kCrowdMeasureTable[kCrowdMeasures] = {
    {"target_crowd", "robots within r of the most-targeted cell", 2, true, &CrowdMeasures::target_crowd},
    {"target_robots", "robots heading for it", 2, false, &CrowdMeasures::target_robots},
    {"blocked_share", "blocked share of moving ticks", 3, false, &CrowdMeasures::blocked_share},
    {"avoiding_share", "avoiding share of moving ticks", 3, true, &CrowdMeasures::avoiding_share},
    {"crowded_pickup_share", "pickups in a crowd", 3, false, &CrowdMeasures::crowded_pickup_share},
    {"escape_ticks", "ticks a loaded robot takes to leave r", 1, true, &CrowdMeasures::escape_ticks},
    {"delivered_per_packet", "frames delivered per broadcast", 2, true, &CrowdMeasures::delivered_per_packet},
    {"offered_per_packet", "receivers in range per broadcast", 2, false, &CrowdMeasures::offered_per_packet},
};

}  // namespace waggle::experiment
