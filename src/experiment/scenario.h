#pragma once
// Scenario files: INI read with Boost.Program_Options, keys grouped by section
// ([arena], [robots], [memory], [comm], [channel], [run], [output]). A file may
// name a base file (`[scenario] base = base.ini`, relative to itself) whose
// values it overrides; the command line (`--set section.key=value`) overrides
// both. Every key, its default, unit and meaning is in key_table().
//
// Errors (unknown key, bad value, value out of range, missing file, a base
// cycle) throw ScenarioError naming the key, the file and the line, before
// anything runs.

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiment/config.h"

namespace waggle::experiment {

struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What a scenario adds around the model: a name, how many replications, where
// outputs go.
struct Scenario {
  std::string name;         // [scenario] name; defaults to the file's stem
  std::string description;  // [scenario] description
  std::string source;       // the file it was read from ("" if built in code)
  ModelConfig model;
  int runs = 50;            // [run] runs
  // Replication seeds derive from (run.seed, seed_name, index); empty means
  // `name`. Sweep points share their sweep's seed_name (common random numbers).
  std::string seed_name;
  std::string pcap_path;    // [output] pcap: per-run pcap file name ("" = none)
  std::string trace_path;   // [output] trace: per-run link trace CSV name ("" = none)
  // Every file read to build this scenario (the file itself and its bases).
  std::vector<std::string> inputs;
};

struct KeySpec {
  std::string name;   // "section.key"
  std::string unit;   // "m", "m/s", "ticks", "" ...
  std::string help;   // one line
  // Parses `value` into the scenario; throws std::invalid_argument with the reason.
  std::function<void(Scenario&, const std::string& value)> set;
  // The current value, printed as a scenario file would hold it.
  std::function<std::string(const Scenario&)> get;
};

// One "key = value" line of an INI file, section-qualified ("comm.beta_send"),
// with its line number (1-based) for messages.
struct IniEntry {
  std::string key;
  std::string value;
  int line = 0;
};
// Reads an INI file through Boost.Program_Options; throws ScenarioError.
std::vector<IniEntry> read_ini_entries(const std::string& path);

// Every key, in file order of sections. The defaults are those of a
// default-constructed Scenario.
const std::vector<KeySpec>& key_table();

// Sets one key from text; `where` ("file:line" or "--set") prefixes errors.
void apply_key(Scenario& s, const std::string& key, const std::string& value, const std::string& where);

// Applies "key=value" overrides in order.
void apply_overrides(Scenario& s, const std::vector<std::string>& assignments);

// Reads a scenario file (following its base chain). Does not validate the
// cross-field constraints; call finalize() after overrides.
Scenario load_scenario(const std::string& path);

// Validates the whole model (ModelConfig::validate) and the scenario fields;
// throws ScenarioError naming the scenario's file.
void finalize(Scenario& s);

// A suite file ([suite] scenarios = a.ini b.ini ...) lists scenario files,
// relative to itself. Returns the listed paths, or an empty list when `path`
// is a plain scenario file.
std::vector<std::string> suite_members(const std::string& path);

// The scenario written back as INI text: every key with its resolved value.
std::string to_ini(const Scenario& s);

}  // namespace waggle::experiment
