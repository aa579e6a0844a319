#include "experiment/runner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>

#include "core/fmath.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "core/simulator.h"
#include "experiment/recorder.h"
#include "net/channel.h"
#include "robots/belief_grid.h"
#include "robots/forager.h"
#include "world/arena.h"
#include "world/swarm.h"

namespace waggle::experiment {

using scenario::ModelConfig;
using scenario::TickMode;
using scenario::UpdateMode;
namespace {

robots::ForagerParams forager_params(const ModelConfig& c) {
  robots::ForagerParams p;
  static_cast<robots::ForagerSettings&>(p) = c.robots;
  p.memory = c.memory;
  p.inaccuracy = c.inaccuracy;
  p.controller = &robots::controller_named(c.comm.controller);
  p.tick_s = static_cast<double>(c.run.tick_ms) / 1000.0;
  p.block_width_m = c.arena.cell_m;  // a block fills one cell
  return p;
}

robots::CommParams comm_params(const ModelConfig& c) {
  robots::CommParams p;
  static_cast<robots::CommSettings&>(p) = c.comm;
  p.nest_x_m = c.arena.nest_center_x_m;
  p.nest_y_m = c.arena.nest_center_y_m;
  return p;
}

// Everything one run owns. Events capture a pointer to it.
class Run {
 public:
  Run(const ModelConfig& c, const RunOptions& o)
      : config_(c),
        options_(o),
        tick_(core::Time::ms(c.run.tick_ms)),
        arena_(c.arena, c.run.seed),
        swarm_(c.robots.count, c.robots.radius_m, arena_.grid().width_m(), arena_.grid().height_m(),
               std::max(0.5, 2.0 * c.robots.radius_m + c.robots.sense_m)) {
    const robots::ForagerParams fp = forager_params(c);
    if (fp.controller->remembers()) decay_.emplace(c.memory.rho, c.memory.forget_below);
    if (fp.controller->talks() || o.driver != nullptr) {
      if (fp.controller->talks()) policy_.emplace(comm_params(c), arena_.grid(), *fp.controller);
      net::ChannelDefaults defaults;
      defaults.range_m = c.channel.range_m;
      defaults.latency = tick_;
      medium_ = std::make_unique<net::Medium>(sim_, net::parse_channel(c.channel.effective_spec(), defaults),
                                              c.run.seed, tick_);
      medium_->coalesce_deliveries(o.coalesce_deliveries && c.run.mode == TickMode::kSync && o.driver == nullptr);
      if (!o.pcap_path.empty()) medium_->open_pcap(o.pcap_path);
      if (!o.trace_path.empty()) medium_->open_trace(o.trace_path);
    }
    if (o.crowd_radius_m > 0.0) {
      if (c.run.mode != TickMode::kSync) throw std::invalid_argument("run.mode: the crowd probe needs sync mode");
      crowd_.emplace(o.crowd_radius_m, arena_.grid());
    }
    if (!o.record_path.empty() || o.record_sink) {
      std::vector<std::string> stages;
      if (medium_) {
        for (const auto& [label, n] : medium_->counters().lost_by_stage) stages.push_back(label);
      }
      recorder_ =
          o.record_path.empty()
              ? std::make_unique<Recorder>(o.record_sink, c, std::move(stages), o.record_every, o.record_beliefs)
              : std::make_unique<Recorder>(o.record_path, c, std::move(stages), o.record_every, o.record_beliefs);
      if (medium_ && policy_) medium_->observe_links(recorder_.get());  // silent robots are not on it
    }
    core::Rng start(c.run.seed, "world.robots");
    swarm_.place_random(start, c.robots.start_x0_m, c.robots.start_x1_m, c.robots.start_y0_m, c.robots.start_y1_m);
    if (c.robots.physics == scenario::Physics::kChipmunk) {
      physics_ = std::make_unique<world::FootbotWorld>(swarm_.width_m(), swarm_.height_m());
      for (int i = 0; i < swarm_.size(); ++i) physics_->add_robot(swarm_.x(i), swarm_.y(i), swarm_.heading(i));
    }
    robots::ForagerContext ctx;
    ctx.arena = &arena_;
    ctx.swarm = &swarm_;
    ctx.physics = physics_.get();
    ctx.decay = decay_ ? &*decay_ : nullptr;
    ctx.policy = policy_ ? &*policy_ : nullptr;
    ctx.reads = recorder_.get();
    foragers_.reserve(static_cast<std::size_t>(c.robots.count));
    for (int i = 0; i < c.robots.count; ++i) {
      net::RadioPort* port = nullptr;
      if (medium_ && fp.controller->talks()) {
        port = &medium_->add_node();
        medium_->set_position(port->id(), swarm_.x(i), swarm_.y(i));
        medium_->set_body_radius(port->id(), c.robots.radius_m);  // what occlude sees
      }
      foragers_.emplace_back(i, fp, ctx, c.run.seed, port);
    }
    if (c.run.threads > 1) {
      // ModelConfig::validate() says the same for scenario files.
      if (c.run.update != UpdateMode::kTwoPhase || c.run.mode != TickMode::kSync) {
        throw std::invalid_argument("run.threads: more than one thread needs run.update = two_phase in sync mode");
      }
      pool_ = std::make_unique<core::WorkerPool>(c.run.threads);
      // The radio's share goes on the threads with the sensing (below the
      // split, handing it over costs more than it saves).
      if (medium_ && static_cast<int>(foragers_.size()) >= 2 * options_.min_robots_per_thread) {
        medium_->use_workers(pool_.get());
      }
    }
  }

