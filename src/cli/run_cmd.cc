// waggle run SCENARIO... : replications of one or more scenarios, with
// per-run outputs and per-condition statistics.

#include <iostream>
#include <optional>

#include <boost/program_options.hpp>
#include <spdlog/spdlog.h>

#include "cli/command.h"
#include "cli/interrupt.h"
#include "cli/run_support.h"
#include "experiment/output.h"
#include "experiment/replicate.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace experiment;
using namespace scenario;

// The options of `waggle run`; --set values go to `sets`.
po::options_description run_options(std::vector<std::string>& sets) {
  po::options_description opts("waggle run SCENARIO... [options]");
  opts.add_options()("help,h", "show this help")("help-config", "list every scenario key (same as `waggle keys`)")(
      "set", po::value<std::vector<std::string>>(&sets)->composing()->value_name("KEY=VALUE"),
      "override a scenario key (repeatable), e.g. --set comm.beta_send=0.3")(
      "channel", po::value<std::string>()->value_name("SPEC"), "shorthand for --set channel.spec=SPEC")(
      "seed", po::value<std::string>()->value_name("N"), "base seed (run.seed)")(
      "runs", po::value<std::string>()->value_name("N"), "replications per scenario (run.runs)")(
      "ticks", po::value<std::string>()->value_name("N"), "ticks per run (run.ticks)")(
      "threads", po::value<std::string>()->value_name("N"),
      "threads inside each run (run.threads; needs run.update = two_phase; results do not depend on it)")(
      "out,o", po::value<std::string>()->default_value("out")->value_name("DIR"), "output folder")(
      "force",
      "replace an output folder waggle made (not the current folder, nor one holding an input); the "
      "old results stay until the new ones are complete")("pcap", po::value<std::string>()->value_name("FILE"),
                                                          "write each run's transmissions to FILE in its run folder (pcap; each record a 12-byte header "
                                                          "with the sender, then the frame: tools/wireshark/waggle.lua)")(
      "trace", po::value<std::string>()->value_name("FILE"),
      "write each run's link verdicts to FILE in its run folder")(
      "record", po::value<std::string>()->value_name("FILE"),
      "record each run to FILE in its run folder, for `waggle view` (output.record)")(
      "record-every", po::value<std::string>()->value_name("N"),
      "ticks between recorded frames (output.record_every, default 5)")(
      "record-beliefs", po::value<std::string>()->value_name("IDS"),
      "also record these robots' belief grids: ids separated by commas (0,5,7) or all (output.record_beliefs, "
      "default none)");
  add_replication_options(opts, "");
  return opts;
}

int run_command(const std::vector<std::string>& args) {
  std::vector<std::string> sets;
  const po::options_description opts = run_options(sets);
  po::variables_map vm = parse_with_positional(args, opts, "scenario", po::value<std::vector<std::string>>(), -1);
  if (vm.count("quiet")) quiet_logs();
  if (vm.count("help")) {
    std::cout << "Runs replications of scenario files (or suites) and writes, under --out:\n"
                 "  <scenario>/run_NNN/series.csv, summary.json, timing.json   per run\n"
                 "  conditions.csv, table.md, runs.csv, blocks_over_time.csv\n\n"
              << opts << "\n";
    return 0;
  }
  if (vm.count("help-config")) {
    const Scenario defaults;
    for (const auto& k : key_table()) std::cout << k.name << " = " << k.get(defaults) << "    # " << k.help << "\n";
    return 0;
  }
  if (!vm.count("scenario")) throw UsageError("no scenario file given (e.g. waggle run scenarios/set9.ini)");
  const int jobs = jobs_option(vm);

  std::vector<Override> overrides;
  for (const auto& [option, key] : {std::pair{"channel", "channel.spec"},
                                    {"seed", "run.seed"},
                                    {"runs", "run.runs"},
                                    {"ticks", "run.ticks"},
                                    {"threads", "run.threads"},
                                    {"pcap", "output.pcap"},
                                    {"trace", "output.trace"},
                                    {"record", "output.record"},
                                    {"record-every", "output.record_every"},
                                    {"record-beliefs", "output.record_beliefs"}}) {
    if (vm.count(option)) add_shorthand(overrides, std::string("--") + option, key, vm[option].as<std::string>());
  }
  overrides.insert(overrides.end(), sets.begin(), sets.end());
  const std::uint64_t memory_limit = memory_limit_option(vm);
  const std::vector<Scenario> scenarios = load_scenarios(vm["scenario"].as<std::vector<std::string>>(), overrides,
                                                         reading_option(vm));
  check_memory(scenarios, jobs, memory_limit);

  const fs::path out = vm["out"].as<std::string>();
  // --force replaces only a folder waggle made, never the current folder or
  // one holding a file this command reads; the new results are written to a
  // staging folder beside the old ones and swapped in when complete.
  std::vector<std::string> inputs = vm["scenario"].as<std::vector<std::string>>();
  for (const Scenario& s : scenarios) inputs.insert(inputs.end(), s.inputs.begin(), s.inputs.end());
  std::optional<OutputDir> output;
  try {
    output.emplace(OutputDir::open(out, vm.count("force") > 0, inputs, "waggle run"));
  } catch (const OutputError& e) {
    throw UsageError(e.what());
  }
  const fs::path dir = output->path();  // the staging folder while replacing
  const std::vector<RunSpec> specs = plan_runs(scenarios, dir);
  spdlog::info("{} scenario(s), {} run(s), {} job(s), output in {}", scenarios.size(), specs.size(), jobs,
               out.string());
  Progress progress("run", vm.count("quiet") > 0);
  ExecuteOptions eo;
  eo.jobs = jobs;
  eo.stop = &install_interrupt_handler();
  eo.on_run_done = [&](std::size_t done, std::size_t total) { progress.update(done, total); };
  const std::vector<RunRecord> records = execute(scenarios, specs, eo);
  if (eo.stop->load()) {
    const std::size_t complete = complete_runs(records);
    std::cerr << "waggle run: "
              << interrupted_message(complete, records.size(),
                                     output->staging()
                                         ? "the old results in " + out.string() + " are untouched"
                                         : "each finished run's folder under " + out.string() +
                                               " holds its summary.json; no tables were written")
              << "\n";
    return kInterruptedExit;
  }

  const std::vector<ConditionStats> stats = condition_stats(scenarios, records);
  write_file_atomic(dir / "runs.csv", runs_csv(scenarios, records));
  write_file_atomic(dir / "blocks_over_time.csv", blocks_over_time_csv(stats));
  write_file_atomic(dir / "conditions.csv", conditions_csv(stats));
  const std::string table = conditions_markdown(stats);
  write_file_atomic(dir / "table.md", table);
  output->commit();
  std::cout << table;
  return 0;
}

}  // namespace

WAGGLE_COMMAND("run", "run replications of scenario files and summarise them", run_command);

}  // namespace waggle::cli
