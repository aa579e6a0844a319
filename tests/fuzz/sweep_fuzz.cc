// Fuzz target: the sweep reader (scenario::load_sweep and expand_values,
// src/scenario/sweep.h).
//
// The input is a sweep file (see fuzz_files.h for the format and where base
// files resolve). Bad input must end in ScenarioError (std::invalid_argument
// from expand_values); anything else escaping, a crash, a hang or a sanitizer
// report is a bug. A sweep that loads must have consistent points.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "core/text.h"
#include "experiment/output.h"
#include "fuzz_files.h"
#include "scenario/sweep.h"

namespace {

// expand_values on one line: a non-empty list of non-blank items.
void expand_line(std::string_view line) {
  std::vector<std::string> values;
  try {
    values = waggle::scenario::expand_values(std::string(line));
  } catch (const std::invalid_argument&) {
    return;
  }
  if (values.empty()) waggle::fuzz::fail("expand_values gives values", std::string(line));
  for (const std::string& v : values) {
    if (waggle::core::trim(v).empty()) waggle::fuzz::fail("expand_values gives no blank item", std::string(line));
  }
}

// load_sweep takes its overrides as a type built from "key=value" text, and
// a reading name ("" = none).
template <class T>
waggle::scenario::Sweep load_with(const std::string& path, const std::vector<std::string>& assignments,
                                    waggle::scenario::Sweep (*load)(const std::string&, const std::vector<T>&,
                                                                      const std::string&)) {
  return load(path, std::vector<T>(assignments.begin(), assignments.end()), "");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace waggle;
  const fuzz::Scratch& scratch = fuzz::Scratch::get();
  const fuzz::Input in = fuzz::split_input(data, size);

  // Each line's value (after '=' if any) as a list or range.
  std::string_view rest = in.file;
  while (!rest.empty()) {
    const auto nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    const auto eq = line.find('=');
    if (eq != std::string_view::npos) line.remove_prefix(eq + 1);
    expand_line(line);
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }

  const std::string path = scratch.write("fuzz.ini", in.file);
  scenario::Sweep sw;
  try {
    sw = load_with(path, in.overrides, &scenario::load_sweep);
  } catch (const scenario::ScenarioError&) {
    return 0;  // the expected outcome for bad input
  }

  if (sw.variables.empty() || sw.points.empty()) fuzz::fail("a sweep has variables and points", std::string(in.file));
  for (std::size_t p = 0; p < sw.points.size(); ++p) {
    const scenario::SweepPoint& pt = sw.points[p];
    char id[32];
    std::snprintf(id, sizeof id, "p%03zu", p);
    if (pt.id != id) fuzz::fail("point ids count up from p000", pt.id);
    if (pt.assignment.size() != sw.variables.size()) fuzz::fail("a point assigns every variable", pt.id);
    if (pt.scenario.name != sw.name + "." + pt.id)
      fuzz::fail("a point's scenario is named sweep.point", pt.scenario.name);
    if (pt.scenario.runs != sw.runs) fuzz::fail("every point has the sweep's runs", pt.id);
    if (pt.scenario.seed_name != sw.name) fuzz::fail("every point shares the sweep's seeds", pt.id);
  }
  return 0;
}
