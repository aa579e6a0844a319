// Readings (scenarios/readings/*.ini): overlays of model keys, some only for
// named controllers, applied to a scenario after its file.

#include "experiment/scenario.h"
#include "experiment/scenario_keys.h"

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
#include "experiment/output.h"
#include "experiment/runner.h"
#include "net/channel.h"
#include "robots/controller.h"
#include "world/distribution.h"

namespace waggle::experiment {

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
      section = trim(section.substr(0, colon));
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
  const std::string t = trim(name);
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

}  // namespace waggle::experiment
