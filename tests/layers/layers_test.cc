// The layers: no include runs back up. cli -> view -> analysis ->
// experiment -> scenario -> robots -> net, world -> core, read from every
// source file's #include "..." lines.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// Each layer's folder (from the source root) and the include roots it may use.
struct Layer {
  const char* folder;
  const char* root;  // its own include root
  std::set<std::string> may_include;
};

const std::vector<Layer>& layers() {
  static const std::vector<Layer> l = {
      {"src/core", "core", {"core"}},
      {"net", "net", {"core", "net"}},
      {"src/world", "world", {"core", "world"}},
      {"robots", "robots", {"core", "net", "world", "robots"}},
      {"src/scenario", "scenario", {"core", "net", "world", "robots", "scenario"}},
      {"src/experiment", "experiment", {"core", "net", "world", "robots", "scenario", "experiment", "waggle"}},
      {"src/analysis", "analysis", {"core", "net", "world", "robots", "scenario", "experiment", "analysis"}},
      {"src/view", "view", {"core", "net", "world", "robots", "scenario", "experiment", "view", "waggle"}},
      {"src/cli",
       "cli",
       {"core", "net", "world", "robots", "scenario", "experiment", "analysis", "view", "cli", "waggle"}},
  };
  return l;
}

// "file:line: includes root/..." for every quoted include of `text` whose
// root is not allowed; `includes` counts the quoted includes seen.
std::vector<std::string> violations(const std::string& file, const std::string& text,
                                    const std::set<std::string>& allowed, int& includes) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto at = line.find("#include \"");
    if (at == std::string::npos || line.find_first_not_of(" \t") != at) continue;
    const auto start = at + 10;
    const auto slash = line.find('/', start);
    const auto quote = line.find('"', start);
    if (quote == std::string::npos) continue;
    ++includes;
    const std::string root =
        slash != std::string::npos && slash < quote ? line.substr(start, slash - start) : "";
    if (!allowed.count(root))
      out.push_back(file + ":" + std::to_string(n) + ": includes \"" +
                    line.substr(start, quote - start) + "\"");
  }
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(Layers, NoIncludeRunsBackUp) {
  const fs::path root = WAGGLE_SOURCE_DIR;
  int includes = 0;
  std::vector<std::string> bad;
  std::map<std::string, int> files;
  for (const Layer& layer : layers()) {
    for (const auto& e : fs::recursive_directory_iterator(root / layer.folder)) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".h" && ext != ".cc")) continue;
      ++files[layer.folder];
      for (std::string& v : violations(fs::relative(e.path(), root).string(), slurp(e.path()),
                                       layer.may_include, includes))
        bad.push_back(std::move(v));
    }
  }
  EXPECT_THAT(bad, ::testing::IsEmpty());
  for (const Layer& layer : layers()) EXPECT_GT(files[layer.folder], 0) << layer.folder;
  EXPECT_GT(includes, 150) << "the scan must see the tree's includes";
}

// A module is a header with its source file (runner.h and runner.cc), and
// its private header when it has one (medium_internal.h is medium's). The
// include graph between modules, read from every file of every layer:
// module -> the modules whose headers it includes.
using ModuleGraph = std::map<std::string, std::set<std::string>>;

std::string without_internal(std::string stem) {
  const std::string suffix = "_internal";
  if (stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0)
    stem.resize(stem.size() - suffix.size());
  return stem;
}

// "root/stem" of a path under a layer's folder ("src/experiment/runner.cc"
// -> "experiment/runner").
std::string module_of(const Layer& layer, const fs::path& file) {
  return std::string(layer.root) + "/" + without_internal(file.stem().string());
}

void add_includes(ModuleGraph& g, const std::string& module, const std::string& text) {
  std::istringstream in(text);
  std::string line;
  g[module];
  while (std::getline(in, line)) {
    if (line.rfind("#include \"", 0) != 0) continue;
    const auto quote = line.find('"', 10);
    if (quote == std::string::npos) continue;
    const fs::path inc = line.substr(10, quote - 10);
    const std::string target = (inc.parent_path() / without_internal(inc.stem().string())).string();
    if (target != module) g[module].insert(target);
  }
}

// The first cycle found, as "a -> b -> a"; empty when there is none.
std::string find_cycle(const ModuleGraph& g) {
  std::map<std::string, int> state;  // 0 unseen, 1 on the path, 2 done
  std::vector<std::string> path;
  std::string found;
  std::function<bool(const std::string&)> visit = [&](const std::string& m) {
    state[m] = 1;
    path.push_back(m);
    const auto it = g.find(m);
    if (it != g.end()) {
      for (const std::string& n : it->second) {
        if (state[n] == 1) {
          const auto from = std::find(path.begin(), path.end(), n);
          for (auto p = from; p != path.end(); ++p) found += *p + " -> ";
          found += n;
          return true;
        }
        if (state[n] == 0 && visit(n)) return true;
      }
    }
    path.pop_back();
    state[m] = 2;
    return false;
  };
  for (const auto& [m, _] : g)
    if (state[m] == 0 && visit(m)) break;
  return found;
}

TEST(Layers, NoModuleIncludesAModuleThatIncludesIt) {
  const fs::path root = WAGGLE_SOURCE_DIR;
  ModuleGraph g;
  for (const Layer& layer : layers())
    for (const auto& e : fs::recursive_directory_iterator(root / layer.folder)) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".h" && ext != ".cc")) continue;
      add_includes(g, module_of(layer, e.path()), slurp(e.path()));
    }
  EXPECT_GT(g.size(), 80u) << "the scan must see the tree's modules";
  EXPECT_EQ(find_cycle(g), "");
}

TEST(Layers, TheCycleCheckFindsALoopThroughSourceFiles) {
  ModuleGraph g;
  // runner.cc includes recorder.h and recorder.cc includes runner.h: no
  // header includes itself, but the two modules need each other.
  add_includes(g, "experiment/runner", "#include \"experiment/runner.h\"\n#include \"experiment/recorder.h\"\n");
  add_includes(g, "experiment/recorder", "#include \"experiment/recorder.h\"\n#include \"core/time.h\"\n");
  EXPECT_EQ(find_cycle(g), "");
  add_includes(g, "experiment/recorder", "#include \"experiment/runner.h\"\n");
  EXPECT_EQ(find_cycle(g), "experiment/recorder -> experiment/runner -> experiment/recorder");
}

TEST(Layers, TheCheckFlagsAnIncludeThatRunsUp) {
  int includes = 0;
  const std::string text =
      "#include \"core/time.h\"\n#include <vector>\n  #include \"robots/forager.h\"\n// #include "
      "\"cli/x.h\"\n"
      "#include \"local.h\"\n";
  const auto v = violations("net/x.cc", text, {"core", "net"}, includes);
  EXPECT_EQ(includes, 3);
  EXPECT_THAT(v, ::testing::ElementsAre("net/x.cc:3: includes \"robots/forager.h\"",
                                        "net/x.cc:5: includes \"local.h\""));
}

}  // namespace
