// waggle claims: the paper's claims checked on several `waggle paper` result
// folders at once (one per reading), as a Markdown matrix (reading x claim)
// with the evidence behind each cell. Reads each folder's runs.csv and
// blocks_over_time.csv; runs nothing.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "analysis/claims.h"
#include "analysis/report.h"
#include "cli/command.h"
#include "cli/run_support.h"
#include "experiment/output.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace experiment;
using namespace analysis;

int claims_command(const std::vector<std::string>& args) {
  std::vector<std::string> folders;
  po::options_description opts("waggle claims [NAME=]DIR... [options]");
  opts.add_options()("help,h", "show this help")(
      "out,o", po::value<std::string>()->value_name("FILE"),
      "write the matrix to FILE (replaced only if `waggle claims` wrote it) rather than to standard output");
  po::variables_map vm = parse_with_positional(args, opts, "folder", po::value<std::vector<std::string>>(&folders), -1);
  if (vm.count("help")) {
    std::cout << "Checks the paper's five claims on each `waggle paper` result folder (its runs.csv) and\n"
                 "writes a Markdown matrix, folder x claim, with the ratios and intervals behind each cell.\n"
                 "A folder is named by its last path component, or NAME=DIR.\n\n"
              << opts << "\n";
    return 0;
  }
  if (folders.empty()) throw UsageError("no result folder given (waggle claims DIR...)");

  std::vector<NamedResults> results;
  std::string command = "waggle claims";
  for (const std::string& arg : folders) {
    NamedResults r;
    const auto eq = arg.find('=');
    if (eq != std::string::npos && eq > 0 && arg.find('/') > eq) {
      r.name = arg.substr(0, eq);
      r.dir = arg.substr(eq + 1);
    } else {
      r.dir = arg;
      r.name = r.dir.lexically_normal().filename().string();
      if (r.name.empty()) r.name = r.dir.lexically_normal().parent_path().filename().string();
    }
    if (r.name.empty()) throw UsageError("'" + arg + "': give the folder a name (NAME=DIR)");
    std::error_code ec;
    if (!fs::is_directory(r.dir, ec)) throw UsageError("'" + r.dir.string() + "' is not a folder");
    if (!fs::exists(r.dir / "runs.csv", ec)) {
      const bool running = fs::is_directory(r.dir / ".runs", ec);
      throw UsageError("'" + r.dir.string() + "' has no runs.csv" +
                       (running ? ": its `waggle paper` run is not finished (the same command resumes it)"
                                : ": not a `waggle paper` result folder"));
    }
    try {
      r.stats = stats_from_outputs(r.dir);
    } catch (const OutputError& e) {
      throw UsageError(e.what());
    }
    for (const NamedResults& other : results) {
      if (other.name == r.name) throw UsageError("two folders named '" + r.name + "' (use NAME=DIR)");
    }
    command += " " + arg;
    results.push_back(std::move(r));
  }
  if (!vm.count("out")) {
    std::cout << claims_matrix_markdown(results, command);
    return 0;
  }
  const fs::path out = vm["out"].as<std::string>();
  command += " --out " + out.string();
  // Replaced only if `waggle claims` wrote it, and never one of the folders' files.
  std::vector<std::string> inputs;
  for (const auto& r : results) inputs.push_back((r.dir / "runs.csv").string());
  experiment::OutputFileRule rule;
  rule.refusal = "it was not written by `waggle claims`; not replaced";
  rule.ours = [](const fs::path& p) {
    std::ifstream in(p);
    std::string first;
    std::getline(in, first);
    return first == kClaimsTitle;
  };
  try {
    experiment::check_output_file("--out", out, inputs, rule);
  } catch (const OutputError& e) {
    throw UsageError(e.what());
  }
  try {
    write_file_atomic(out, claims_matrix_markdown(results, command));
  } catch (const OutputError& e) {
    throw UsageError(e.what());
  }
  return 0;
}

}  // namespace

WAGGLE_COMMAND("claims", "check the paper's claims on several `waggle paper` folders (a reading x claim matrix)",
               claims_command);

}  // namespace waggle::cli
