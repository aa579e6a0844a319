// waggle sweep FILE: run a sweep in process, list it, plan it for GNU
// Parallel, or run one shard of it (Slurm job arrays); waggle collate DIR:
// per-point statistics from a sweep folder.

#include <unistd.h>

#include <algorithm>
#include <climits>
#include <map>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <boost/program_options.hpp>
#include <spdlog/spdlog.h>

#include "analysis/collate.h"
#include "cli/command.h"
#include "cli/interrupt.h"
#include "cli/run_support.h"
#include "experiment/output.h"
#include "experiment/replicate.h"
#include "scenario/sweep.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace experiment;
using namespace scenario;
using namespace analysis;

std::string self_path() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "waggle";
  buf[n] = '\0';
  return buf;
}

// Parses "I/N" with 0 <= I < N.
void parse_shard(const std::string& text, std::size_t& index, std::size_t& count) {
  const auto slash = text.find('/');
  char* end = nullptr;
  if (slash != std::string::npos) {
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    const unsigned long i = std::strtoul(a.c_str(), &end, 10);
    const bool ok_a = !a.empty() && *end == '\0';
    const unsigned long n = std::strtoul(b.c_str(), &end, 10);
    const bool ok_b = !b.empty() && *end == '\0';
    if (ok_a && ok_b && n >= 1 && i < n) {
      index = i;
      count = n;
      return;
    }
  }
  throw UsageError("--shard '" + text + "': expected I/N with 0 <= I < N (e.g. --shard 0/4)");
}

void print_dry_run(const Sweep& sw, const std::vector<ManifestRow>& manifest) {
  std::cout << "sweep " << sw.name << " (" << (sw.lockstep ? "lockstep" : "grid") << "): " << sw.points.size()
            << " points x " << sw.runs << " runs = " << manifest.size() << " runs\n";
  for (const SweepPoint& p : sw.points) {
    std::cout << p.id;
    for (const auto& [n, v] : p.assignment) std::cout << "  " << n << "=" << v;
    std::cout << "\n";
  }
}

// Usage errors first: nothing is written or run for a bad --plot or --run.
void check_plot_and_runs(const Sweep& sw, const std::string& plot_x, const std::vector<ManifestRow>& manifest,
                         const std::vector<std::string>& only) {
  if (!plot_x.empty()) {
    std::string names;
    bool known = false;
    for (const SweepVariable& v : sw.variables) {
      known |= v.name == plot_x;
      names += (names.empty() ? "" : ", ") + v.name;
    }
    if (!known)
      throw UsageError("--plot '" + plot_x + "': not a variable of this sweep (its variables: " + names + ")");
  }
  for (const std::string& id : only) {
    bool known = false;
    for (const ManifestRow& r : manifest) known |= r.run_id == id;
    if (!known) throw UsageError("--run " + id + ": no such run in this sweep (see --dry-run)");
  }
}

// plan.txt: one command line per run, for GNU Parallel.
std::string plan_text(const std::string& file, const fs::path& dir, const std::string& reading,
                      const std::vector<std::string>& sets, const std::vector<ManifestRow>& manifest) {
  std::error_code ec;
  const std::string exe = self_path();
  const std::string abs_file = fs::absolute(file, ec).string();
  const std::string abs_dir = fs::absolute(dir, ec).string();
  std::string extra;
  if (!reading.empty()) extra += " --reading " + shell_quote(reading);
  for (const std::string& s : sets) extra += " --set " + shell_quote(s);
  std::ostringstream plan;
  for (const ManifestRow& r : manifest) {
    plan << shell_quote(exe) << " sweep " << shell_quote(abs_file) << " --out " << shell_quote(abs_dir) << extra
         << " --run " << r.run_id << " --quiet\n";
  }
  return plan.str();
}

// The runs this invocation owns (its shard, its --run ids) that are not yet
// complete in `work`; `owned` and `skipped` count them all and the complete.
std::vector<RunSpec> runs_to_do(const Sweep& sw, const std::vector<ManifestRow>& manifest, const fs::path& work,
                                std::size_t shard_index, std::size_t shard_count,
                                const std::vector<std::string>& only, std::size_t& owned, std::size_t& skipped) {
  std::map<std::string, std::size_t> point_index;
  for (std::size_t k = 0; k < sw.points.size(); ++k) point_index[sw.points[k].id] = k;
  std::vector<RunSpec> todo;
  owned = skipped = 0;
  for (std::size_t k = 0; k < manifest.size(); ++k) {
    if (k % shard_count != shard_index) continue;
    const ManifestRow& r = manifest[k];
    if (!only.empty() && std::find(only.begin(), only.end(), r.run_id) == only.end()) continue;
    ++owned;
    if (run_complete(work, r)) {
      ++skipped;
      continue;
    }
    RunSpec spec;
    spec.scenario = point_index[r.point];
    spec.index = r.run;
    spec.seed = r.seed;
    spec.dir = (work / "runs" / r.run_id).string();
    todo.push_back(spec);
  }
  return todo;
}

