#include "robots/forager.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Core>

#include "core/fmath.h"
#include "world/footbot_proximity.h"

namespace waggle::robots {

namespace {
// sin(15 deg): under it the slide's remainder counts as head-on.
constexpr double kSlideHeadOn = 0.25881904510252074;
// 15 degrees: a heading error above it is turned on the spot (FORDYCA's drive).
constexpr double kSpinAboveRad = 15.0 * std::numbers::pi / 180.0;
// FORDYCA's motion (robots.footbot_avoidance = fordyca; its forces from the
// paper's template, its cm/s as m/s / 100): avoidance 8 away from the nearest
// threat, wander 9, the goal's arrival and phototaxis forces 8 (arrival
// slowing within 0.2 m to no less than 1 cm/s), exploring at 70% of the
// wander force. To a block (vector_fsm): a robot that stops seeing a threat
// drives straight at 70% of the top speed until its 10th tick; one that
// meets a threat within 300 ticks of the last turns for a new direction (at
// most 10 ticks, within 0.25 rad); within the slowing radius it ignores
// threats. A robot counts as still below 0.1 cm/s.
constexpr int kRecoveryTicks = 10;
constexpr double kRecoverySpeedShare = 0.7;
constexpr std::int64_t kFrequentCollisionTicks = 300;
constexpr double kSlowingRadiusM = 0.2;
constexpr double kSlowingSpeedMinMps = 0.01;
constexpr double kAvoidanceForce = 0.08;
constexpr double kWanderForce = 0.09;
constexpr double kGoalForce = 0.08;
constexpr double kExploreShare = 0.7;
constexpr double kStillMps = 0.001;
constexpr double kNewDirectionTolRad = 0.25;
constexpr int kNewDirectionMaxTicks = 10;
constexpr double kWanderStepRad = 5.0 * std::numbers::pi / 180.0;

// An angle in (-pi, pi].
double wrap(double a) {
  while (a > std::numbers::pi) a -= 2.0 * std::numbers::pi;
  while (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

// FORDYCA's avoidance force, in the robot's frame: away from the threat.
Eigen::Vector2d avoidance_of(const world::ProximityThreat& t) {
  return {-kAvoidanceForce * std::cos(t.bearing_rad), -kAvoidanceForce * std::sin(t.bearing_rad)};
}
}  // namespace

int manipulation_penalty(PenaltyKind kind, int constant_ticks, std::int64_t tick) {
  switch (kind) {
    case PenaltyKind::kNone: return 0;
    case PenaltyKind::kConstant: return constant_ticks < 1 ? 1 : constant_ticks;
    case PenaltyKind::kSine: {
      // Portable math reduces the argument by the 100-tick period in integers
      // first, so it stays small and exact however long the run; libm keeps
      // the argument its committed results were made with.
      const std::int64_t t = core::fm::is_portable() ? tick % 100 : tick;
      const double v = std::floor(50.0 * core::fm::sin(2.0 * std::numbers::pi * 0.01 * static_cast<double>(t)) + 50.0);
      return v < 1.0 ? 1 : static_cast<int>(v);
    }
  }
  return 0;
}

core::ParamCheck ForagerSettings::validate() const {
  if (auto e = core::check_positive("max_speed", max_speed_mps)) return e;
  if (auto e = core::check_at_most("max_speed", max_speed_mps, kMaxSpeedMps, " m/s")) return e;
  if (auto e = core::check_positive("explore_speed", explore_speed_mps)) return e;
  if (explore_speed_mps > max_speed_mps) return core::param_error("explore_speed", "must not exceed max_speed");
  if (auto e = core::check_non_negative("heading_noise", heading_noise_deg)) return e;
  if (auto e = core::check_at_most("heading_noise", heading_noise_deg, kMaxHeadingNoiseDeg, " degrees")) return e;
  if (auto e = core::check_non_negative("sense", sense_m)) return e;
  if (auto e = core::check_at_most("sense", sense_m, kMaxSenseM, " m")) return e;
  if (los_cells < 1 || los_cells % 2 == 0 || los_cells > kMaxLosCells) {
    return core::param_error("los_cells", "must be an odd number in 1.." + core::param_text(kMaxLosCells) + ", got " +
                                              core::param_text(los_cells));
  }
  if (penalty_constant_ticks < 0) return core::param_error("penalty", "constant penalty must be >= 0 ticks");
  if (nest_drop_ticks < 0 || nest_drop_ticks > kMaxNestDropTicks) {
    return core::param_error("nest_drop_ticks", "must be in 0.." + core::param_text(kMaxNestDropTicks) + ", got " +
                                                    core::param_text(nest_drop_ticks));
  }
  if (auto e = core::check_non_negative("claim_width", claim_width_m)) return e;
  if (auto e = core::check_at_most("claim_width", claim_width_m, kMaxClaimWidthM, " m")) return e;
  if (auto e = core::check_positive("arrival_tolerance", arrival_tolerance_m)) return e;
  if (auto e = core::check_at_most("arrival_tolerance", arrival_tolerance_m, kMaxArrivalToleranceM, " m")) return e;
  return std::nullopt;
}

TripCounters& TripCounters::operator+=(const TripCounters& o) {
  for (const auto& f : kTripCounterFields) f.of(*this) += f.of(o);
  return *this;
}

core::ParamCheck MemorySettings::validate() const {
  if (auto e = core::check_probability("rho", rho)) return e;
  if (!(forget_below >= 0.0 && forget_below < 1.0)) return core::param_error("forget_below", "must be in [0, 1)");
  return std::nullopt;
}

Forager::Forager(int id, const ForagerParams& params, const ForagerContext& ctx, std::uint64_t run_seed,
                 net::RadioPort* port)
    : id_(id),
      params_(params),
      heading_noise_rad_(params.heading_noise_deg * std::numbers::pi / 180.0),
      ctx_(ctx),
      port_(params.controller->talks() ? port : nullptr),
      motion_rng_(run_seed, "robot.motion", static_cast<std::uint64_t>(id)),
      comm_rng_(run_seed, "robot.comm", static_cast<std::uint64_t>(id)),
      slide_side_((id & 1) != 0 ? -1 : 1) {
  if (params.controller->remembers()) {
    belief_ = std::make_unique<BeliefGrid>(ctx.arena->grid(), *ctx.decay, params.memory.empty_tau);
  }
}

void Forager::tick(std::int64_t tick) {
  sense_and_decide();
  apply(tick);
}

void Forager::sense_and_decide() {
  avoided_ = false;
  perceive();
  decide();
  // The send's receivers, decided here where a two-phase update runs in
  // parallel (the medium does it only then; positions hold until the send).
  if (pending_) port_->prepare_send();
  // act() asks this first; nothing before it changes this robot's belief, so
  // the answer is read here, where a two-phase update runs in parallel (the
  // belief cell is a cache miss in a large swarm).
  valid_for_ = target_;
  valid_ = target_valid();
}

void Forager::apply(std::int64_t tick) {
  transmit();
  act(tick);
}

void Forager::communicate() {
  decide();
  transmit();
}

void Forager::perceive() {
  const world::Arena& arena = *ctx_.arena;
  const world::GridGeometry& g = arena.grid();
  const double x = ctx_.swarm->x(id_), y = ctx_.swarm->y(id_);
  const world::CellXY me = g.cell_of(x, y);
  const int half = params_.los_cells / 2;
  const int x0 = std::max(0, me.x - half), x1 = std::min(g.width() - 1, me.x + half);
  const int y0 = std::max(0, me.y - half), y1 = std::min(g.height() - 1, me.y + half);
  if (belief_) {
    // Options are branched on here, once a tick, not per cell.
    if (params_.memory.deposit == Deposit::kAfterDecay) belief_->decay();
    if (params_.inaccuracy.count == InaccuracyCount::kOnEntry) {
      observe_los<true>(x0, x1, y0, y1);
      los_x0_ = x0;
      los_x1_ = x1;
      los_y0_ = y0;
      los_y1_ = y1;
    } else {
      observe_los<false>(x0, x1, y0, y1);
    }
    if (params_.memory.deposit == Deposit::kBeforeDecay) belief_->decay();
  } else {
    crw_seen_ = -1;
    double best = 1e300;
    for (int cy = y0; cy <= y1; ++cy) {
      for (int cx = x0; cx <= x1; ++cx) {
        const int i = g.index(cx, cy);
        if (arena.block_at_index(i) == 0) continue;
        const double dx = g.center_x_m(cx) - x, dy = g.center_y_m(cy) - y;
        const double d2 = dx * dx + dy * dy;
        if (d2 < best) {
          best = d2;
          crw_seen_ = i;
        }
      }
    }
  }
}

template <bool kOnEntry>
void Forager::observe_los(int x0, int x1, int y0, int y1) {
  const world::Arena& arena = *ctx_.arena;
  const world::GridGeometry& g = arena.grid();
  BeliefGrid& b = *belief_;
  for (int cy = y0; cy <= y1; ++cy) {
    // kOnEntry: a cell entered unless it lay in the previous line of sight.
    const bool row_seen = kOnEntry && cy >= los_y0_ && cy <= los_y1_;
    for (int cx = x0; cx <= x1; ++cx) {
      const int i = g.index(cx, cy);
      const world::BlockId truth = arena.block_at_index(i);
      const CellState s = b.observe_at(static_cast<unsigned>(cx), static_cast<unsigned>(cy), i, truth);
      const bool counts = !kOnEntry || !(row_seen && cx >= los_x0_ && cx <= los_x1_);
      if (counts && s != CellState::kUnknown && (s == CellState::kHasBlock) != (truth != 0)) ++inaccuracies_;
    }
  }
}

void Forager::decide() {
  pending_.reset();
  read_frames_ = 0;
  if (port_ == nullptr || ctx_.policy == nullptr || !belief_) return;
  if (ctx_.reads == nullptr) {
    pending_ = ctx_.policy->step(*belief_, port_->inbox(), comm_rng_, comm_);
  } else {
    pending_ = ctx_.policy->step(*belief_, port_->inbox(), comm_rng_, comm_, &verdicts_);
    read_frames_ = port_->inbox().size();
  }
  port_->clear_inbox();
}

void Forager::transmit() {
  if (read_frames_ > 0) ctx_.reads->on_read(id_, read_frames_, verdicts_);
  read_frames_ = 0;
  if (pending_) {
    if (port_->send(*pending_) == net::SendStatus::kSent) ++comm_.sent;
    else ++comm_.refused_same_slot;
    pending_.reset();
  }
}

void Forager::choose_target() {
  target_ = -1;
  target_claimed_ = false;
  if (belief_) {
    const world::GridGeometry& g = ctx_.arena->grid();
    const double x = ctx_.swarm->x(id_), y = ctx_.swarm->y(id_);
    const double nx = ctx_.arena->nest_x_m(), ny = ctx_.arena->nest_y_m();
    const double claim_width = params_.claim_width_m > 0.0 ? params_.claim_width_m : params_.block_width_m;
    const bool exclude = params_.target_exclusion == TargetExclusion::kBlockWidth;
    double best = -1.0;
    // from_store: a stored claim (always known only from a claim); a grid
    // cell's claimed flag is read only where its exclusion needs it, and for
    // the chosen cell below.
    const auto consider = [&](int i, double tau, bool from_store) {
      const world::CellXY c = g.cell_of_index(i);
      const double bx = g.center_x_m(c.x), by = g.center_y_m(c.y);
      const double to_robot = std::max(core::fm::hypot(bx - x, by - y), 1e-9);
      if (exclude &&
          to_robot <= ((from_store || belief_->claimed(i)) ? claim_width : params_.block_width_m)) {
        return;
      }
      const double u = core::fm::hypot(bx - nx, by - ny) / to_robot * core::fm::exp(tau);
      if (u > best || (u == best && i < target_)) {
        best = u;
        target_ = i;
        target_claimed_ = from_store;
      }
    };
    const std::vector<BeliefGrid::StoredClaim>& stored = belief_->stored_claims();
    for (int i : belief_->has_block_cells()) {
      if (!stored.empty()) {
        // A stored claim about the same block supersedes the grid's belief.
        const std::uint8_t id = belief_->block(i);
        if (std::any_of(stored.begin(), stored.end(), [id](const auto& c) { return c.id == id; })) continue;
      }
      consider(i, belief_->tau(i), false);
    }
    for (const BeliefGrid::StoredClaim& c : stored) consider(c.cell, belief_->claim_tau(c), true);
    if (target_ >= 0 && !target_claimed_) target_claimed_ = belief_->claimed(target_);
  } else {
    target_ = crw_seen_;
  }
  if (target_ >= 0) ++(target_claimed_ ? trips_.from_claim : trips_.from_sighting);
  state_ = target_ >= 0 ? ForagerState::kToBlock : ForagerState::kExplore;
}

bool Forager::target_valid() const {
  if (target_ < 0) return false;
  if (belief_) {
    return belief_->state(target_) == CellState::kHasBlock || belief_->stored_claim_at(target_) != nullptr;
  }
  return ctx_.arena->block_at_index(target_) != 0;
}

// The robot takes what lies in `cell` (its target's, or one met on the way).
void Forager::arrive_at(int cell, std::int64_t tick) {
  world::Arena& arena = *ctx_.arena;
  const world::BlockId id = arena.take(cell);
  if (belief_) belief_->observe_empty(cell);
  const bool on_way = cell != target_;
  target_ = -1;
  if (id == 0) {  // the belief was wrong after all: pick the next target
    ++trips_.nothing_found;
    state_ = ForagerState::kExplore;
    return;
  }
  ++trips_.picked_up;
  if (on_way) ++trips_.picked_on_way;
  if (belief_) belief_->drop_claim(id);
  carrying_ = id;
  wait_left_ = manipulation_penalty(params_.penalty, params_.penalty_constant_ticks, tick);
  state_ = wait_left_ > 0 ? ForagerState::kPickupWait : ForagerState::kToNest;
}

void Forager::move_along_heading(double speed_mps) {
  if (ctx_.physics != nullptr && params_.footbot_avoidance == FootbotAvoidance::kFordyca) {
    footbot_move(ctx_.swarm->heading(id_));
    return;
  }
  using Vec = Eigen::Vector2d;
  world::Swarm& sw = *ctx_.swarm;
  const Vec pos(sw.x(id_), sw.y(id_));
  const double r = sw.radius_m();
  const double sense = params_.sense_m;
  double h = sw.heading(id_);
  const Vec dir(core::fm::cos(h), core::fm::sin(h));
  // The avoidance force: away from each wall within sensing range ahead, and
  // from each robot within it ahead (its unit direction).
  Vec away = Vec::Zero();
  bool obstacle = false;
  if (pos.x() - r < sense && dir.x() < 0) { away.x() += 1.0; obstacle = true; }
  if (sw.width_m() - pos.x() - r < sense && dir.x() > 0) { away.x() -= 1.0; obstacle = true; }
  if (pos.y() - r < sense && dir.y() < 0) { away.y() += 1.0; obstacle = true; }
  if (sw.height_m() - pos.y() - r < sense && dir.y() > 0) { away.y() -= 1.0; obstacle = true; }
  const double reach = 2.0 * r + sense;
  sw.for_each_near(pos.x(), pos.y(), reach, id_, [&](int j) {
    const Vec to(sw.x(j) - pos.x(), sw.y(j) - pos.y());
    const double d2 = to.squaredNorm();
    if (d2 >= reach * reach || d2 <= 0.0) return;
    if (to.dot(dir) <= 0.0) return;  // behind: no threat
    away -= to / std::sqrt(d2);
    obstacle = true;
  });
  avoided_ = obstacle;
  const bool slide = obstacle && carrying_ != 0 && params_.carry_avoidance == CarryAvoidance::kSlide;
  if (obstacle) {
    const double an = core::fm::hypot(away.x(), away.y());
    Vec v = dir;
    if (slide) {
      // Slide: drop the goal direction's component into the obstacles.
      if (an > 0) {
        const Vec n = away / an;
        const double into = dir.dot(n);
        if (into < 0) v -= into * n;
        const double cross = n.x() * v.y() - n.y() * v.x();  // > 0: v lies to the left of n
        if (core::fm::hypot(v.x(), v.y()) < kSlideHeadOn) {
          v = Vec(-n.y() * slide_side_, n.x() * slide_side_);  // along the edge, on the current side
        } else {
          slide_side_ = cross > 0 ? 1 : -1;
        }
      }
    } else if (an > 0) {
      // Turn away: blend the heading with twice the unit escape direction, and
      // jitter so that two robots facing each other do not mirror forever.
      v += 2.0 * away / an;
    }
    h = core::fm::atan2(v.y(), v.x()) + motion_rng_.uniform(-heading_noise_rad_, heading_noise_rad_);
    if (speed_mps > params_.explore_speed_mps) speed_mps = params_.explore_speed_mps;
  }
  if (ctx_.physics != nullptr) {
    drive_wheels(h, speed_mps);
    return;
  }
  const double step = speed_mps * params_.tick_s;
  // The heading is unchanged unless something was avoided: reuse its cos/sin.
  const Vec way = obstacle ? Vec(core::fm::cos(h), core::fm::sin(h)) : dir;
  const double moved = sw.move(id_, step * way.x(), step * way.y());
  if (moved == 0.0) {
    if (slide) slide_side_ = -slide_side_;
    h += motion_rng_.uniform(-0.5 * std::numbers::pi, 0.5 * std::numbers::pi);
  }
  if (h > std::numbers::pi) h -= 2.0 * std::numbers::pi;
  if (h < -std::numbers::pi) h += 2.0 * std::numbers::pi;
  sw.set_heading(id_, h);
}

void Forager::drive_wheels(double heading_rad, double speed_mps) {
  using world::FootbotWorld;
  world::FootbotWorld& body = *ctx_.physics;
  const double err = wrap(heading_rad - body.heading(id_));
  // Turn through the error within the tick; a heading error over 15 degrees
  // is turned on the spot, as FORDYCA's differential drive does.
  const double half_axle = 0.5 * FootbotWorld::kInterwheelM;
  const double turn = err / params_.tick_s * half_axle;  // each wheel's share of the turn (m/s)
  const double ahead = std::fabs(err) > kSpinAboveRad ? 0.0 : speed_mps;
  double left = ahead - turn, right = ahead + turn;
  const double over = std::max(std::fabs(left), std::fabs(right)) / FootbotWorld::kMaxWheelSpeedMps;
  if (over > 1.0) left /= over, right /= over;  // the wheel cap: keep the turn's share, slow down
  body.set_wheels(id_, left, right);
}

// FORDYCA's differential drive (rcppsw's FSM drive): a force of length
// `speed` at `angle` from the heading. Within +-15 degrees, or always when
// hard turns are not allowed, a soft turn: the wheels at speed (1 - k) and
// speed (1 + k) with k = 1 - (15 deg - |angle|) / 15 deg, the slower on the
// inside (beyond 15 degrees the inner wheel runs backwards); otherwise a hard
// turn on the spot at the top speed. Each wheel is then capped at the top speed.
void Forager::fordyca_drive(double speed_mps, double angle_rad, bool hard_turns) {
  const double top = world::FootbotWorld::kMaxWheelSpeedMps;
  double left, right;
  if (hard_turns && std::fabs(angle_rad) > kSpinAboveRad) {
    left = angle_rad > 0 ? -top : top;
    right = -left;
  } else {
    const double factor = (kSpinAboveRad - std::fabs(angle_rad)) / kSpinAboveRad;
    const double slow = speed_mps * factor, fast = speed_mps * (2.0 - factor);
    left = angle_rad > 0 ? slow : fast;
    right = angle_rad > 0 ? fast : slow;
  }
  left = std::clamp(left, -top, top);
  right = std::clamp(right, -top, top);
  spinning_ = std::fabs(0.5 * (left + right)) <= kStillMps;
  ctx_.physics->set_wheels(id_, left, right);
}

// A force in the robot's frame (x ahead, m/s) as FORDYCA's drive takes it.
void Forager::fordyca_push(double fx, double fy, bool hard_turns) {
  fordyca_drive(std::sqrt(fx * fx + fy * fy), std::atan2(fy, fx), hard_turns);
}

void Forager::footbot_move(double heading_rad) {
  const world::Swarm& sw = *ctx_.swarm;
  const double h = ctx_.physics->heading(id_);
  // The wander force: 9 along the heading turned by the wander angle, a step
  // of at most 5 degrees a tick kept within +-5 degrees (its fmod).
  wander_rad_ = std::fmod(wander_rad_ + motion_rng_.uniform(-kWanderStepRad, kWanderStepRad), kWanderStepRad);
  using Vec = Eigen::Vector2d;  // forces in the robot's frame (x ahead, y left), m/s
  const Vec wander(kWanderForce * std::cos(wander_rad_), kWanderForce * std::sin(wander_rad_));
  const auto drive = [&](const Vec& f, bool hard_turns) { fordyca_push(f.x(), f.y(), hard_turns); };
  // The goal's force: the arrival force towards a block (8, slowing within
  // 0.2 m to no less than 1 cm/s) or phototaxis towards the nest (8).
  const auto goal_force = [&](bool arrival) {
    double len = kGoalForce;
    if (arrival && goal_distance_m_ <= kSlowingRadiusM) {
      len = std::max(kSlowingSpeedMinMps, kGoalForce * goal_distance_m_ / kSlowingRadiusM);
    }
    const double a = wrap(heading_rad - h);
    return Vec(len * std::cos(a), len * std::sin(a));
  };
  if (state_ != ForagerState::kToBlock) avoid_ = Avoid::kGo;
  switch (state_) {
    case ForagerState::kExplore: {  // random exploration: wander plus avoidance
      const world::ProximityThreat t = world::FootbotProximity::fordyca_threat(sw, id_);
      if (t.found) {
        avoided_ = true;
        drive(wander + avoidance_of(t), true);
      } else {
        drive(kExploreShare * wander, true);
      }
      return;
    }
    case ForagerState::kInNest:
      if (ctx_.arena->in_nest(sw.x(id_), sw.y(id_))) {  // wander a while inside, heeding nothing
        drive(wander, true);
        return;
      }
      [[fallthrough]];
    case ForagerState::kToNest: {  // phototaxis plus avoidance, soft turns only
      const world::ProximityThreat t = world::FootbotProximity::fordyca_threat(sw, id_);
      Vec f = goal_force(false);
      if (t.found) {
        avoided_ = true;
        f += avoidance_of(t);
      } else if (spinning_) {
        f += wander;
      }
      drive(f, false);
      return;
    }
    default:
      break;
  }
  const Vec goal = goal_force(true);
  footbot_vector(wander.x(), wander.y(), goal.x(), goal.y());
}

// To a block: FORDYCA's vector state machine.
void Forager::footbot_vector(double wander_x, double wander_y, double goal_x, double goal_y) {
  const Eigen::Vector2d wander(wander_x, wander_y), goal(goal_x, goal_y);
  const world::Swarm& sw = *ctx_.swarm;
  const double top = world::FootbotWorld::kMaxWheelSpeedMps;
  const auto straight = [&] {
    spinning_ = false;
    ctx_.physics->set_wheels(id_, kRecoverySpeedShare * top, kRecoverySpeedShare * top);
  };
  const auto recover = [&] {
    avoid_ = Avoid::kRecover;
    recover_count_ = 1;
    straight();
  };
  if (avoid_ == Avoid::kRecover) {
    if (++recover_count_ < kRecoveryTicks) {
      straight();
      return;
    }
    avoid_ = Avoid::kGo;
  }
  if (avoid_ == Avoid::kNewDirection) {
    // FORDYCA turns by the sign of (heading - new direction) as a left turn
    // when positive, which is away from the new direction; it stops within
    // 0.25 rad of it or after 10 ticks, then drives straight.
    const double diff = ctx_.physics->heading(id_) - new_heading_rad_;
    if (std::fabs(diff) < kNewDirectionTolRad || new_direction_count_ >= kNewDirectionMaxTicks) {
      recover();
      return;
    }
    ++new_direction_count_;
    fordyca_drive(0.1 * top, diff, true);
    return;
  }
  const bool within_slowing = goal_distance_m_ <= kSlowingRadiusM;
  const world::ProximityThreat t = (avoid_ == Avoid::kAvoid || !within_slowing)
                                       ? world::FootbotProximity::fordyca_threat(sw, id_)
                                       : world::ProximityThreat{};
  if (avoid_ == Avoid::kGo) {
    if (!t.found) {
      fordyca_push(goal.x(), goal.y(), false);
      return;
    }
    avoid_ = Avoid::kAvoid;
  }
  // Collision avoidance.
  if (!t.found) {
    last_clear_ = now_;
    recover();
    return;
  }
  avoided_ = true;
  if (now_ - last_clear_ < kFrequentCollisionTicks) {
    // A new direction: the x axis turned by up to 1 rad (FORDYCA's draw).
    avoid_ = Avoid::kNewDirection;
    new_heading_rad_ = motion_rng_.uniform(0.0, 1.0);
    new_direction_count_ = 1;
    fordyca_drive(0.1 * top, ctx_.physics->heading(id_) - new_heading_rad_, true);
    return;
  }
  Eigen::Vector2d f = avoidance_of(t);
  if (spinning_) f += wander;
  fordyca_push(f.x(), f.y(), true);
}

void Forager::wander(double speed_mps) {
  world::Swarm& sw = *ctx_.swarm;
  goal_distance_m_ = std::numeric_limits<double>::infinity();
  sw.set_heading(id_, sw.heading(id_) + motion_rng_.uniform(-heading_noise_rad_, heading_noise_rad_));
  move_along_heading(speed_mps);
}

void Forager::steer_and_move(double goal_x, double goal_y, double speed_mps) {
  world::Swarm& sw = *ctx_.swarm;
  const double dx = goal_x - sw.x(id_), dy = goal_y - sw.y(id_);
  const double d = core::fm::hypot(dx, dy);
  if (d > 1e-12) sw.set_heading(id_, core::fm::atan2(dy, dx));
  // Do not overshoot the goal.
  const double max_speed = d / params_.tick_s;
  goal_distance_m_ = d;
  move_along_heading(speed_mps < max_speed ? speed_mps : max_speed);
}

void Forager::act(std::int64_t tick) {
  now_ = tick;
  const int valid_for = valid_for_;
  valid_for_ = -2;  // once: a direct act() (tests) asks target_valid() itself
  world::Arena& arena = *ctx_.arena;
  world::Swarm& sw = *ctx_.swarm;
  const world::GridGeometry& g = arena.grid();
  switch (state_) {
    case ForagerState::kExplore:
      choose_target();
      if (state_ == ForagerState::kExplore) {
        wander(params_.explore_speed_mps);
        return;
      }
      [[fallthrough]];
    case ForagerState::kToBlock: {
      if (params_.retarget == Retarget::kBelieved && !(target_ == valid_for ? valid_ : target_valid())) {
        ++trips_.abandoned;
        choose_target();
        if (state_ == ForagerState::kExplore) {
          wander(params_.explore_speed_mps);
          return;
        }
      }
      const world::CellXY me = g.cell_of(sw.x(id_), sw.y(id_));
      const int here = g.index(me.x, me.y);
      const world::CellXY t = g.cell_of_index(target_);
      const double tx = g.center_x_m(t.x), ty = g.center_y_m(t.y);
      // Arriving picks the target up; a block met on the way is picked up
      // too unless pickup_on_way is off (the robot sees it under itself).
      const bool arrived = params_.arrival == Arrival::kCell
                               ? here == target_
                               : core::fm::hypot(tx - sw.x(id_), ty - sw.y(id_)) <= params_.arrival_tolerance_m;
      if (arrived) {
        arrive_at(target_, tick);
        return;
      }
      if (params_.pickup_on_way && arena.block_at_index(here) != 0) {
        arrive_at(here, tick);
        return;
      }
      steer_and_move(tx, ty, params_.max_speed_mps);
      return;
    }
    case ForagerState::kPickupWait:
      if (--wait_left_ > 0) return;
      state_ = ForagerState::kToNest;
      return;
    case ForagerState::kToNest:
      if (!arena.in_nest(sw.x(id_), sw.y(id_))) {
        steer_and_move(arena.nest_x_m(), arena.nest_y_m(), params_.max_speed_mps);
        return;
      }
      state_ = ForagerState::kInNest;
      nest_ticks_ = 0;
      [[fallthrough]];
    case ForagerState::kInNest:
      if (nest_ticks_ < params_.nest_drop_ticks) {
        ++nest_ticks_;
        steer_and_move(arena.nest_x_m(), arena.nest_y_m(), params_.explore_speed_mps);
        return;
      }
      if (params_.nest_drop == NestDrop::kInside && !arena.in_nest(sw.x(id_), sw.y(id_))) {
        // Pushed out while inside: back in before the drop begins.
        steer_and_move(arena.nest_x_m(), arena.nest_y_m(), params_.explore_speed_mps);
        return;
      }
      wait_left_ = manipulation_penalty(params_.penalty, params_.penalty_constant_ticks, tick);
      state_ = ForagerState::kDropWait;
      if (wait_left_ > 0) return;
      [[fallthrough]];
    case ForagerState::kDropWait:
      if (--wait_left_ > 0) return;
      arena.deliver(carrying_);
      carrying_ = 0;
      ++delivered_;
      // Leave the nest: face away from its centre.
      sw.set_heading(id_, core::fm::atan2(sw.y(id_) - arena.nest_y_m(), sw.x(id_) - arena.nest_x_m()) +
                              motion_rng_.uniform(-0.25 * std::numbers::pi, 0.25 * std::numbers::pi));
      state_ = ForagerState::kExplore;
      return;
  }
}

}  // namespace waggle::robots
