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
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "scenario/config.h"

namespace waggle::scenario {

struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What a scenario adds around the model: a name, how many replications, where
// outputs go.
struct Scenario {
  std::string name;         // [scenario] name; defaults to the file's stem
  std::string description;  // [scenario] description
  std::string source;       // the file it was read from ("" if built in code)
  // [scenario] reading: the reading this scenario runs under when the command
  // names none (base.ini: text); "" and "spec" apply no overlay. After
  // apply_run_reading(), the reading it ran under.
  std::string reading;
  ModelConfig model;
  int runs = 50;            // [run] runs
  // Replication seeds derive from (run.seed, seed_name, index); empty means
  // `name`. Sweep points share their sweep's seed_name (common random numbers).
  std::string seed_name;
  std::string pcap_path;    // [output] pcap: per-run pcap file name ("" = none)
  std::string trace_path;   // [output] trace: per-run link trace CSV name ("" = none)
  std::string record_path;  // [output] record: per-run recording name ("" = none)
  int record_every = 5;     // [output] record_every: ticks between recorded frames
  // [output] record_beliefs: the robots whose beliefs are recorded: ids
  // separated by commas, "all", or -1 (none); belief_robots() reads it.
  std::string record_beliefs = "-1";
  // Where each key set so far got its value: "file.ini:12", "--set comm.beta_send",
  // "--channel". Keys left at their defaults are absent. Errors found by
  // finalize() name this place.
  struct KeyOrigin {
    std::string where;
    std::uint64_t order = 0;  // later settings have higher numbers
  };
  std::map<std::string, KeyOrigin> origin;
  std::uint64_t settings = 0;  // keys set so far (orders origin)
  // Every file read to build this scenario (the file itself and its bases).
  std::vector<std::string> inputs;
};

// One command-line override: "key=value", and what the user typed it as
// ("--channel", "--seed"); empty `where` means "--set key".
struct Override {
  Override(std::string a) : assignment(std::move(a)) {}  // NOLINT: implicit from "key=value"
  Override(const char* a) : assignment(a) {}              // NOLINT
  Override(std::string a, std::string w) : assignment(std::move(a)), where(std::move(w)) {}
  std::string assignment;
  std::string where;
};

struct KeySpec {
  std::string name;   // "section.key"
  std::string unit;   // "m", "m/s", "ticks", "" ...
  std::string help;   // one line
  // Parses `value` into the scenario; throws std::invalid_argument with the reason.
  std::function<void(Scenario&, const std::string& value)> set;
  // The current value, printed as a scenario file would hold it.
  std::function<std::string(const Scenario&)> get;
  // For keys added after run fingerprints were fixed: the value that the
  // model had before the key existed. At that value the key is left out of
  // the fingerprint (to_ini's kFingerprint), so adding such a key keeps every
  // journalled run and sweep manifest valid, and a fingerprint without the
  // key keeps meaning that value even after the key's default changes
  // (run.math: fingerprints without it are libm runs, its default portable).
  std::optional<std::string> fingerprint_omits = std::nullopt;
  // False for keys that never change a result (run.threads): never in a
  // fingerprint, so a run journalled at one setting resumes at another.
  bool in_fingerprint = true;
  // A number key's range, the one place it is declared: `set` refuses a value
  // outside it, and the model's own checks (ModelConfig::validate and the
  // settings of each module it calls) refuse the same values when they are
  // assigned directly (`assign`, no check), which Keys.EveryRangeIsTheModels
  // holds for every key. Unset for keys that are not numbers.
  struct Range {
    double lo = 0.0;
    double hi = 0.0;
    bool lo_open = false;  // lo itself is refused
    bool integer = false;
    bool hi_open = false;  // hi itself is refused
  };
  std::optional<Range> range = std::nullopt;
  std::function<void(Scenario&, double)> assign = nullptr;
};

// One "key = value" line of an INI file, section-qualified ("comm.beta_send"),
// with its line number (1-based) for messages.
struct IniEntry {
  std::string key;
  std::string value;
  int line = 0;
};
// Reads an INI file through Boost.Program_Options; throws ScenarioError for a
// path that is not a regular file, a file over kMaxInputBytes, a NUL byte, a
// line that is not `key = value` or `[section]`, or a key given twice. A UTF-8
// byte-order mark at the start is skipped.
std::vector<IniEntry> read_ini_entries(const std::string& path);
inline constexpr std::size_t kMaxInputBytes = 1 << 20;

// `text` for an error message: quoted, control and non-ASCII bytes escaped as
// \xNN, cut after `max` bytes with the full length noted.
std::string excerpt(std::string_view text, std::size_t max = 64);

// Every key, in file order of sections. The defaults are those of a
// default-constructed Scenario.
const std::vector<KeySpec>& key_table();

// Sets one key from text; `where` ("file:line" or "--set") prefixes errors.
void apply_key(Scenario& s, const std::string& key, const std::string& value, const std::string& where);

// Applies "key=value" overrides in order. scenario.base cannot be overridden
// (the base is read before the file's own values; name it in the file).
void apply_overrides(Scenario& s, const std::vector<Override>& overrides);

// Reads a scenario file (following its base chain). Does not validate the
// cross-field constraints; call finalize() after overrides.
Scenario load_scenario(const std::string& path);

// Validates everything that can be known before a run starts: the model's
// ranges (ModelConfig::validate), what the world and radio constructors would
// refuse (check_feasible in scenario/feasibility.h: whole cells, enough source cells, room
// to place the robots, run length), the channel spec, the scenario name and
// the capture file names. Throws ScenarioError naming the file and line (or
// command-line option) that set the offending key.
//
// `memo` (for many scenarios in a row, such as a sweep's points): the world
// that check_feasible last accepted; a scenario with the same world (arena,
// robot count, size and start region, run length and seed) skips building
// it again.
struct FeasibilityMemo;
void finalize(Scenario& s, FeasibilityMemo* memo = nullptr);

// output.record_beliefs's robots, in the order given: "-1" or "" none,
// "all" every robot, else robot ids separated by commas ("0" or "0,5,7").
// Throws std::invalid_argument saying what is wrong: a word that is not an
// id, an id out of 0..robots-1, an id given twice, or any robot when the
// controller keeps no beliefs (`remembers` false: crw remembers nothing).
std::vector<int> parse_belief_robots(std::string_view text, int robots, bool remembers);
// The same checks on ids already parsed (the recorder's).
void check_belief_robots(const std::vector<int>& ids, int robots, bool remembers);
// `s`'s output.record_beliefs parsed against its robots and controller;
// throws ScenarioError naming the key's place and the reason.
std::vector<int> belief_robots(const Scenario& s);

struct FeasibilityMemo {
  bool known = false;
  world::ArenaParams arena;
  int count = 0;
  double radius_m = 0, start_x0_m = 0, start_x1_m = 0, start_y0_m = 0, start_y1_m = 0;
  std::int64_t ticks = 0, tick_ms = 0;
  std::uint64_t seed = 0;
  // Whether `c` has the world remembered (everything check_feasible reads).
  bool holds(const ModelConfig& c) const {
    return known && c.arena == arena && c.robots.count == count && c.robots.radius_m == radius_m &&
           c.robots.start_x0_m == start_x0_m && c.robots.start_x1_m == start_x1_m &&
           c.robots.start_y0_m == start_y0_m && c.robots.start_y1_m == start_y1_m && c.run.ticks == ticks &&
           c.run.tick_ms == tick_ms && c.run.seed == seed;
  }
  void remember(const ModelConfig& c) {
    known = true;
    arena = c.arena;
    count = c.robots.count;
    radius_m = c.robots.radius_m;
    start_x0_m = c.robots.start_x0_m;
    start_x1_m = c.robots.start_x1_m;
    start_y0_m = c.robots.start_y0_m;
    start_y1_m = c.robots.start_y1_m;
    ticks = c.run.ticks;
    tick_ms = c.run.tick_ms;
    seed = c.run.seed;
  }
};

// A suite file ([suite] scenarios = a.ini b.ini ...) lists scenario files,
// relative to itself. Returns the listed paths, or an empty list when `path`
// is a plain scenario file.
std::vector<std::string> suite_members(const std::string& path);

// The scenario written back as INI text: every key with its resolved value.
// kFingerprint leaves out the keys that hold their fingerprint_omits value
// (what the model did before the key existed), and writes the channel as simulated:
// channel.occlusion folded into channel.spec (ChannelConfig::effective_spec).
enum class IniPurpose { kFile, kFingerprint };
std::string to_ini(const Scenario& s, IniPurpose purpose = IniPurpose::kFile);

// A reading (scenarios/readings/NAME.ini): an INI overlay of keys that says how
// the paper is read, applied to every scenario after its file (and base chain)
// and before command-line overrides. A section `[memory]` applies to every
// scenario; a section `[comm:rcs]` or `[comm:utility,fordyca]` (a section, a
// colon, comm.controller names) applies only to scenarios whose controller is
// one of those. The controller a condition tests is the scenario's after the
// command-line overrides and before the overlay, so `[comm:utility] controller
// = fordyca` turns the utility conditions into fordyca ones. scenario.* keys are
// refused, and comm.controller only in a conditional section.
struct Reading {
  struct Entry {
    std::string key;    // "comm.min_tau"
    std::string value;
    std::string where;  // "scenarios/readings/fordyca.ini:12"
    std::vector<std::string> only;  // controller names; empty: every scenario
  };
  std::string name;  // the file's stem
  std::string path;
  std::vector<Entry> entries;
};

// Reads and checks an overlay: every key and value is tried on a default
// scenario, so a typo in a section that applies to no scenario of this run is
// still reported. Throws ScenarioError naming the file and line.
Reading load_reading(const std::string& path);

// The overlay file for `--reading NAME`: NAME itself when it holds a '/' or
// ends in ".ini"; otherwise readings/NAME.ini in the folder of `near` (a
// scenario file) or any folder above it, then scenarios/readings/NAME.ini from
// the current folder. Throws ScenarioError listing the readings found.
std::string resolve_reading(const std::string& name, const std::string& near);

// Applies the entries that hold for `controller` (see Reading) to `s`, with the
// overlay's file and line as their origin, and lists the file in s.inputs.
void apply_reading(Scenario& s, const Reading& r, const std::string& controller);

// Readings already read, by file: the conditions of one command share them.
using ReadingCache = std::map<std::string, Reading>;

// Puts a loaded scenario under its reading and then applies `overrides`
// (--set and its shorthands), leaving s.reading the name it ran under:
// - `chosen` (--reading, a sweep's `reading` variable), when not null, is laid
//   over everything the files set, as apply_reading does;
// - otherwise the scenario's own `[scenario] reading` (base.ini names text)
//   sets defaults beneath the condition: its keys replace only values that
//   come from the file naming the reading or the files below it (its bases)
//   or from no file at all; a value a file above it, a sweep or --set gives
//   stays. So base.ini plus its reading are the defaults every condition
//   file starts from, and a condition that sets a key itself keeps it.
// Throws ScenarioError naming where a bad reading name came from.
void apply_run_reading(Scenario& s, const Reading* chosen, const std::vector<Override>& overrides,
                       ReadingCache& cache);

}  // namespace waggle::scenario
