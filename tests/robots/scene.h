#pragma once
// A hand-built scene for forager tests: the paper's arena with `blocks` blocks,
// `robots` robots not yet placed, and foragers made on demand.

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "robots/forager.h"

namespace waggle::robots {

struct Scene {
  explicit Scene(int blocks, int robots = 1, const char* kind = "silent", world::ArenaParams ap = {}) {
    ap.blocks = blocks;
    arena = std::make_unique<world::Arena>(ap, 5);
    swarm = std::make_unique<world::Swarm>(robots, 0.085, 24.0, 12.0, 0.5);
    params.controller = &controller_named(kind);
    params.penalty = PenaltyKind::kNone;
    ctx = ForagerContext{arena.get(), swarm.get(), &decay, nullptr};
  }
  Forager& add(int id, double x, double y, double heading = 0.0) {
    EXPECT_TRUE(swarm->place(id, x, y, heading));
    foragers.push_back(std::make_unique<Forager>(id, params, ctx, 9, nullptr));
    return *foragers.back();
  }
  int cell(int cx, int cy) const { return arena->grid().index(cx, cy); }

  DecayTable decay{0.001, 1e-4};
  std::unique_ptr<world::Arena> arena;
  std::unique_ptr<world::Swarm> swarm;
  ForagerParams params;
  ForagerContext ctx;
  std::vector<std::unique_ptr<Forager>> foragers;
};

}  // namespace waggle::robots
