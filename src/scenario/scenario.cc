#include "scenario/scenario.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <boost/program_options.hpp>

#include "core/text.h"
#include "core/time.h"
#include "net/channel.h"
#include "robots/controller.h"
#include "scenario/feasibility.h"
#include "world/distribution.h"

namespace waggle::scenario {

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

using IniLine = IniEntry;

std::vector<IniLine> read_ini(const std::string& path) { return read_ini_entries(path); }

}  // namespace

std::string excerpt(std::string_view text, std::size_t max) {
  std::string out = "'";
  const std::size_t n = std::min(text.size(), max);
  for (std::size_t k = 0; k < n; ++k) {
    const auto c = static_cast<unsigned char>(text[k]);
    if (c < 0x20 || c >= 0x7f || c == '\\') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  out += "'";
  if (text.size() > max) out += " (cut; " + std::to_string(text.size()) + " bytes)";
  return out;
}

// Reads the file through Boost.Program_Options (so the syntax is exactly its
// INI dialect), and maps each key to the line it came from for messages.
std::vector<IniEntry> read_ini_entries(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw ScenarioError(path + ": no such scenario file");
  if (fs::is_directory(st)) throw ScenarioError(path + ": is a folder, not a scenario file");
  if (!fs::is_regular_file(st)) throw ScenarioError(path + ": is not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxInputBytes) {
    throw ScenarioError(path + ": " + std::to_string(size) + " bytes is too large for a scenario file (at most " +
                        std::to_string(kMaxInputBytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  std::string raw;
  {
    std::stringstream text;
    text << in.rdbuf();
    raw = text.str();
  }
  if (raw.size() > kMaxInputBytes) {
    throw ScenarioError(path + ": too large for a scenario file (at most " + std::to_string(kMaxInputBytes) +
                        " bytes)");
  }
  if (raw.rfind("\xEF\xBB\xBF", 0) == 0) raw.erase(0, 3);  // a UTF-8 byte-order mark
  if (const auto nul = raw.find('\0'); nul != std::string::npos) {
    const auto line = 1 + std::count(raw.begin(), raw.begin() + static_cast<std::ptrdiff_t>(nul), '\n');
    throw ScenarioError(path + ":" + std::to_string(line) + ": holds a NUL byte (a binary file, not a scenario?)");
  }

  // Line numbers: po does not report them, so scan the same text.
  std::multimap<std::string, int> lines;
  {
    std::istringstream scan(raw);
    std::string line, section;
    std::map<std::string, int> first;
    for (int n = 1; std::getline(scan, line); ++n) {
      std::string s = core::trim(line);
      if (s.empty() || s[0] == '#' || s[0] == ';') continue;
      if (s.front() == '[' && s.back() == ']') {
        section = core::trim(s.substr(1, s.size() - 2));
        continue;
      }
      const auto eq = s.find('=');
      if (eq == std::string::npos) {
        throw ScenarioError(path + ":" + std::to_string(n) + ": expected 'key = value' or '[section]', got " +
                            excerpt(s));
      }
      const std::string key = core::trim(s.substr(0, eq));
      const std::string full = section.empty() ? key : section + "." + key;
      if (const auto [it, fresh] = first.emplace(full, n); !fresh) {
        throw ScenarioError(path + ":" + std::to_string(n) + ": " + excerpt(full) + " is given twice (first on line " +
                            std::to_string(it->second) + "); give each key once");
      }
      lines.emplace(full, n);
    }
  }

  po::options_description none;
  po::parsed_options parsed(&none);
  try {
    std::istringstream po_in(raw);
    parsed = po::parse_config_file(po_in, none, /*allow_unregistered=*/true);
  } catch (const po::error& e) {
    throw ScenarioError(path + ": " + excerpt(e.what(), 200));
  }
  std::vector<IniLine> out;
  for (const po::option& o : parsed.options) {
    const std::string value = o.value.empty() ? "" : o.value.front();
    const auto it = lines.find(o.string_key);
    out.push_back({o.string_key, value, it == lines.end() ? 0 : it->second});
  }
  return out;
}

namespace {

void load_into(Scenario& s, const std::string& path, std::set<std::string>& chain) {
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(path, ec);
  const std::string id = ec ? path : canon.string();
  if (!chain.insert(id).second) throw ScenarioError(path + ": scenario base files form a cycle");
  const std::vector<IniLine> entries = read_ini(path);
  s.inputs.push_back(path);
  // The base first, so this file's values override it.
  for (const IniLine& e : entries) {
    if (e.key == "scenario.base") {
      const fs::path base = fs::path(path).parent_path() / core::trim(e.value);
      if (core::trim(e.value).empty())
        throw ScenarioError(path + ":" + std::to_string(e.line) + ": scenario.base is empty");
      std::error_code base_ec;  // a name too long for the file system is "no such file", not a throw
      if (!fs::exists(base, base_ec)) {
        throw ScenarioError(path + ":" + std::to_string(e.line) + ": scenario.base: no such file " +
                            excerpt(base.string(), 200));
      }
      if (!fs::is_regular_file(base, base_ec)) {
        throw ScenarioError(path + ":" + std::to_string(e.line) + ": scenario.base: " + excerpt(base.string(), 200) +
                            " is not a regular file");
      }
      load_into(s, base.string(), chain);
    }
  }
  for (const IniLine& e : entries) {
    if (e.key == "scenario.base") continue;
    if (e.key.rfind("suite.", 0) == 0) {
      throw ScenarioError(path + ":" + std::to_string(e.line) + ": '" + e.key +
                          "' belongs in a suite file; a suite cannot be used as a scenario");
    }
    if (e.key.rfind("sweep.", 0) == 0) {
      throw ScenarioError(path + ":" + std::to_string(e.line) + ": '" + e.key +
                          "' declares a sweep variable; run this file with `waggle sweep`");
    }
    apply_key(s, e.key, e.value, path + ":" + std::to_string(e.line));
  }
}

}  // namespace

void apply_overrides(Scenario& s, const std::vector<Override>& overrides) {
  for (const Override& o : overrides) {
    const std::string& a = o.assignment;
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ScenarioError((o.where.empty() ? "--set" : o.where) + " " + excerpt(a) +
                          ": expected key=value (e.g. --set comm.beta_send=0.3)");
    }
    const std::string key = core::trim(a.substr(0, eq));
    apply_key(s, key, a.substr(eq + 1), o.where.empty() ? "--set " + key : o.where);
  }
}


Scenario load_scenario(const std::string& path) {
  Scenario s;
  s.source = path;
  std::set<std::string> chain;
  load_into(s, path, chain);
  if (s.name.empty()) s.name = fs::path(path).stem().string();
  return s;
}

namespace {

// Where the value behind a validation error came from. `field` is the name
// the check reports: a key ("arena.cell") or a group of keys ("arena.source"
// for arena.source_x0 ...; "arena" for the whole section). The first key of
// the group set last (the command line after the file, a file after its
// base) names the place; otherwise the file.
std::string where_of(const Scenario& s, const std::string& field) {
  if (const auto it = s.origin.find(field); it != s.origin.end()) return it->second.where;
  const Scenario::KeyOrigin* latest = nullptr;
  std::string key;
  // A group's check also reads keys outside its prefix: the nest and the
  // source must fit the arena, so a narrower arena is blamed when it was set
  // last, not the nest's own keys.
  static const std::map<std::string, std::vector<std::string>> also = {
      {"arena.nest", {"arena.width", "arena.height"}},
      {"arena.source", {"arena.width", "arena.height"}},
  };
  std::vector<std::string> prefixes = {field};
  if (const auto a = also.find(field); a != also.end())
    prefixes.insert(prefixes.end(), a->second.begin(), a->second.end());
  if (!field.empty()) {
    for (const auto& [name, o] : s.origin) {
      const std::string& n = name;  // a structured binding cannot be captured before C++20's clang 16
      if (std::none_of(prefixes.begin(), prefixes.end(), [&](const std::string& p) { return n.rfind(p, 0) == 0; }))
        continue;
      if (latest == nullptr || o.order > latest->order) {
        latest = &o;
        key = name;
      }
    }
  }
  if (latest != nullptr) {
    const bool named = latest->where.size() >= key.size() &&
                       latest->where.compare(latest->where.size() - key.size(), key.size(), key) == 0;
    return named ? latest->where : latest->where + " (" + key + ")";
  }
  return s.source.empty() ? s.name : s.source;
}

// `message` is "field: why", as ModelConfig::validate and check_feasible say it.
[[noreturn]] void fail_field(const Scenario& s, const std::string& message) {
  const auto colon = message.find(':');
  const std::string field = colon == std::string::npos ? std::string() : message.substr(0, colon);
  throw ScenarioError(where_of(s, field) + ": " + message);
}

// A capture file (output.pcap, output.trace) is a plain file name: every run
// writes its own copy inside its run folder.
void check_capture_name(const Scenario& s, const std::string& key, const std::string& name) {
  if (name.empty()) return;
  const auto bad = [&](const std::string& why) {
    throw ScenarioError(where_of(s, key) + ": " + key + ": " + excerpt(name, 100) + " " + why);
  };
  if (name.size() > 200) bad("is too long (at most 200 bytes)");
  if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos) {
    bad("must be a file name without folders: each run writes it in its own run folder");
  }
  if (name == "." || name == ".." || name[0] == '.') bad("must not start with '.'");
  for (char c : name) {
    if (static_cast<unsigned char>(c) < 0x20) bad("holds a control character");
  }
  for (const char* reserved : {"series.csv", "summary.json", "timing.json"}) {
    if (name == reserved) bad("is a file every run writes itself; choose another name");
  }
}

}  // namespace

void finalize(Scenario& s, FeasibilityMemo* memo) {
  try {
    s.model.validate();
    if (memo == nullptr || !memo->holds(s.model)) {
      check_feasible(s.model);
      if (memo != nullptr) memo->remember(s.model);
    }
  } catch (const std::invalid_argument& e) {
    fail_field(s, e.what());
  }
  const std::string name_where = where_of(s, "scenario.name");
  if (s.name.empty()) throw ScenarioError(name_where + ": scenario.name must not be empty");
  for (char c : s.name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) {
      throw ScenarioError(name_where + ": scenario.name " + excerpt(s.name) +
                          " may hold only letters, digits, '_', '-' and '.' (it names output folders)");
    }
  }
  if (s.name.front() == '.' || s.name.size() > 100) {
    throw ScenarioError(name_where + ": scenario.name " + excerpt(s.name) +
                        " must not start with '.' and must be at most 100 characters (it names an output folder)");
  }
  check_capture_name(s, "output.pcap", s.pcap_path);
  check_capture_name(s, "output.trace", s.trace_path);
  check_capture_name(s, "output.record", s.record_path);
  if (!s.pcap_path.empty() && s.pcap_path == s.trace_path) {
    throw ScenarioError(where_of(s, "output.trace") + ": output.trace: " + excerpt(s.trace_path) +
                        " is also output.pcap; give the two captures different names");
  }
  if (!s.record_path.empty() && (s.record_path == s.pcap_path || s.record_path == s.trace_path)) {
    throw ScenarioError(where_of(s, "output.record") + ": output.record: " + excerpt(s.record_path) +
                        " is also output." + (s.record_path == s.pcap_path ? "pcap" : "trace") +
                        "; give the captures different names");
  }
  (void)belief_robots(s);
  // The channel spec is parsed now, so a typo is reported before any run starts.
  try {
    net::ChannelDefaults defaults;
    defaults.range_m = s.model.channel.range_m;
    defaults.latency = core::Time::ms(s.model.run.tick_ms);
    (void)net::parse_channel(s.model.channel.effective_spec(), defaults);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(where_of(s, "channel.spec") + ": channel.spec: " + e.what());
  }
}

void check_belief_robots(const std::vector<int>& ids, int robots, bool remembers) {
  if (ids.empty()) return;
  if (!remembers) {
    throw std::invalid_argument("the controller keeps no beliefs (crw remembers nothing): there is no belief grid to "
                                "record for robot " + std::to_string(ids.front()) + "; give -1");
  }
  std::set<int> seen;
  for (int id : ids) {
    if (id < 0 || id >= robots) {
      throw std::invalid_argument("robot " + std::to_string(id) + " does not exist (robots.count = " +
                                  std::to_string(robots) + ", ids 0.." + std::to_string(robots - 1) + ")");
    }
    if (!seen.insert(id).second) throw std::invalid_argument("robot " + std::to_string(id) + " is listed twice");
  }
}

std::vector<int> parse_belief_robots(std::string_view text, int robots, bool remembers) {
  const std::string t = core::trim(std::string(text));
  std::vector<int> ids;
  if (t.empty() || t == "-1") return ids;
  if (t == "all") {
    for (int i = 0; i < robots; ++i) ids.push_back(i);
  } else {
    std::size_t at = 0;
    while (at <= t.size()) {
      const std::size_t comma = std::min(t.find(',', at), t.size());
      const std::string word = core::trim(t.substr(at, comma - at));
      const bool digits = !word.empty() && word.size() <= 9 && word.find_first_not_of("0123456789") == std::string::npos;
      if (!digits) {
        throw std::invalid_argument(excerpt(word.empty() ? t : word) +
                                    " is not a robot id (give ids separated by commas, 'all', or -1 for none)");
      }
      ids.push_back(std::stoi(word));
      at = comma + 1;
    }
  }
  check_belief_robots(ids, robots, remembers);
  return ids;
}

std::vector<int> belief_robots(const Scenario& s) {
  try {
    return parse_belief_robots(s.record_beliefs, s.model.robots.count,
                               robots::controller_named(s.model.comm.controller).remembers());
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(where_of(s, "output.record_beliefs") + ": output.record_beliefs: " + e.what());
  }
}

std::vector<std::string> suite_members(const std::string& path) {
  const std::vector<IniLine> entries = read_ini(path);
  std::vector<std::string> out;
  bool is_suite = false;
  for (const IniLine& e : entries) {
    if (e.key != "suite.scenarios") continue;
    is_suite = true;
    std::istringstream words(e.value);
    std::string w;
    while (words >> w) {
      const fs::path member = fs::path(path).parent_path() / w;
      std::error_code ec;
      if (!fs::exists(member, ec)) {
        throw ScenarioError(path + ":" + std::to_string(e.line) + ": suite.scenarios: no such file '" +
                            member.string() + "'");
      }
      out.push_back(member.string());
    }
  }
  if (is_suite && out.empty()) throw ScenarioError(path + ": suite.scenarios lists no scenario");
  for (const IniLine& e : entries) {
    if (is_suite && e.key.rfind("suite.", 0) != 0) {
      throw ScenarioError(path + ":" + std::to_string(e.line) + ": a suite file holds only [suite] keys, got '" +
                          e.key + "'");
    }
    if (e.key.rfind("suite.", 0) == 0 && e.key != "suite.scenarios") {
      throw ScenarioError(path + ":" + std::to_string(e.line) + ": unknown key '" + e.key +
                          "' (a suite has only suite.scenarios)");
    }
  }
  return out;
}

std::string to_ini(const Scenario& in, IniPurpose purpose) {
  static const Scenario defaults;
  // A fingerprint names the channel that is simulated, not how it was
  // spelled: channel.occlusion = bodies over 'ideal' prints as the spec
  // 'occlude | ideal' (so runs journalled under either spelling resume).
  Scenario canonical;
  const Scenario* src = &in;
  if (purpose == IniPurpose::kFingerprint && in.model.channel.occlusion != Occlusion::kNone) {
    canonical = in;
    canonical.model.channel.spec = in.model.channel.effective_spec();
    canonical.model.channel.occlusion = Occlusion::kNone;
    src = &canonical;
  }
  const Scenario& s = *src;
  std::ostringstream os;
  std::string section;
  for (const KeySpec& k : key_table()) {
    if (k.name == "scenario.base") continue;
    if (purpose == IniPurpose::kFingerprint && !k.in_fingerprint) continue;
    if (purpose == IniPurpose::kFingerprint && k.fingerprint_omits && k.get(s) == *k.fingerprint_omits) continue;
    const auto dot = k.name.find('.');
    const std::string sec = k.name.substr(0, dot);
    if (sec != section) {
      os << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    os << k.name.substr(dot + 1) << " = " << k.get(s) << "\n";
  }
  return os.str();
}

}  // namespace waggle::scenario