// The options of `waggle sweep`; --set and --run values go to `sets` and `only`.
po::options_description sweep_options(std::vector<std::string>& sets, std::vector<std::string>& only) {
  po::options_description opts("waggle sweep FILE [options]");
  opts.add_options()
      ("help,h", "show this help")
      ("out,o", po::value<std::string>()->value_name("DIR"), "sweep folder (default: out/<sweep name>)")
      ("dry-run", "list the points and the run count, run nothing")
      ("plan", "write DIR/plan.txt (and print it): one command line per run, for GNU Parallel")
      ("shard", po::value<std::string>()->value_name("I/N"), "run only shard I of N (0-based; Slurm job arrays)")
      ("run", po::value<std::vector<std::string>>(&only)->composing()->value_name("RUN_ID"), "run only these runs")
      ("set", po::value<std::vector<std::string>>(&sets)->composing()->value_name("KEY=VALUE"),
       "override a key at every point (repeatable)")
      ("plot", po::value<std::string>()->value_name("VAR"), "plot B, I, P against this sweep variable")
      ("force", "discard the content of a folder waggle made for a different sweep (not from a shard or --run)");
  add_replication_options(opts, "it also replaces a sweep's one-valued `reading` variable (the studies name theirs)");
  return opts;
}

// The sweep file loaded with --set and --reading, its runs' memory checked
// against --max-memory.
Sweep loaded_sweep(const std::string& file, const std::vector<std::string>& sets, const std::string& reading,
                   int jobs, std::uint64_t memory_limit) {
  Sweep sw;
  try {
    check_each_key_once(std::vector<Override>(sets.begin(), sets.end()));
    sw = load_sweep(file, sets, reading);
  } catch (const ScenarioError& e) {
    throw UsageError(e.what());
  }
  std::vector<Scenario> points;
  for (const SweepPoint& p : sw.points) points.push_back(p.scenario);
  check_memory(points, jobs, memory_limit);
  return sw;
}

// The sweep's folder made ready (analysis::prepare_sweep_folder); replacing
// another sweep's folder (--force), the staging folder beside it that is
// swapped in whole at the end.
std::optional<OutputDir> sweep_folder(const std::string& file, const Sweep& sw,
                                      const std::vector<ManifestRow>& manifest, const fs::path& dir,
                                      const SweepFolderOptions& fo) {
  std::vector<std::string> inputs = {file};
  for (const SweepPoint& p : sw.points) inputs.insert(inputs.end(), p.scenario.inputs.begin(), p.scenario.inputs.end());
  try {
    return prepare_sweep_folder(dir, manifest_csv(manifest), points_csv(sw), inputs, "waggle sweep " + sw.name, fo);
  } catch (const OutputError& e) {
    throw UsageError(e.what());
  }
}

