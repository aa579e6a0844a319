// waggle crowd: runs scenarios with the crowd probe (experiment/crowd.h) and
// tabulates, per condition, whether and how the swarm jams: robots around the
// most-targeted cell, blocked robots, the time a loaded robot takes to get out,
// and what the radio carries.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include <boost/program_options.hpp>
#include <spdlog/spdlog.h>

#include "cli/command.h"
#include "cli/interrupt.h"
#include "cli/run_support.h"
#include "core/number.h"
#include "core/stats.h"
#include "experiment/crowd.h"
#include "experiment/output.h"
#include "experiment/replicate.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace experiment;
using namespace scenario;

// Per condition: each run's rows, and each run's whole-run sum.
struct ConditionCrowd {
  std::string name;
  std::vector<std::vector<CrowdRow>> runs;
};

std::vector<ConditionCrowd> gather(const std::vector<Scenario>& scenarios, const std::vector<RunRecord>& records) {
  std::vector<ConditionCrowd> out(scenarios.size());
  for (std::size_t s = 0; s < scenarios.size(); ++s) out[s].name = scenarios[s].name;
  for (const RunRecord& r : records) out[r.spec.scenario].runs.push_back(r.result.crowd);
  return out;
}

CrowdRow whole(const std::vector<CrowdRow>& rows) {
  CrowdRow sum;
  for (const CrowdRow& r : rows) sum += r;
  return sum;
}

// One measure over runs: the runs' values (NaN ones left out by summarize).
core::Summary over_runs(const std::vector<CrowdRow>& per_run, int k) {
  std::vector<double> v;
  for (const CrowdRow& r : per_run) v.push_back(crowd_measure(crowd_measures(r), k));
  return core::summarize(v);
}

std::string cell(const core::Summary& s, int digits) {
  if (s.n == 0) return "-";
  char buf[96];
  if (s.n < 2) std::snprintf(buf, sizeof buf, "%.*f", digits, s.mean);
  else std::snprintf(buf, sizeof buf, "%.*f [%.*f, %.*f]", digits, s.mean, digits, s.ci_low, digits, s.ci_high);
  return buf;
}

std::string crowd_csv(const std::vector<ConditionCrowd>& conds) {
  std::ostringstream os;
  os << "condition,tick,runs";
  for (int k = 0; k < kCrowdMeasures; ++k) {
    const char* name = kCrowdMeasureTable[k].name;
    os << ',' << name << "_mean," << name << "_ci_low," << name << "_ci_high";
  }
  os << '\n';
  const auto row = [&](const std::string& name, const std::string& tick, const std::vector<CrowdRow>& per_run) {
    os << csv_quote(name) << ',' << tick << ',' << per_run.size();
    for (int k = 0; k < kCrowdMeasures; ++k) {
      const core::Summary s = over_runs(per_run, k);
      os << ',' << core::format_number(s.mean) << ',' << core::format_number(s.ci_low) << ','
         << core::format_number(s.ci_high);
    }
    os << '\n';
  };
  for (const ConditionCrowd& c : conds) {
    if (c.runs.empty()) continue;
    std::vector<CrowdRow> sums;
    for (const auto& rows : c.runs) sums.push_back(whole(rows));
    row(c.name, "all", sums);
    for (std::size_t i = 0; i < c.runs.front().size(); ++i) {
      std::vector<CrowdRow> at;
      for (const auto& rows : c.runs) {
        if (i < rows.size()) at.push_back(rows[i]);
      }
      row(c.name, std::to_string(c.runs.front()[i].tick), at);
    }
  }
  return os.str();
}

