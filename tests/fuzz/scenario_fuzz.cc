// Fuzz target: the scenario reader (scenario::load_scenario, apply_overrides
// and finalize, src/scenario/scenario.h).
//
// The input is a scenario file (see fuzz_files.h for the format and where base
// files resolve). Bad input must end in ScenarioError; any other exception, a
// crash, a hang or a sanitizer report is a bug. A scenario that loads must
// write back (to_ini) to a file that loads to the same scenario.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_files.h"
#include "scenario/scenario.h"

namespace {

// apply_overrides takes its items as a type built from "key=value" text.
template <class T>
void apply_all(waggle::scenario::Scenario& s, const std::vector<std::string>& assignments,
               void (*apply)(waggle::scenario::Scenario&, const std::vector<T>&)) {
  apply(s, std::vector<T>(assignments.begin(), assignments.end()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace waggle;
  const fuzz::Scratch& scratch = fuzz::Scratch::get();
  const fuzz::Input in = fuzz::split_input(data, size);
  const std::string path = scratch.write("fuzz.ini", in.file);

  try {
    (void)scenario::suite_members(path);
  } catch (const scenario::ScenarioError&) {
  }

  scenario::Scenario s;
  try {
    s = scenario::load_scenario(path);
    apply_all(s, in.overrides, &scenario::apply_overrides);
    scenario::finalize(s);
  } catch (const scenario::ScenarioError&) {
    return 0;  // the expected outcome for bad input
  }

  // The resolved scenario, written back, reads the same.
  const std::string ini = scenario::to_ini(s);
  const std::string again_path = scratch.write("resolved.ini", ini);
  scenario::Scenario again;
  try {
    again = scenario::load_scenario(again_path);
    scenario::finalize(again);
  } catch (const scenario::ScenarioError& e) {
    fuzz::fail("to_ini output loads", ini + "\n" + e.what());
  }
  if (scenario::to_ini(again) != ini) {
    fuzz::fail("to_ini round trip", ini + "\n---\n" + scenario::to_ini(again));
  }
  return 0;
}
