#include "scenario/config.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/param_check.h"
#include "net/channel.h"
#include "robots/controller.h"
#include "world/footbot_physics.h"

namespace waggle::scenario {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument(field + ": " + why);
}

// The modules' checks (core/param_check.h), for the fields the scenario
// itself owns.
void require(const core::ParamCheck& e) {
  if (e) fail(e->field, e->message);
}
void positive(const char* field, double v) { require(core::check_positive(field, v)); }

}  // namespace

void ModelConfig::validate() const {
  if (const core::ParamCheck e = arena.validate()) fail("arena." + e->field, e->message);
  if (robots::find_controller(comm.controller) == nullptr) {
    fail("comm.controller", "'" + comm.controller + "' is not one of: " + robots::controller_names());
  }
  const world::ArenaParams& a = arena;

  const RobotConfig& r = robots;
  if (r.count < 1 || r.count > kMaxRobots) {
    fail("robots.count", "must be in 1.." + core::param_text(kMaxRobots) + ", got " + core::param_text(r.count));
  }
  positive("robots.radius", r.radius_m);
  require(core::check_at_most("robots.radius", r.radius_m, kMaxRadiusM, " m"));
  if (const core::ParamCheck e = r.validate()) fail("robots." + e->field, e->message);
  if (!(r.start_x0_m < r.start_x1_m) || !(r.start_y0_m < r.start_y1_m)) {
    fail("robots.start", "start region is empty (need x0 < x1 and y0 < y1)");
  }
  if (r.start_x0_m < 0 || r.start_x1_m > a.width_m || r.start_y0_m < 0 || r.start_y1_m > a.height_m) {
    fail("robots.start", "start region must lie inside the arena");
  }
  if (r.footbot_avoidance == robots::FootbotAvoidance::kFordyca && r.physics != Physics::kChipmunk) {
    fail("robots.footbot_avoidance", "fordyca steers foot-bot bodies by their proximity sensors: it needs "
                                     "robots.physics = chipmunk");
  }
  if (r.physics == Physics::kChipmunk) {
    if (run.mode != TickMode::kSync) {
      fail("robots.physics", "chipmunk steps every body together once a tick: it needs run.mode = sync");
    }
    if (std::abs(r.radius_m - world::FootbotWorld::kRadiusM) > 1e-3) {
      fail("robots.physics", "chipmunk simulates ARGoS's foot-bot, of radius " +
                                 core::param_text(world::FootbotWorld::kRadiusM) + " m; robots.radius is " +
                                 core::param_text(r.radius_m));
    }
  }
  if (const core::ParamCheck e = memory.validate()) fail("memory." + e->field, e->message);

  if (const core::ParamCheck e = comm.validate()) fail("comm." + e->field, e->message);

  if (channel.spec.empty()) fail("channel.spec", "must not be empty (use \"ideal\")");
  positive("channel.range", channel.range_m);

  const auto in_range = [](const char* field, std::int64_t v, std::int64_t lo, std::int64_t hi) {
    if (v < lo || v > hi) {
      fail(field, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(v));
    }
  };
  in_range("run.ticks", run.ticks, 1, kMaxTicks);
  in_range("run.tick_ms", run.tick_ms, 1, kMaxTickMs);
  in_range("run.sample_every", run.sample_every_ticks, 1, kMaxSampleEvery);
  if (run.threads < 1 || run.threads > kMaxThreads) {
    fail("run.threads", "must be in 1.." + std::to_string(kMaxThreads) + ", got " + std::to_string(run.threads));
  }
  if (run.threads > 1 && run.update != UpdateMode::kTwoPhase) {
    fail("run.threads", "is " + std::to_string(run.threads) +
                            ", but more than one thread needs run.update = two_phase: in a sequential update each "
                            "robot sees what the robots before it did in the same tick, an order no split across "
                            "threads can keep");
  }
  if (run.update == UpdateMode::kTwoPhase && run.mode != TickMode::kSync) {
    fail("run.update", "two_phase needs run.mode = sync (in async mode every robot ticks at its own time)");
  }
}

std::string ChannelConfig::effective_spec() const {
  if (occlusion == Occlusion::kNone) return spec;
  try {
    const auto channel = net::parse_channel(spec);
    for (std::size_t k = 0; k < channel->stage_count(); ++k) {
      if (channel->stage(k).name() == "occlude") return spec;
    }
  } catch (const std::invalid_argument&) {
    return spec;
  }
  return "occlude | " + spec;
}

}  // namespace waggle::scenario