std::string crowd_markdown(const std::vector<ConditionCrowd>& conds, const std::string& command, double radius,
                           std::int64_t every) {
  std::ostringstream md;
  char r[32];
  std::snprintf(r, sizeof r, "%g m", radius);
  md << "# Crowding\n\nMade by `" << command << "` (this file and crowd.csv beside it). Means over runs with 95% "
     << "Student-t intervals; r = " << r << ". See `waggle crowd --help` for what each measure counts.\n\n";
  md << "## Whole runs\n\n| condition | runs";
  for (int k = 0; k < kCrowdMeasures; ++k) md << " | " << kCrowdMeasureTable[k].heading;
  md << " |\n|---|---";
  for (int k = 0; k < kCrowdMeasures; ++k) md << "|---";
  md << "|\n";
  for (const ConditionCrowd& c : conds) {
    std::vector<CrowdRow> sums;
    for (const auto& rows : c.runs) sums.push_back(whole(rows));
    md << "| " << c.name << " | " << sums.size();
    for (int k = 0; k < kCrowdMeasures; ++k) md << " | " << cell(over_runs(sums, k), kCrowdMeasureTable[k].digits);
    md << " |\n";
  }
  md << "\n## Over time\n\nOne row per " << every << " ticks: the interval ending at that tick.\n";
  for (int k = 0; k < kCrowdMeasures; ++k) {
    if (!kCrowdMeasureTable[k].over_time) continue;
    md << "\n### " << kCrowdMeasureTable[k].heading << "\n\n| tick";
    for (const ConditionCrowd& c : conds) md << " | " << c.name;
    md << " |\n|---";
    for (std::size_t j = 0; j < conds.size(); ++j) md << "|---";
    md << "|\n";
    if (conds.empty() || conds.front().runs.empty()) continue;
    const std::vector<CrowdRow>& ref = conds.front().runs.front();
    for (std::size_t i = 0; i < ref.size(); ++i) {
      if (ref[i].tick % every != 0 && i + 1 != ref.size()) continue;
      md << "| " << ref[i].tick;
      for (const ConditionCrowd& c : conds) {
        std::vector<CrowdRow> at;
        for (const auto& rows : c.runs) {
          if (i < rows.size()) at.push_back(rows[i]);
        }
        md << " | " << cell(over_runs(at, k), kCrowdMeasureTable[k].digits);
      }
      md << " |\n";
    }
  }
  return md.str();
}

// The options of `waggle crowd`; --set values go to `sets`.
po::options_description crowd_options(std::vector<std::string>& sets) {
  po::options_description opts("waggle crowd SCENARIO... [options]");
  opts.add_options()
      ("help,h", "show this help")
      ("set", po::value<std::vector<std::string>>(&sets)->composing()->value_name("KEY=VALUE"),
       "override a scenario key in every scenario (repeatable)")
      ("seed", po::value<std::string>()->value_name("N"), "base seed (run.seed)")
      ("runs", po::value<std::string>()->value_name("N"), "replications per scenario (run.runs)")
      ("ticks", po::value<std::string>()->value_name("N"), "ticks per run (run.ticks)")
      ("radius", po::value<double>()->default_value(1.0)->value_name("M"),
       "r: the crowd radius around the most-targeted cell and around a pickup (m, > 0)")
      ("every", po::value<std::int64_t>()->default_value(5000)->value_name("TICKS"),
       "rows of crowd.md's tables over time: one per this many ticks (crowd.csv has every interval)")
      ("out,o", po::value<std::string>()->default_value("out/crowd")->value_name("DIR"), "output folder")
      ("force", "replace an output folder waggle made (not the current folder, nor one holding an input)");
  add_replication_options(opts, "");
  return opts;
}

