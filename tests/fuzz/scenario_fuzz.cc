// Fuzz target: the scenario reader (experiment::load_scenario, apply_overrides
// and finalize, src/experiment/scenario.h).
//
// The input is a scenario file (see fuzz_files.h for the format and where base
// files resolve). Bad input must end in ScenarioError; any other exception, a
// crash, a hang or a sanitizer report is a bug. A scenario that loads must
// write back (to_ini) to a file that loads to the same scenario.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "experiment/scenario.h"
#include "fuzz_files.h"

namespace {

// apply_overrides takes its items as a type built from "key=value" text.
template <class T>
void apply_all(waggle::experiment::Scenario& s, const std::vector<std::string>& assignments,
               void (*apply)(waggle::experiment::Scenario&, const std::vector<T>&)) {
  apply(s, std::vector<T>(assignments.begin(), assignments.end()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace waggle;
  const fuzz::Scratch& scratch = fuzz::Scratch::get();
  const fuzz::Input in = fuzz::split_input(data, size);
  const std::string path = scratch.write("fuzz.ini", in.file);

  try {
    (void)experiment::suite_members(path);
  } catch (const experiment::ScenarioError&) {
  }

  experiment::Scenario s;
  try {
    s = experiment::load_scenario(path);
    apply_all(s, in.overrides, &experiment::apply_overrides);
    experiment::finalize(s);
  } catch (const experiment::ScenarioError&) {
    return 0;  // the expected outcome for bad input
  }

  // The resolved scenario, written back, reads the same.
  const std::string ini = experiment::to_ini(s);
  const std::string again_path = scratch.write("resolved.ini", ini);
  experiment::Scenario again;
  try {
    again = experiment::load_scenario(again_path);
    experiment::finalize(again);
  } catch (const experiment::ScenarioError& e) {
    fuzz::fail("to_ini output loads", ini + "\n" + e.what());
  }
  if (experiment::to_ini(again) != ini) {
    fuzz::fail("to_ini round trip", ini + "\n---\n" + experiment::to_ini(again));
  }
  return 0;
}
