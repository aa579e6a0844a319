// waggle prose: the numbers a Markdown file quotes, recomputed from the result
// files they come from (analysis/prose.h has the marker syntax). Without
// --check each file is rewritten with its values refreshed; with --check
// nothing is written and any value that disagrees with its source is listed.

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "analysis/prose.h"
#include "cli/command.h"
#include "cli/run_support.h"
#include "experiment/output.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace experiment;
using namespace analysis;

// The Markdown files named: a file as given, a folder's *.md files (recursively,
// in name order).
std::vector<fs::path> markdown_files(const std::vector<std::string>& args) {
  std::vector<fs::path> out;
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<fs::path> found;
      for (fs::recursive_directory_iterator it(a, ec), end; !ec && it != end; it.increment(ec)) {
        if (it->is_regular_file(ec) && it->path().extension() == ".md") found.push_back(it->path());
      }
      if (ec) throw UsageError("cannot read folder '" + a + "': " + ec.message());
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(a, ec)) {
      out.emplace_back(a);
    } else {
      throw UsageError("no such file or folder '" + a + "'");
    }
  }
  return out;
}

int prose_command(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  po::options_description opts("waggle prose FILE_OR_FOLDER... [options]");
  opts.add_options()("help,h", "show this help")(
      "check", "write nothing; list every marked value that disagrees with its source and exit 1 if any does");
  po::variables_map vm = parse_with_positional(args, opts, "file", po::value<std::vector<std::string>>(&files), -1);
  if (vm.count("help")) {
    std::cout << "Recomputes the numbers a Markdown file quotes from the CSV files they come from. A value\n"
                 "is marked `<!--= EXPR ; FORMAT -->value<!--/-->`, EXPR naming cells such as\n"
                 "summary.csv[point=p002].B_mean (see src/analysis/prose.h). A folder means its *.md files.\n\n"
              << opts << "\n";
    return 0;
  }
  if (files.empty()) throw UsageError("no Markdown file given (waggle prose FILE...)");
  const bool check = vm.count("check") > 0;

  std::size_t checked = 0, wrong = 0, changed_files = 0;
  for (const fs::path& f : markdown_files(files)) {
    const std::optional<std::string> read = read_file(f);
    if (!read) throw UsageError("cannot read '" + f.string() + "'");
    const std::string& text = *read;
    ProseResult r;
    try {
      r = render_prose(text, f);
    } catch (const ProseError& e) {
      throw UsageError(e.what());
    }
    checked += r.values.size();
    for (const ProseValue& v : r.values) {
      if (v.found == v.expected) continue;
      ++wrong;
      if (check) {
        std::cout << f.string() << ":" << v.line << ": '" << v.found << "' should be '" << v.expected << "' ("
                  << v.expression << ")\n";
      }
    }
    if (!check && r.text != text) {
      try {
        write_file_atomic(f, r.text);
      } catch (const OutputError& e) {
        throw UsageError(e.what());
      }
      ++changed_files;
    }
  }
  if (check) {
    std::cout << checked << " marked values, " << wrong << " disagree with their sources\n";
    return wrong == 0 ? 0 : 1;
  }
  std::cout << checked << " marked values, " << wrong << " refreshed in " << changed_files << " file(s)\n";
  return 0;
}

}  // namespace

WAGGLE_COMMAND("prose", "recompute (or --check) the numbers a Markdown file quotes from the result files",
               prose_command);

}  // namespace waggle::cli