int crowd_command(const std::vector<std::string>& args) {
  std::vector<std::string> sets;
  const po::options_description opts = crowd_options(sets);
  po::variables_map vm = parse_with_positional(args, opts, "scenario", po::value<std::vector<std::string>>(), -1);
  if (vm.count("quiet")) quiet_logs();
  if (vm.count("help")) {
    std::cout
        << "Runs scenarios (sync mode) with the crowd probe and writes crowd.md and crowd.csv to --out.\n"
           "Measured every tick, reported per sampled interval and per whole run, as means over runs:\n"
           "  target_crowd          robots within r of the centre of the most-targeted cell (the cell most\n"
           "                        robots heading for a block aim at; ties: lowest index)\n"
           "  target_robots         robots heading for that cell\n"
           "  blocked_share         of robot-ticks exploring or heading for a block or the nest, the share\n"
           "                        in which the robot did not move (its step did not fit)\n"
           "  avoiding_share        ... in which its avoidance turned it (a body or wall ahead within its\n"
           "                        sensing range)\n"
           "  crowded_pickup_share  pickups made with at least 3 other robots within r\n"
           "  escape_ticks          ticks a robot heading home with a block needs to get r from where it\n"
           "                        picked it up\n"
           "  delivered_per_packet  frames delivered per broadcast (receivers after the channel)\n"
           "  offered_per_packet    links in range per broadcast (receivers before the channel)\n"
           "The probe only reads; results and hashes equal those of `waggle run`.\n\n"
        << opts << "\n";
    return 0;
  }
  if (!vm.count("scenario")) throw UsageError("no scenario file given (e.g. waggle crowd scenarios/set9.ini)");
  const int jobs = jobs_option(vm);
  const double radius = vm["radius"].as<double>();
  if (!(radius > 0.0) || !std::isfinite(radius) || radius > 1000.0) {
    throw UsageError("--radius must be a distance in metres, > 0 and <= 1000");
  }
  const std::int64_t every = vm["every"].as<std::int64_t>();
  if (every < 1) throw UsageError("--every must be a number of ticks >= 1");

  std::vector<Override> overrides;
  std::string command = "waggle crowd";
  for (const std::string& f : vm["scenario"].as<std::vector<std::string>>()) command += " " + f;
  const std::string reading = take_run_options(vm, {"seed", "runs", "ticks"}, sets, overrides, command);
  if (!vm["radius"].defaulted()) command += " --radius " + core::format_number(radius);
  if (!vm["every"].defaulted()) command += " --every " + std::to_string(every);
  command += " --out " + vm["out"].as<std::string>();
  const std::uint64_t memory_limit = memory_limit_option(vm);
  const std::vector<Scenario> scenarios =
      load_scenarios(vm["scenario"].as<std::vector<std::string>>(), overrides, reading);
  for (const Scenario& s : scenarios) {
    if (s.model.run.mode != TickMode::kSync) {
      throw UsageError(s.name + ": run.mode: the crowd probe needs sync mode (every robot ticks at once)");
    }
  }
  check_memory(scenarios, jobs, memory_limit);

  const fs::path out = vm["out"].as<std::string>();
  std::vector<std::string> inputs = vm["scenario"].as<std::vector<std::string>>();
  for (const Scenario& s : scenarios) inputs.insert(inputs.end(), s.inputs.begin(), s.inputs.end());
  std::optional<OutputDir> output;
  try {
    output.emplace(OutputDir::open(out, vm.count("force") > 0, inputs, "waggle crowd"));
  } catch (const OutputError& e) {
    throw UsageError(e.what());
  }
  const std::vector<RunSpec> specs = plan_runs(scenarios, {});
  spdlog::info("crowd: {} condition(s), {} run(s), {} job(s), output in {}", scenarios.size(), specs.size(), jobs,
               out.string());
  Progress progress("crowd", vm.count("quiet") > 0);
  ExecuteOptions eo;
  eo.jobs = jobs;
  eo.write_run_files = false;
  eo.crowd_radius_m = radius;
  eo.stop = &install_interrupt_handler();
  eo.on_run_done = [&](std::size_t done, std::size_t total) { progress.update(done, total); };
  const std::vector<RunRecord> records = execute(scenarios, specs, eo);
  if (eo.stop->load()) {
    const std::size_t complete = complete_runs(records);
    std::cerr << "waggle crowd: "
              << interrupted_message(complete, records.size(),
                                     output->staging() ? "the old results in " + out.string() + " are untouched"
                                                       : "no tables were written")
              << "\n";
    return kInterruptedExit;
  }
  const std::vector<ConditionCrowd> conds = gather(scenarios, records);
  const fs::path dir = output->path();
  write_file_atomic(dir / "crowd.csv", crowd_csv(conds));
  const std::string md = crowd_markdown(conds, command, radius, every);
  write_file_atomic(dir / "crowd.md", md);
  output->commit();
  std::cout << md;
  return 0;
}

}  // namespace

WAGGLE_COMMAND("crowd", "measure crowding around targeted cells (jams, blocked robots, receivers per packet)",
               crowd_command);

}  // namespace waggle::cli