  RunResult execute() {
    const std::int64_t ticks = config_.run.ticks;
    const std::int64_t every = config_.run.sample_every_ticks > 0 ? config_.run.sample_every_ticks : ticks;
    sim_.reserve(static_cast<std::size_t>(config_.robots.count) * 4 + 64);
    if (ticks > 0) {
      if (config_.run.mode == TickMode::kSync) {
        Run* self = this;
        sim_.schedule_at(core::Time{}, core::EventClass::kTick, [self] { self->sync_tick(); });
      } else {
        for (int i = 0; i < config_.robots.count; ++i) {
          core::Rng phase_rng(config_.run.seed, "run.phase", static_cast<std::uint64_t>(i));
          const auto phase = static_cast<std::int64_t>(phase_rng.below(static_cast<std::uint64_t>(tick_.count_ns())));
          schedule_robot(i, 0, core::Time::ns(phase));
        }
      }
      for (std::int64_t end = every; end <= ticks; end += every) schedule_sample(end);
    }
    if (recorder_) {
      snapshot(0);
      if (config_.run.mode == TickMode::kAsync && recorder_->every() <= ticks) schedule_snapshot(recorder_->every());
    }
    const core::Time stop = core::Time::ticks(ticks, tick_) - core::Time::ns(1);
    if (options_.driver != nullptr) {
      options_.driver->attach(sim_, *medium_);
      if (ticks > 0) options_.driver->run_until(sim_, stop);
    } else if (ticks > 0) {
      sim_.run_until(stop);
    }
    if (abandoned_) throw RunAbandoned("run abandoned at tick " + std::to_string(tick_index_));
    if (result_.series.empty() || result_.series.back().tick != ticks) sample(ticks);
    if (medium_) medium_->close_traces();

    result_.blocks = arena_.delivered();
    result_.inaccuracies = result_.series.empty() ? 0 : result_.series.back().cum_inaccuracies;
    result_.performance = result_.inaccuracies == 0 ? std::numeric_limits<double>::quiet_NaN()
                                                     : static_cast<double>(result_.blocks) /
                                                           static_cast<double>(result_.inaccuracies);
    result_.comm = comm_total();
    result_.trips = trip_total();
    if (medium_) result_.medium = medium_->counters();
    result_.events_executed = sim_.executed() - recorder_events_;
    result_.robot_ticks = robot_ticks_;
    result_.hash = hash();
    if (crowd_) result_.crowd = crowd_->rows();
    if (recorder_) {
      // The frames still in flight never arrive: the recording lists them.
      if (medium_ && policy_) medium_->for_each_in_flight([this](const net::LinkEvent& e) { recorder_->on_in_flight(e); });
      recorder_->finish(result_.blocks, result_.inaccuracies, result_.hash, ticks);
      if (medium_) medium_->observe_links(nullptr);
    }
    return result_;
  }

 private:
  // An interrupt: stop after the current event; execute() then throws.
  bool interrupted() {
    if (options_.stop == nullptr || !options_.stop->load(std::memory_order_relaxed)) return false;
    abandoned_ = true;
    sim_.stop();
    return true;
  }

