// waggle paper: the paper's experiment (Table 3) reproduced side by side with
// the published table, with figures, in results/paper/<reading>/ by default.

#include <fstream>
#include <iostream>
#include <optional>

#include <boost/program_options.hpp>
#include <spdlog/spdlog.h>

#include "analysis/report.h"
#include "cli/command.h"
#include "cli/interrupt.h"
#include "cli/run_support.h"
#include "experiment/journal.h"
#include "experiment/output.h"
#include "experiment/replicate.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace experiment;
using namespace scenario;
using namespace analysis;

// Where `waggle paper` journals finished runs until runs.csv is written.
constexpr const char* kPaperJournal = ".runs";

// A folder an interrupted `waggle paper` left: waggle's marker, a journal of
// finished runs, and no runs.csv yet.
bool is_unfinished_paper(const fs::path& out) {
  std::error_code ec;
  return has_output_marker(out) && fs::is_directory(out / kPaperJournal, ec) && !fs::exists(out / "runs.csv", ec);
}

// --report-only: the report rebuilt from --out's tables, under the command
// that made the runs (kept from the existing report).
int report_only(const fs::path& out, const std::string& command) {
  std::optional<std::string> plot_error;
  std::string report;
  try {
    std::string made_by = command;
    std::ifstream old(out / "report.md");
    std::string line;
    while (std::getline(old, line)) {
      const auto a = line.find("Made by `"), b = line.find("`", a + 9);
      if (a != std::string::npos && b != std::string::npos) {
        made_by = line.substr(a + 9, b - a - 9);
        break;
      }
    }
    report = write_paper_report(out, made_by, plot_error);
  } catch (const OutputError& e) {
    throw UsageError(e.what());
  }
  if (plot_error) spdlog::warn("{}", *plot_error);
  std::cout << report;
  return 0;
}

// The suite's one reading when no --reading is given, written into the
// command so its line stays true if the files' default changes.
std::string suite_reading(const std::vector<Scenario>& scenarios, std::string& command) {
  for (const Scenario& s : scenarios) {
    if (s.reading != scenarios.front().reading) {
      throw UsageError("--suite: " + scenarios.front().name + " runs under reading '" + scenarios.front().reading +
                       "' and " + s.name + " under '" + s.reading + "' (" + s.source +
                       "); one report needs one reading: give --reading");
    }
  }
  const std::string reading =
      scenarios.empty() || scenarios.front().reading.empty() ? "spec" : scenarios.front().reading;
  // Where --reading would have been typed: after the shorthands, before --set.
  const auto at = command.find(" --set ");
  command.insert(at == std::string::npos ? command.size() : at, " --reading " + reading);
  return reading;
}

// Every run of the suite, those the journal holds filled in from it; `todo`
// gets the others and `todo_at` where each goes in the result.
std::vector<RunRecord> journalled_runs(const std::vector<Scenario>& scenarios, const RunJournal& journal,
                                       std::vector<RunSpec>& todo, std::vector<std::size_t>& todo_at) {
  // Per-run folders would be 600 small files; runs.csv keeps every run's numbers.
  const std::vector<RunSpec> specs = plan_runs(scenarios, {});
  std::vector<RunRecord> records(specs.size());
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const Scenario& sc = scenarios[specs[k].scenario];
    records[k].spec = specs[k];
    std::optional<RunResult> kept;
    try {
      kept = journal.load(sc.name, specs[k].index, run_fingerprint(sc, specs[k].seed));
    } catch (const JournalDamage& e) {
      throw UsageError(std::string("cannot resume: ") + e.what());
    }
    if (kept) {
      records[k].result = std::move(*kept);
      records[k].complete = true;
    } else {
      todo.push_back(specs[k]);
      todo_at.push_back(k);
    }
  }
  return records;
}

// The options; --set values go to `sets`.
po::options_description paper_options(std::vector<std::string>& sets) {
  po::options_description opts("waggle paper [options]");
  opts.add_options()
      ("help,h", "show this help")
      ("suite", po::value<std::string>()->default_value("scenarios/paper.ini")->value_name("FILE"),
       "the suite of conditions")
      ("runs", po::value<std::string>()->value_name("N"), "replications per condition (default: the files', 50)")
      ("ticks", po::value<std::string>()->value_name("N"), "ticks per run (default: the files', 50000)")
      ("seed", po::value<std::string>()->value_name("N"), "base seed (default: the files', 1)")
      ("set", po::value<std::vector<std::string>>(&sets)->composing()->value_name("KEY=VALUE"),
       "override a key in every condition (repeatable)")
      ("out,o", po::value<std::string>()->value_name("DIR"),
       "output folder (default: results/paper/READING, e.g. results/paper/text)")
      ("force", "replace an output folder waggle made (not the current folder, nor one holding an input); the "
                "old results stay until the new ones are complete. Without it, a folder an interrupted "
                "`waggle paper` left is resumed: its finished runs are kept")
      ("report-only", "run nothing: rebuild report.md, the tables and the figures from --out's runs.csv and "
                      "blocks_over_time.csv");
  add_replication_options(opts, "its name is the default --out's last folder");
  return opts;
}

