#include "scenario/sweep.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "core/number.h"
#include "core/text.h"

namespace waggle::scenario {

namespace fs = std::filesystem;

namespace {

bool parse_number(const std::string& t, double& out) {
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && errno != ERANGE && std::isfinite(out);
}

// Splits on commas outside parentheses and quotes; strips quotes.
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::string cur;
  int depth = 0;
  char quote = 0;
  bool quoted_item = false;
  for (char c : text) {
    if (quote != 0) {
      if (c == quote) quote = 0;
      else cur += c;
      continue;
    }
    if (c == '\'' || c == '"') {
      quote = c;
      quoted_item = true;
      continue;
    }
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (c == ',' && depth == 0) {
      items.push_back(quoted_item ? cur : core::trim(cur));
      cur.clear();
      quoted_item = false;
      continue;
    }
    cur += c;
  }
  if (quote != 0) throw std::invalid_argument("unterminated quote in list");
  if (depth != 0) throw std::invalid_argument("unbalanced parentheses in list");
  items.push_back(quoted_item ? cur : core::trim(cur));
  for (const std::string& it : items) {
    if (core::trim(it).empty()) throw std::invalid_argument("empty item in list '" + core::trim(text) + "'");
  }
  return items;
}

std::string substitute(const std::string& value, const std::vector<std::pair<std::string, std::string>>& vars,
                       std::set<std::string>& used, const std::string& where) {
  std::string out;
  std::size_t i = 0;
  while (i < value.size()) {
    const std::size_t open = value.find("${", i);
    if (open == std::string::npos) {
      out += value.substr(i);
      break;
    }
    out += value.substr(i, open - i);
    const std::size_t close = value.find('}', open);
    if (close == std::string::npos) throw ScenarioError(where + ": unterminated '${' in '" + value + "'");
    const std::string name = core::trim(value.substr(open + 2, close - open - 2));
    bool found = false;
    for (const auto& [n, v] : vars) {
      if (n == name) {
        out += v;
        used.insert(n);
        found = true;
        break;
      }
    }
    if (!found) throw ScenarioError(where + ": unknown sweep variable '${" + name + "}'");
    i = close + 1;
  }
  return out;
}

}  // namespace

std::vector<std::string> expand_values(const std::string& text) {
  const std::string t = core::trim(text);
  if (t.empty()) throw std::invalid_argument("no values");
  // Range form: lo..hi step s
  const std::size_t dots = t.find("..");
  if (dots != std::string::npos && t.find('(') == std::string::npos && t.find(',') == std::string::npos) {
    const std::string lo_s = core::trim(t.substr(0, dots));
    std::string rest = core::trim(t.substr(dots + 2));
    std::string hi_s = rest, step_s = "1";
    const std::size_t st = rest.find("step");
    if (st != std::string::npos) {
      hi_s = core::trim(rest.substr(0, st));
      step_s = core::trim(rest.substr(st + 4));
    }
    double lo, hi, step;
    if (!parse_number(lo_s, lo)) throw std::invalid_argument("range start '" + lo_s + "' is not a number");
    if (!parse_number(hi_s, hi)) throw std::invalid_argument("range end '" + hi_s + "' is not a number");
    if (!parse_number(step_s, step)) throw std::invalid_argument("range step '" + step_s + "' is not a number");
    if (!(step > 0)) throw std::invalid_argument("range step must be > 0, got " + step_s);
    if (hi < lo) throw std::invalid_argument("empty range " + t + " (end below start)");
    const double n = std::floor((hi - lo) / step + 1e-9);
    if (n > 100'000) throw std::invalid_argument("range " + t + " has more than 100000 values");
    std::vector<std::string> out;
    for (long k = 0; k <= static_cast<long>(n); ++k) {
      // lo + k * step, rounded to 12 significant digits so 0.1 steps print as 0.3, not 0.30000000000000004.
      double v = lo + static_cast<double>(k) * step;
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.12g", v);
      v = std::strtod(buf, nullptr);
      out.push_back(core::format_number(v));
    }
    return out;
  }
  return split_list(t);
}

std::string run_id(const std::string& point_id, int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "_r%03d", index);
  return point_id + buf;
}

bool is_sweep_file(const std::string& path) {
  for (const IniEntry& e : read_ini_entries(path)) {
    if (e.key.rfind("sweep.", 0) == 0) return true;
  }
  return false;
}