  void sync_tick() {
    if (interrupted()) return;
    const std::int64_t k = tick_index_++;
    if (medium_ && policy_) {
      for (int i = 0; i < swarm_.size(); ++i)
        medium_->set_position(static_cast<net::NodeId>(i), swarm_.x(i), swarm_.y(i));
    }
    // A robot that does not drive this tick (waiting on a pickup or a drop)
    // stands: its wheels are 0 unless it sets them.
    if (physics_) {
      for (int i = 0; i < swarm_.size(); ++i) physics_->set_wheels(i, 0.0, 0.0);
    }
    if (config_.run.update == UpdateMode::kTwoPhase) {
      // Sense and decide on the state the tick began with (each robot touches
      // only itself), then apply in id order.
      const auto decide = [this](int begin, int end) {
        for (int i = begin; i < end; ++i) foragers_[static_cast<std::size_t>(i)].sense_and_decide();
      };
      const int n = static_cast<int>(foragers_.size());
      if (pool_ && n >= 2 * options_.min_robots_per_thread) pool_->run(n, decide);
      else decide(0, n);
      for (robots::Forager& f : foragers_) f.apply(k);
    } else {
      for (robots::Forager& f : foragers_) f.tick(k);
    }
    if (physics_) {
      // Every body moves together at the end of the tick, by the wheel
      // speeds the robots set; their poses go back to the swarm.
      physics_->step(tick_.seconds());
      for (int i = 0; i < swarm_.size(); ++i) swarm_.set_pose(i, physics_->x(i), physics_->y(i), physics_->heading(i));
    }
    robot_ticks_ += foragers_.size();
    if (crowd_) crowd_->on_tick(foragers_, swarm_);
    if (recorder_ && recorder_->records(tick_index_)) snapshot(tick_index_);
    if (tick_index_ < config_.run.ticks) {
      Run* self = this;
      sim_.schedule_at(core::Time::ticks(tick_index_, tick_), core::EventClass::kTick, [self] { self->sync_tick(); });
    }
  }

  void schedule_robot(int id, std::int64_t k, core::Time phase) {
    Run* self = this;
    const std::int64_t phase_ns = phase.count_ns();
    sim_.schedule_at(core::Time::ticks(k, tick_) + phase, core::EventClass::kTick,
                     [self, id, k, phase_ns] { self->async_tick(id, k, phase_ns); });
  }

  void async_tick(int id, std::int64_t k, std::int64_t phase_ns) {
    if (interrupted()) return;
    robots::Forager& f = foragers_[static_cast<std::size_t>(id)];
    f.tick(k);
    ++robot_ticks_;
    if (medium_ && policy_) medium_->set_position(static_cast<net::NodeId>(id), swarm_.x(id), swarm_.y(id));
    if (k + 1 < config_.run.ticks) schedule_robot(id, k + 1, core::Time::ns(phase_ns));
  }

  void snapshot(std::int64_t ticks_done) {
    recorder_->snapshot(ticks_done, arena_, swarm_, foragers_, medium_.get());
    if (options_.on_frame) options_.on_frame(ticks_done);
  }

  // Async mode: the recorder's snapshot after every robot's tick T - 1; not
  // counted in events_executed.
  void schedule_snapshot(std::int64_t ticks_done) {
    Run* self = this;
    sim_.schedule_at(core::Time::ticks(ticks_done, tick_) - core::Time::ns(1), core::EventClass::kSample,
                     [self, ticks_done] {
                       ++self->recorder_events_;
                       self->snapshot(ticks_done);
                       const std::int64_t next = ticks_done + self->recorder_->every();
                       if (next <= self->config_.run.ticks) self->schedule_snapshot(next);
                     });
  }

  void schedule_sample(std::int64_t end_tick) {
    Run* self = this;
    sim_.schedule_at(core::Time::ticks(end_tick, tick_) - core::Time::ns(1), core::EventClass::kSample,
                     [self, end_tick] { self->sample(end_tick); });
  }

  robots::TripCounters trip_total() const {
    robots::TripCounters t;
    for (const robots::Forager& f : foragers_) t += f.trips();
    t.sampled_seekers = sampled_seekers_;
    t.sampled_targets = sampled_targets_;
    return t;
  }

  // Robots heading for a block now, and the distinct cells they head for.
  std::pair<std::uint64_t, std::uint64_t> seekers_and_targets() {
    std::uint64_t seekers = 0, targets = 0;
    target_marks_.clear();
    for (const robots::Forager& f : foragers_) {
      if (f.state() != robots::ForagerState::kToBlock || f.target_cell() < 0) continue;
      ++seekers;
      target_marks_.push_back(f.target_cell());
    }
    std::sort(target_marks_.begin(), target_marks_.end());
    targets =
        static_cast<std::uint64_t>(std::unique(target_marks_.begin(), target_marks_.end()) - target_marks_.begin());
    return {seekers, targets};
  }

  robots::CommCounters comm_total() const {
    robots::CommCounters c;
    for (const robots::Forager& f : foragers_) c += f.comm();
    return c;
  }

