// Readings (scenarios/readings/*.ini): overlays of model keys, some only for
// named controllers, applied to a scenario after its file.

#include "core/text.h"
#include "scenario/scenario.h"
#include "scenario/scenario_keys.h"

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

#include "core/time.h"
#include "net/channel.h"
#include "robots/controller.h"
#include "world/distribution.h"

namespace waggle::scenario {

namespace po = boost::program_options;
namespace fs = std::filesystem;

Reading load_reading(const std::string& path) {
  Reading r;
  r.path = path;
  r.name = fs::path(path).stem().string();
  Scenario scratch;
  for (const IniEntry& e : read_ini_entries(path)) {
    const std::string where = path + ":" + std::to_string(e.line);
    Reading::Entry entry;
    entry.value = e.value;
    entry.where = where;
    const auto dot = e.key.find('.');
    std::string section = dot == std::string::npos ? std::string() : e.key.substr(0, dot);
    const std::string name = dot == std::string::npos ? e.key : e.key.substr(dot + 1);
    if (const auto colon = section.find(':'); colon != std::string::npos) {
      std::istringstream list(section.substr(colon + 1));
      std::string c;
      while (std::getline(list, c, ',')) {
        try {
          entry.only.push_back(parse_controller_name(c));
        } catch (const std::invalid_argument& ex) {
          throw ScenarioError(where + ": section [" + section + "]: controller " + ex.what());
        }
      }
      if (entry.only.empty()) {
        throw ScenarioError(where + ": section [" + section +
                            "] names no controller (write [section:controller,...], e.g. [comm:rcs])");
      }
      section = core::trim(section.substr(0, colon));
    }
    entry.key = section.empty() ? name : section + "." + name;
    if (section == "scenario" || section == "suite" || section == "sweep") {
      throw ScenarioError(where + ": a reading cannot set " + excerpt(entry.key) +
                          "; it holds model keys applied to every scenario");
    }
    if (entry.key == "comm.controller" && entry.only.empty()) {
      throw ScenarioError(where + ": comm.controller in a reading must sit in a conditional section such as "
                          "[comm:utility]: a reading applies to every condition of a suite");
    }
    apply_key(scratch, entry.key, entry.value, where);
    r.entries.push_back(std::move(entry));
  }
  return r;
}

std::string resolve_reading(const std::string& name, const std::string& near) {
  const std::string t = core::trim(name);
  if (t.empty()) throw ScenarioError("--reading: empty name (e.g. --reading text)");
  const bool is_path = t.find('/') != std::string::npos || (t.size() > 4 && t.compare(t.size() - 4, 4, ".ini") == 0);
  if (is_path) {
    std::error_code ec;
    if (!fs::is_regular_file(t, ec)) throw ScenarioError("--reading " + excerpt(t, 200) + ": no such reading file");
    return t;
  }
  std::vector<fs::path> folders;
  std::error_code ec;
  if (!near.empty()) {
    fs::path dir = fs::absolute(fs::path(near), ec).parent_path();
    for (int up = 0; !ec && !dir.empty() && up < 64; ++up) {
      folders.push_back(dir / "readings");
      if (dir == dir.parent_path()) break;
      dir = dir.parent_path();
    }
  }
  folders.emplace_back(fs::path("scenarios") / "readings");
  for (const fs::path& f : folders) {
    const fs::path p = f / (t + ".ini");
    if (fs::is_regular_file(p, ec)) {
      const fs::path rel = fs::relative(p, ec);  // as the user would type it, when it can be
      return ec || rel.empty() ? p.string() : rel.string();
    }
  }
  std::string found;
  for (const fs::path& f : folders) {
    if (!fs::is_directory(f, ec)) continue;
    std::set<std::string> names;
    for (const auto& d : fs::directory_iterator(f, ec)) {
      if (d.path().extension() == ".ini") names.insert(d.path().stem().string());
    }
    for (const std::string& n : names) found += (found.empty() ? "" : ", ") + n;
    break;
  }
  throw ScenarioError("--reading " + excerpt(t) + ": no reading of that name (a file readings/" + t +
                      ".ini beside the scenario or above it, or scenarios/readings/" + t + ".ini)" +
                      (found.empty() ? std::string() : "; readings: " + found));
}

void apply_reading(Scenario& s, const Reading& r, const std::string& controller) {
  for (const Reading::Entry& e : r.entries) {
    if (!e.only.empty() && std::find(e.only.begin(), e.only.end(), controller) == e.only.end()) continue;
    apply_key(s, e.key, e.value, e.where);
  }
  s.inputs.push_back(r.path);
}

}  // namespace waggle::scenario

namespace waggle::scenario {

namespace {

// "scenarios/base.ini:12" -> "scenarios/base.ini"; a place that is no file
// ("--set comm.rho", "sweep.ini: sweep variable x") gives itself.
std::string file_of(const std::string& where) {
  const auto colon = where.rfind(':');
  if (colon == std::string::npos || colon + 1 >= where.size()) return where;
  for (std::size_t i = colon + 1; i < where.size(); ++i) {
    if (where[i] < '0' || where[i] > '9') return where;
  }
  return where.substr(0, colon);
}

const Reading& cached(ReadingCache& cache, const std::string& path) {
  auto it = cache.find(path);
  if (it == cache.end()) it = cache.emplace(path, load_reading(path)).first;
  return it->second;
}

}  // namespace

void apply_run_reading(Scenario& s, const Reading* chosen, const std::vector<Override>& overrides,
                       ReadingCache& cache) {
  if (chosen != nullptr) {
    // The overlay's conditional sections test the controller the scenario
    // ends with under the overrides.
    Scenario probe = s;
    apply_overrides(probe, overrides);
    apply_reading(s, *chosen, probe.model.comm.controller);
    s.reading = chosen->name;
    apply_overrides(s, overrides);
    return;
  }
  apply_overrides(s, overrides);
  const std::string name = core::trim(s.reading);
  if (name.empty() || name == "spec") {  // the files alone
    s.reading = "spec";
    return;
  }
  const auto decl = s.origin.find("scenario.reading");
  const std::string where = decl == s.origin.end() ? std::string("scenario.reading") : decl->second.where;
  const std::string declaring = file_of(where);
  const Reading* r = nullptr;
  try {
    r = &cached(cache, resolve_reading(name, declaring));
  } catch (const ScenarioError& e) {
    throw ScenarioError(where + ": scenario.reading: " + e.what());
  }
  // The files at or below the one naming the reading: s.inputs lists a file
  // before its base, so they are the declaring file and every input after it.
  // A reading named outside any file (--set scenario.reading) sits above them all.
  std::set<std::string> beneath;
  const auto at = std::find(s.inputs.begin(), s.inputs.end(), declaring);
  for (auto i = at == s.inputs.end() ? s.inputs.begin() : at; i != s.inputs.end(); ++i) beneath.insert(*i);
  for (const Reading::Entry& e : r->entries) {
    if (!e.only.empty() && std::find(e.only.begin(), e.only.end(), s.model.comm.controller) == e.only.end()) continue;
    const auto o = s.origin.find(e.key);
    if (o != s.origin.end() && !beneath.count(file_of(o->second.where))) continue;
    apply_key(s, e.key, e.value, e.where);
  }
  s.inputs.push_back(r->path);
  s.reading = r->name;
}

}  // namespace waggle::scenario