namespace {

// What a sweep file holds beside its variables: its base file and the keys
// applied to every point.
struct SweepFileKeys {
  std::string base_file;
  int base_line = 0;
  std::vector<IniEntry> body;  // the file's own keys, applied to every point
};

// Reads the file's [sweep] section into sw (variables, mode, plot) and
// returns the rest.
SweepFileKeys read_sweep_keys(const std::string& path, Sweep& sw) {
  const std::vector<IniEntry> entries = read_ini_entries(path);
  SweepFileKeys keys;
  std::string& base_file = keys.base_file;
  int& base_line = keys.base_line;
  int plot_line = 0;
  std::vector<IniEntry>& body = keys.body;
  for (const IniEntry& e : entries) {
    const std::string where = path + ":" + std::to_string(e.line);
    if (e.key == "sweep.mode") {
      const std::string m = core::trim(e.value);
      if (m == "grid") sw.lockstep = false;
      else if (m == "lockstep") sw.lockstep = true;
      else throw ScenarioError(where + ": sweep.mode: '" + m + "' is not one of: grid, lockstep");
    } else if (e.key == "sweep.plot") {
      sw.plot_x = core::trim(e.value);
      plot_line = e.line;
    } else if (e.key.rfind("sweep.", 0) == 0) {
      SweepVariable v;
      v.name = e.key.substr(6);
      v.line = e.line;
      if (v.name.find('.') != std::string::npos) {
        bool known = false;
        for (const KeySpec& k : key_table()) known |= k.name == v.name;
        if (!known) throw ScenarioError(where + ": sweep variable '" + v.name + "' is not a scenario key");
      }
      try {
        v.values = expand_values(e.value);
      } catch (const std::invalid_argument& err) {
        throw ScenarioError(where + ": " + e.key + ": " + err.what());
      }
      for (const auto& other : sw.variables) {
        if (other.name == v.name) throw ScenarioError(where + ": sweep variable '" + v.name + "' declared twice");
      }
      sw.variables.push_back(std::move(v));
    } else if (e.key == "scenario.base") {
      base_file = core::trim(e.value);
      base_line = e.line;
    } else if (e.key.rfind("suite.", 0) == 0) {
      throw ScenarioError(where + ": a sweep file cannot hold suite keys");
    } else {
      body.push_back(e);
    }
  }
  if (sw.variables.empty()) throw ScenarioError(path + ": no [sweep] variables declared");
  if (!sw.plot_x.empty()) {
    bool known = false;
    for (const auto& v : sw.variables) known |= v.name == sw.plot_x;
    if (!known) {
      throw ScenarioError(path + ":" + std::to_string(plot_line) + ": sweep.plot: '" + sw.plot_x +
                          "' is not a sweep variable");
    }
  }

  return keys;
}

// The points as indices into each variable's values: every combination
// (grid), or the k-th value of each (lockstep).
std::vector<std::vector<std::size_t>> sweep_combinations(const Sweep& sw, const std::string& path) {
  std::vector<std::vector<std::size_t>> combos;
  if (sw.lockstep) {
    const std::size_t n = sw.variables.front().values.size();
    for (const auto& v : sw.variables) {
      if (v.values.size() != n) {
        throw ScenarioError(path + ":" + std::to_string(v.line) +
                            ": sweep.mode = lockstep needs lists of equal length; '" + v.name + "' has " +
                            std::to_string(v.values.size()) + " values, '" + sw.variables.front().name + "' has " +
                            std::to_string(n));
      }
    }
    for (std::size_t k = 0; k < n; ++k) combos.emplace_back(sw.variables.size(), k);
  } else {
    std::size_t total = 1;
    for (const auto& v : sw.variables) {
      total *= v.values.size();
      if (total > 100'000) throw ScenarioError(path + ": the sweep grid has more than 100000 points");
    }
    for (std::size_t k = 0; k < total; ++k) {
      std::vector<std::size_t> idx(sw.variables.size());
      std::size_t rest = k;
      for (std::size_t j = sw.variables.size(); j-- > 0;) {
        idx[j] = rest % sw.variables[j].values.size();
        rest /= sw.variables[j].values.size();
      }
      combos.push_back(idx);
    }
  }

  return combos;
}

// --reading replaces a file's one-valued `reading` variable (a study file
// names the reading its results were made under; --reading spec reruns it
// another way, and points.csv says which); it cannot replace a list. Without
// such a variable, the reading laid over every point.
std::optional<Reading> command_line_reading(Sweep& sw, const std::string& reading, const std::string& path) {
  if (reading.empty()) return std::nullopt;
  bool replaced = false;
  for (SweepVariable& v : sw.variables) {
    if (v.name != "reading") continue;
    if (v.values.size() != 1) {
      throw ScenarioError(path + ":" + std::to_string(v.line) + ": the sweep variable 'reading' lists " +
                          std::to_string(v.values.size()) + " readings and --reading chooses one; give one of them");
    }
    v.values.front() = reading;
    replaced = true;
  }
  if (replaced) return std::nullopt;
  return load_reading(resolve_reading(reading, path));
}

}  // namespace

Sweep load_sweep(const std::string& path, const std::vector<std::string>& overrides, const std::string& reading) {
  Sweep sw;
  sw.source = path;
  const SweepFileKeys keys = read_sweep_keys(path, sw);
  const std::string& base_file = keys.base_file;
  const int base_line = keys.base_line;
  const std::vector<IniEntry>& body = keys.body;
  const std::vector<std::vector<std::size_t>> combos = sweep_combinations(sw, path);

  const std::optional<Reading> fixed_reading = command_line_reading(sw, reading, path);
  std::map<std::string, Reading> point_readings;  // by the variable's value
  ReadingCache named_readings;  // those the points' files name (`[scenario] reading`)
  // Each base file (and its chain) is read once: every point of a sweep
  // usually shares one, and the files do not change while the sweep loads.
  std::map<std::string, Scenario> bases;  // by path

  std::set<std::string> used;
  FeasibilityMemo feasible;  // points mostly share their world: build it once
  for (std::size_t p = 0; p < combos.size(); ++p) {
    SweepPoint pt;
    char id[32];
    std::snprintf(id, sizeof id, "p%03zu", p);
    pt.id = id;
    std::string point_base = base_file.empty() ? "" : (fs::path(path).parent_path() / base_file).string();
    for (std::size_t j = 0; j < sw.variables.size(); ++j) {
      const SweepVariable& v = sw.variables[j];
      pt.assignment.emplace_back(v.name, v.values[combos[p][j]]);
      if (v.name == "base") {
        point_base = (fs::path(path).parent_path() / v.values[combos[p][j]]).string();
        used.insert("base");
      }
    }
    const Reading* overlay = fixed_reading ? &*fixed_reading : nullptr;
    for (std::size_t j = 0; j < sw.variables.size(); ++j) {
      const SweepVariable& v = sw.variables[j];
      if (v.name != "reading") continue;
      used.insert("reading");
      const std::string& name = v.values[combos[p][j]];
      auto it = point_readings.find(name);
      if (it == point_readings.end()) {
        try {
          it = point_readings.emplace(name, load_reading(resolve_reading(name, path))).first;
        } catch (const ScenarioError& e) {
          throw ScenarioError(path + ":" + std::to_string(v.line) + ": sweep variable reading: " + e.what());
        }
      }
      overlay = &it->second;
    }
    Scenario s;
    if (!point_base.empty()) {
      std::error_code ec;
      if (!fs::exists(point_base, ec)) {
        throw ScenarioError(path + ":" + std::to_string(base_line) + ": no such base file '" + point_base + "'");
      }
      auto it = bases.find(point_base);
      if (it == bases.end()) it = bases.emplace(point_base, load_scenario(point_base)).first;
      s = it->second;
    }
    for (const IniEntry& e : body) {
      const std::string where = path + ":" + std::to_string(e.line);
      apply_key(s, e.key, substitute(e.value, pt.assignment, used, where), where);
    }
    for (const auto& [name, value] : pt.assignment) {
      if (name.find('.') == std::string::npos) continue;  // a named variable, substituted above
      used.insert(name);
      apply_key(s, name, value, path + ": sweep variable " + name);
    }
    const std::vector<Override> point_overrides(overrides.begin(), overrides.end());
    apply_run_reading(s, overlay, point_overrides, named_readings);
    if (p == 0) {
      sw.name = s.name;
      for (const IniEntry& e : body) {
        if (e.key == "scenario.name") sw.name = core::trim(e.value);
      }
      if (sw.name.empty() || sw.name == "base") sw.name = fs::path(path).stem().string();
      sw.runs = s.runs;
    }
    if (s.runs != sw.runs) throw ScenarioError(path + ": every point must have the same run.runs");
    s.source = path;
    s.name = sw.name + "." + pt.id;
    s.seed_name = sw.name;
    finalize(s, &feasible);
    pt.scenario = std::move(s);
    sw.points.push_back(std::move(pt));
  }
  for (const auto& v : sw.variables) {
    if (!used.count(v.name)) {
      throw ScenarioError(path + ":" + std::to_string(v.line) + ": sweep variable '" + v.name +
                          "' is never used (write ${" + v.name + "} in a value, or name a key)");
    }
  }
  return sw;
}

}  // namespace waggle::scenario
