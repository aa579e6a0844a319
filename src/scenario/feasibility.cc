#include "scenario/feasibility.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "robots/belief_grid.h"
#include "robots/controller.h"
#include "robots/forager.h"
#include "world/arena.h"
#include "world/grid.h"

namespace waggle::scenario {

void check_feasible(const ModelConfig& c) {
  const auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument(field + ": " + why);
  };
  std::optional<world::GridGeometry> grid;
  try {
    grid.emplace(c.arena.width_m, c.arena.height_m, c.arena.cell_m);
  } catch (const std::invalid_argument& e) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " (arena.width %g m, arena.height %g m, arena.cell %g m)", c.arena.width_m,
                  c.arena.height_m, c.arena.cell_m);
    fail("arena", std::string(e.what()).substr(std::string("arena: ").size()) + buf);
  }
  try {
    const world::Arena arena(c.arena, c.run.seed);
  } catch (const std::invalid_argument& e) {
    std::string why = e.what();
    if (why.rfind("arena: ", 0) == 0) why = why.substr(7);
    fail("arena", why);
  }

  const RobotConfig& r = c.robots;
  const double rad = r.radius_m;
  const double x0 = std::max(r.start_x0_m, rad), x1 = std::min(r.start_x1_m, grid->width_m() - rad);
  const double y0 = std::max(r.start_y0_m, rad), y1 = std::min(r.start_y1_m, grid->height_m() - rad);
  if (!(x0 <= x1 && y0 <= y1)) {
    fail("robots", "robots of radius " + std::to_string(rad) +
                       " m cannot start in the start region: their centres must be at least one radius from the "
                       "walls");
  }
  const double area = (x1 - x0 + 2 * rad) * (y1 - y0 + 2 * rad);
  const double covered = r.count * std::numbers::pi * rad * rad;
  if (covered > kMaxStartCoverage * area) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%d robots of radius %g m would cover %.0f%% of the start region's %.4g m^2; random placement "
                  "without overlap needs at most %.0f%% (enlarge robots.start_*, or lower robots.count or "
                  "robots.radius)",
                  r.count, rad, 100.0 * covered / area, area, 100.0 * kMaxStartCoverage);
    fail("robots", buf);
  }
  if (c.run.ticks > kMaxRunMs / c.run.tick_ms) {
    fail("run", "run.ticks x run.tick_ms = " + std::to_string(c.run.ticks) + " x " + std::to_string(c.run.tick_ms) +
                    " ms exceeds " + std::to_string(kMaxRunMs) + " ms (simulated time is 64-bit nanoseconds)");
  }
}

std::uint64_t estimate_run_bytes(const ModelConfig& c) {
  const auto cells = static_cast<std::uint64_t>(std::ceil(c.arena.width_m / c.arena.cell_m - 1e-9)) *
                     static_cast<std::uint64_t>(std::ceil(c.arena.height_m / c.arena.cell_m - 1e-9));
  const auto n = static_cast<std::uint64_t>(c.robots.count);
  const robots::Controller& controller = robots::controller_named(c.comm.controller);
  const bool memory = controller.remembers();
  const bool radio = controller.talks();
  std::uint64_t per_robot = sizeof(robots::Forager) + 6 * sizeof(double) + 4 * 64;  // body, index, events
  if (memory) per_robot += robots::BeliefGrid::memory_bytes(static_cast<int>(std::min<std::uint64_t>(cells, 1u << 30)));
  if (radio) per_robot += 256;  // node record, position, inbox
  const std::uint64_t world = cells * 8 + 1024 * 1024;
  return n * per_robot + world;
}

}  // namespace waggle::scenario