int sweep_command(const std::vector<std::string>& args) {
  std::vector<std::string> sets, only;
  const po::options_description opts = sweep_options(sets, only);
  po::variables_map vm = parse_with_positional(args, opts, "file", po::value<std::string>(), 1);
  if (vm.count("quiet")) quiet_logs();
  if (vm.count("help")) {
    std::cout << "Runs every point of a sweep file's [sweep] section (see scenarios/studies/), skipping runs\n"
                 "whose complete outputs exist, then collates per-point statistics (summary.csv, summary.md).\n\n"
              << opts << "\n";
    return 0;
  }
  if (!vm.count("file")) throw UsageError("no sweep file given (e.g. waggle sweep scenarios/studies/loss.ini)");
  const int jobs = jobs_option(vm);
  const std::string file = vm["file"].as<std::string>();

  const std::string reading = reading_option(vm);
  const std::uint64_t memory_limit = memory_limit_option(vm);
  const Sweep sw = loaded_sweep(file, sets, reading, jobs, memory_limit);
  const std::vector<ManifestRow> manifest = sweep_manifest(sw);

  if (vm.count("dry-run")) {
    print_dry_run(sw, manifest);
    return 0;
  }

  // Usage errors first: nothing is written or run for a bad --plot, --shard or --run.
  const std::string plot_x = vm.count("plot") ? vm["plot"].as<std::string>() : sw.plot_x;
  std::size_t shard_index = 0, shard_count = 1;
  if (vm.count("shard")) parse_shard(vm["shard"].as<std::string>(), shard_index, shard_count);
  check_plot_and_runs(sw, plot_x, manifest, only);

  const fs::path dir = vm.count("out") ? fs::path(vm["out"].as<std::string>()) : fs::path("out") / sw.name;
  SweepFolderOptions fo;
  fo.force = vm.count("force") > 0;
  fo.shared = vm.count("shard") > 0 || !only.empty();
  std::optional<OutputDir> staged = sweep_folder(file, sw, manifest, dir, fo);
  const fs::path work = staged ? staged->path() : dir;
  const auto commit = [&staged] {
    if (!staged) return;
    try {
      staged->commit();
    } catch (const OutputError& e) {
      throw UsageError(e.what());
    }
  };

  if (vm.count("plan")) {
    const std::string plan = plan_text(file, dir, reading, sets, manifest);
    write_file_atomic(work / "plan.txt", plan);
    commit();
    std::cout << plan;
    return 0;
  }

  std::size_t owned = 0, skipped = 0;
  const std::vector<RunSpec> todo = runs_to_do(sw, manifest, work, shard_index, shard_count, only, owned, skipped);
  std::vector<Scenario> scenarios;
  for (const SweepPoint& p : sw.points) scenarios.push_back(p.scenario);
  spdlog::info("sweep {}: {} runs here, {} already complete, {} to run, {} job(s)", sw.name, owned, skipped,
               todo.size(), jobs);
  Progress progress("sweep", vm.count("quiet") > 0);
  ExecuteOptions eo;
  eo.jobs = jobs;
  eo.stop = &install_interrupt_handler();
  eo.on_run_done = [&](std::size_t done, std::size_t total) { progress.update(done, total); };
  const std::vector<RunRecord> records = execute(scenarios, todo, eo);
  if (eo.stop->load()) {
    const std::size_t complete = complete_runs(records);
    std::string what;
    if (staged) {
      what.append("'").append(dir.string()).append("' keeps the old sweep; the new runs are discarded (run the same "
                                                   "command again)");
    } else {
      what.append("finished runs are kept under ").append((dir / "runs").string()).append(
          "; the same command resumes the rest");
    }
    std::cerr << "waggle sweep: " << interrupted_message(skipped + complete, owned, what) << "\n";
    return kInterruptedExit;
  }

  if (vm.count("shard") || !only.empty()) return 0;  // collate when every shard is done
  CollateOptions co;
  co.plot_x = plot_x;
  const CollateOutcome out = collate_sweep(work, co);
  commit();
  if (out.plot_error) spdlog::warn("{}", *out.plot_error);
  std::cout << out.markdown;
  return 0;
}

int collate_command(const std::vector<std::string>& args) {
  po::options_description opts("waggle collate DIR [options]");
  opts.add_options()("help,h", "show this help")(
      "plot", po::value<std::string>()->value_name("VAR"), "plot B, I, P against this sweep variable");
  po::variables_map vm = parse_with_positional(args, opts, "dir", po::value<std::string>(), 1);
  if (vm.count("help")) {
    std::cout << "Merges the finished runs of a sweep folder into per-point statistics (summary.csv,\n"
                 "summary.md). Missing or incomplete runs are listed and nothing is written.\n\n"
              << opts << "\n";
    return 0;
  }
  if (!vm.count("dir")) throw UsageError("no sweep folder given");
  CollateOptions co;
  if (vm.count("plot")) co.plot_x = vm["plot"].as<std::string>();
  try {
    const CollateOutcome out = collate_sweep(vm["dir"].as<std::string>(), co);
    if (out.plot_error) spdlog::warn("{}", *out.plot_error);
    std::cout << out.markdown;
  } catch (const CollateInputError& e) {
    throw UsageError(e.what());
  } catch (const IncompleteSweep& e) {
    std::cerr << "waggle collate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

WAGGLE_COMMAND("sweep", "run, list, plan or shard a sweep file's points (resumable)", sweep_command);
WAGGLE_COMMAND("collate", "merge a sweep folder's finished runs into per-point statistics", collate_command);

}  // namespace waggle::cli
