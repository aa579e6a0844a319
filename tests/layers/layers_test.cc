// The layers: no include runs back up. cli -> experiment -> robots ->
// net, world -> core, read from every source file's #include "..." lines.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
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
      {"src/experiment", "experiment", {"core", "net", "world", "robots", "experiment", "waggle"}},
      {"src/view", "view", {"core", "net", "world", "robots", "experiment", "view", "waggle"}},
      {"src/cli", "cli", {"core", "net", "world", "robots", "experiment", "view", "cli", "waggle"}},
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
