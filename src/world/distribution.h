#pragma once
// Block distributions: where blocks may lie. An entry lists the candidate
// cells of an arena (a cell is a candidate when its centre lies in the
// distribution's region; the nest's cells never are); the Arena places and
// respawns blocks uniformly over the free candidates (world/arena.h).
//
// Adding a distribution: write src/world/distributions/NAME.cc with a
// function that appends the candidates and `extern const DistributionEntry
// kDistribution_NAME{...}`, and add WAGGLE_DISTRIBUTION(NAME) to
// src/world/distributions/list.h. The scenario key arena.distribution and
// `waggle keys` read the registry; tests/world/arena_test.cc builds every
// entry's arena.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/rng.h"

namespace waggle::world {

class Arena;

struct DistributionEntry {
  std::string_view name;      // the value of arena.distribution
  std::string_view synopsis;  // one line for `waggle keys`
  // Appends the candidate cells of `arena` (its grid, nest and params are
  // set, no block is placed yet) in ascending index order. May draw from
  // `rng`, the run's "world.placement" stream, before the blocks are placed.
  void (*candidates)(const Arena& arena, core::Rng& rng, std::vector<int>& out);
  // Reads arena.source_*: the scenario check then requires that rectangle to
  // be non-empty and inside the arena.
  bool uses_source = false;
};

// Every entry of src/world/distributions/list.h, in its order.
std::span<const DistributionEntry* const> distribution_registry();
// The entry called `name`, or null.
const DistributionEntry* find_distribution(std::string_view name);
// "single_source, uniform, ..." in registry order.
std::string distribution_names();

// Whether cell `i`'s centre lies in [x0, x1) x [y0, y1) and outside the nest.
bool cell_in_region(const Arena& arena, int i, double x0_m, double x1_m, double y0_m, double y1_m);
// Appends, in index order, every cell i for which cell_in_region(arena, i,
// ...) holds, testing only the cells around the rectangle (O(its cells), not
// O(the arena's)).
void cells_in_region(const Arena& arena, double x0_m, double x1_m, double y0_m, double y1_m, std::vector<int>& out);

}  // namespace waggle::world