  void sample(std::int64_t end_tick) {
    IntervalRow row;
    row.tick = end_tick;
    std::uint64_t inacc = 0;
    for (const robots::Forager& f : foragers_) inacc += f.inaccuracies();
    const robots::CommCounters c = comm_total();
    std::uint64_t delivered = 0, lost = 0;
    if (medium_) {
      const net::MediumCounters& m = medium_->counters();
      delivered = m.delivered;
      lost = m.lost + m.collided;
    }
    row.cum_blocks = arena_.delivered();
    row.int_blocks = row.cum_blocks - prev_blocks_;
    row.cum_inaccuracies = inacc;
    row.int_inaccuracies = inacc - prev_inacc_;
    for (const auto& [in_row, in_comm] : kIntervalCommDeltas) row.*in_row = c.*in_comm - prev_comm_.*in_comm;
    const auto [seekers, targets] = seekers_and_targets();
    row.seekers = seekers;
    row.targets = targets;
    sampled_seekers_ += seekers;
    sampled_targets_ += targets;
    const robots::TripCounters t = trip_total();
    row.trips_from_sighting = t.from_sighting - prev_trips_.from_sighting;
    row.trips_from_claim = t.from_claim - prev_trips_.from_claim;
    row.trips_picked_up = t.picked_up - prev_trips_.picked_up;
    row.trips_nothing_found = t.nothing_found - prev_trips_.nothing_found;
    row.trips_abandoned = t.abandoned - prev_trips_.abandoned;
    prev_trips_ = t;
    row.delivered = delivered - prev_delivered_;
    row.lost_or_collided = lost - prev_lost_;
    prev_blocks_ = row.cum_blocks;
    prev_inacc_ = inacc;
    prev_comm_ = c;
    prev_delivered_ = delivered;
    prev_lost_ = lost;
    result_.series.push_back(row);
    if (recorder_) recorder_->sample(row);
    if (crowd_) crowd_->on_sample(end_tick, medium_ ? &medium_->counters() : nullptr);
    if (options_.progress) options_.progress(end_tick, config_.run.ticks);
  }

  std::uint64_t hash() const {
    core::Fnv1a64 h;
    h.add_u64(result_.blocks);
    h.add_u64(result_.inaccuracies);
    for (const IntervalRow& r : result_.series) {
      h.add_u64(static_cast<std::uint64_t>(r.tick));
      for (const auto& f : kIntervalRowFields) {
        if (!f.has(core::kNotHashed)) h.add_u64(f.of(r));
      }
    }
    // Every counter in its table's order, but those added after the golden
    // hashes were fixed only when non-zero, so runs that never use them keep
    // their hashes.
    const auto add = [&h](const auto& fields, const auto& counters) {
      for (const auto& f : fields) {
        const std::uint64_t v = f.of(counters);
        if (f.has(core::kNotHashed) || (f.has(core::kHashedIfNonZero) && v == 0)) continue;
        h.add_u64(v);
      }
    };
    add(robots::kCommCounterFields, result_.comm);
    add(net::kMediumCounterFields, result_.medium);
    h.add_u64(result_.robot_ticks);
    return h.h;
  }

  const ModelConfig& config_;
  const RunOptions& options_;
  core::Time tick_;
  core::Simulator sim_;
  std::unique_ptr<core::WorkerPool> pool_;  // run.threads > 1; declared before medium_, which uses it
  world::Arena arena_;
  world::Swarm swarm_;
  std::unique_ptr<world::FootbotWorld> physics_;  // robots.physics = chipmunk
  std::optional<robots::DecayTable> decay_;
  std::optional<robots::CommPolicy> policy_;
  std::unique_ptr<net::Medium> medium_;
  std::vector<robots::Forager> foragers_;
  std::optional<CrowdProbe> crowd_;
  std::unique_ptr<Recorder> recorder_;  // declared after medium_ and foragers_: destroyed before them
  std::uint64_t recorder_events_ = 0;
  std::int64_t tick_index_ = 0;
  bool abandoned_ = false;
  std::uint64_t robot_ticks_ = 0;
  RunResult result_;
  std::uint64_t prev_blocks_ = 0, prev_inacc_ = 0, prev_delivered_ = 0, prev_lost_ = 0;
  robots::CommCounters prev_comm_;
  robots::TripCounters prev_trips_;
  std::uint64_t sampled_seekers_ = 0, sampled_targets_ = 0;
  std::vector<int> target_marks_;
};

}  // namespace

RunResult run_once(const ModelConfig& config, const RunOptions& options) {
  // The clock covers the whole run: building the world, the belief grids and
  // the radio, and tearing them down dominate large swarms and short runs.
  const auto wall0 = std::chrono::steady_clock::now();
  RunResult result;
  {
    // Everything the run computes, set-up included, uses the run's math.
    const core::fm::ModeScope math(config.run.math);
    Run run(config, options);
    const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    result = run.execute();
    result.setup_seconds = setup;
  }
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace waggle::experiment
