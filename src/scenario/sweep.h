#pragma once
// Sweeps: a scenario file with a [sweep] section declaring variables over
// lists or ranges, in the spirit of OMNeT++'s ${loss=0..0.9 step 0.1}.
//
//   [scenario]
//   name = loss
//   [channel]
//   spec = range(2) | bernoulli(${loss})      # ${var} substitutes a variable
//   [sweep]
//   loss = 0..0.9 step 0.1                     # a range: lo..hi step s (hi included)
//   base = ../set1.ini, ../set9.ini, ../rcs.ini # `base`: per-point base scenario file
//   reading = spec, text                       # `reading`: per-point reading overlay
//   comm.beta_send = 0.3, 0.9                  # a key name: sets that key directly
//   mode = grid                                # grid (full product, default) or lockstep
//   plot = loss                                # the variable plots put on the x axis (optional)
//
// Lists are separated by commas outside parentheses and quotes, so channel
// specs can be list items: `ch = 'range(2) | gilbert(loss=0.3, burst=5)', ideal`.
// Points of a grid are the product of the variables in declaration order, the
// last varying fastest; lockstep zips lists of equal length.
//
// Every point uses the same run seeds (derived from the sweep's name and the
// run index: common random numbers), so differences between points are not
// noise from different seeds. Errors (unknown key or variable, empty range,
// bad step, lists of unequal length in lockstep, unused variables) throw
// ScenarioError naming the file and line, before anything runs.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "scenario/scenario.h"

namespace waggle::scenario {

struct SweepVariable {
  std::string name;                 // "loss", "base" or a key like "comm.beta_send"
  std::vector<std::string> values;  // as text
  int line = 0;
};

struct SweepPoint {
  std::string id;  // "p000", "p001", ...
  std::vector<std::pair<std::string, std::string>> assignment;  // (variable, value)
  Scenario scenario;  // fully resolved and finalised
};

struct Sweep {
  std::string name;
  std::string source;  // the sweep file
  std::vector<SweepVariable> variables;
  bool lockstep = false;
  std::string plot_x;  // [sweep] plot: a numeric variable for the x axis of plots
  std::vector<SweepPoint> points;
  int runs = 0;  // replications per point (the same for every point)
};

// Reads and expands a sweep file; `overrides` (key=value) apply to every point
// after the sweep's own assignments. `reading` ("" = none) names a reading
// overlay (resolve_reading near the sweep file) applied to every point after
// its file and assignments, before the overrides. A sweep variable named
// `reading` (e.g. `reading = spec, text`) chooses the overlay per point
// instead. `reading` given with such a variable replaces it when it has one
// value (a study names its reading; points.csv shows the one used) and is an
// error when it lists several.
Sweep load_sweep(const std::string& path, const std::vector<std::string>& overrides = {},
                 const std::string& reading = "");

// True when the file has a [sweep] section.
bool is_sweep_file(const std::string& path);

// Expands "lo..hi step s" or a list into values (exposed for tests).
std::vector<std::string> expand_values(const std::string& text);

// Stable id of run `index` of point `point_id`: "p003_r012".
std::string run_id(const std::string& point_id, int index);

}  // namespace waggle::scenario