int paper_command(const std::vector<std::string>& args) {
  std::vector<std::string> sets;
  const po::options_description opts = paper_options(sets);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(opts).run(), vm);
  po::notify(vm);
  if (vm.count("quiet")) quiet_logs();
  if (vm.count("help")) {
    std::cout << "Runs the paper's 12 conditions (sets 1-9, RCS, CRW and the silent control) and writes\n"
                 "report.md (our Table 3 beside the paper's, ratios, claims), CSVs and figures to --out.\n\n"
              << opts << "\n";
    return 0;
  }
  const int jobs = jobs_option(vm);
  std::vector<Override> overrides;
  std::string command = "waggle paper";
  // Another suite than the paper's is part of what made the results.
  if (!vm["suite"].defaulted()) command += " --suite " + vm["suite"].as<std::string>();
  std::string reading = take_run_options(vm, {"runs", "ticks", "seed"}, sets, overrides, command);
  const std::uint64_t memory_limit = memory_limit_option(vm);
  const std::vector<Scenario> scenarios = load_scenarios({vm["suite"].as<std::string>()}, overrides, reading);
  // The conditions' own reading unless --reading names one: one table, one reading.
  if (reading.empty()) reading = suite_reading(scenarios, command);
  if (!vm.count("report-only")) check_memory(scenarios, jobs, memory_limit);

  const fs::path out = vm.count("out") ? fs::path(vm["out"].as<std::string>())
                                       : fs::path("results/paper") / reading_folder_name(reading);
  command += " --out " + out.string();
  if (vm.count("report-only")) return report_only(out, command);
  // As for `waggle run`: --force replaces only a folder waggle made, and the
  // runs, tables, report and figures go to a staging folder swapped in whole.
  // A folder an interrupted `waggle paper` left (the marker and a journal of
  // finished runs, no tables yet) is resumed in place: the runs it holds for
  // the same scenarios and seeds are not made again.
  std::vector<std::string> inputs = {vm["suite"].as<std::string>()};
  for (const Scenario& s : scenarios) inputs.insert(inputs.end(), s.inputs.begin(), s.inputs.end());
  const bool resume = !vm.count("force") && is_unfinished_paper(out);
  std::optional<OutputDir> output;
  if (!resume) {
    try {
      output.emplace(OutputDir::open(out, vm.count("force") > 0, inputs, "waggle paper"));
    } catch (const OutputError& e) {
      throw UsageError(e.what());
    }
  }
  const fs::path dir = output ? output->path() : out;  // the staging folder while replacing
  const RunJournal journal(dir / kPaperJournal);
  try {
    add_output_names(dir, {kPaperJournal});  // waggle's, for a later --force
  } catch (const OutputError& e) {
    throw UsageError(e.what());
  }
  std::vector<RunSpec> todo;
  std::vector<std::size_t> todo_at;  // where each of `todo` goes in `records`
  std::vector<RunRecord> records = journalled_runs(scenarios, journal, todo, todo_at);
  const std::size_t total = records.size();
  const std::size_t kept = total - todo.size();
  if (resume) {
    spdlog::info("paper: resuming in {}: {} of {} runs already complete", out.string(), kept, total);
  }
  spdlog::info("paper: {} conditions, {} runs, {} job(s), output in {}", scenarios.size(), total, jobs,
               out.string());
  Progress progress("paper", vm.count("quiet") > 0, kept);
  ExecuteOptions eo;
  eo.jobs = jobs;
  eo.write_run_files = false;
  eo.stop = &install_interrupt_handler();
  eo.on_record = [&](const RunRecord& r) {
    journal.save(scenarios[r.spec.scenario].name, r.spec.index,
                 run_fingerprint(scenarios[r.spec.scenario], r.spec.seed), r.result);
  };
  eo.on_run_done = [&](std::size_t done, std::size_t) { progress.update(kept + done, total); };
  std::vector<RunRecord> fresh = execute(scenarios, todo, eo);
  for (std::size_t j = 0; j < fresh.size(); ++j) records[todo_at[j]] = std::move(fresh[j]);
  if (eo.stop->load()) {
    const std::size_t complete = complete_runs(records);
    std::cerr << "waggle paper: "
              << interrupted_message(complete, records.size(),
                                     output && output->staging()
                                         ? "the old results in " + out.string() + " are untouched"
                                         : "the same command resumes the rest")
              << "\n";
    return kInterruptedExit;
  }

  const std::vector<ConditionStats> stats = condition_stats(scenarios, records);
  write_file_atomic(dir / "runs.csv", runs_csv(scenarios, records));
  write_file_atomic(dir / "blocks_over_time.csv", blocks_over_time_csv(stats));
  // The report is built from the files just written, as --report-only does.
  std::optional<std::string> plot_error;
  const std::string report = write_paper_report(dir, command, plot_error);
  // runs.csv holds every run's numbers now; the journal has served.
  std::error_code ec;
  fs::remove_all(journal.dir(), ec);
  if (output) output->commit();
  else record_output_names(out);  // resumed in place: what it wrote there
  if (plot_error) spdlog::warn("{}", *plot_error);
  std::cout << report;
  return 0;
}

}  // namespace

WAGGLE_COMMAND("paper", "reproduce the paper's Table 3 (12 conditions x 50 runs) into results/paper/<reading>",
               paper_command);

}  // namespace waggle::cli
