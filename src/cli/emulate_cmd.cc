// waggle emulate: a scenario in real time, with external programs on its radio.
//   waggle emulate scenarios/set9.ini                        real time, UDP on 127.0.0.1 (a free port, printed)
//   waggle emulate scenarios/set9.ini --listen 127.0.0.1:47800 --speed 2
//   waggle emulate scenarios/silent.ini --set "channel.spec=range(2) | bernoulli(0.3) | delay(const, 100ms)"
// External programs speak net/bridge/protocol.h (Python: net/bridge/clients/waggle_radio.py).

#include <spdlog/spdlog.h>

#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli/command.h"
#include "cli/interrupt.h"
#include "cli/run_support.h"
#include "experiment/output.h"
#include "experiment/replicate.h"
#include "experiment/runner.h"
#include "net/bridge/bridge.h"
#include "view/server.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
namespace br = net::bridge;

// "ADDR:PORT" (ADDR may be "[v6]") into its parts.
void split_listen(const std::string& text, std::string& address, unsigned short& port) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw UsageError("--listen must be ADDR:PORT (for example 127.0.0.1:47800), got '" + text + "'");
  }
  address = text.substr(0, colon);
  if (address.size() > 2 && address.front() == '[' && address.back() == ']')
    address = address.substr(1, address.size() - 2);
  const std::string p = text.substr(colon + 1);
  if (p.find_first_not_of("0123456789") != std::string::npos || p.size() > 5 || std::stoi(p) > 65535) {
    throw UsageError("--listen: the port must be a number in 0..65535, got '" + p + "'");
  }
  port = static_cast<unsigned short>(std::stoi(p));
}

nlohmann::json stats_json(const br::BridgeStats& s, const experiment::RunResult* r, double speed) {
  nlohmann::json refused = nlohmann::json::object();
  for (std::size_t c = 1; c < s.refused.size(); ++c) {
    if (s.refused[c] > 0) refused[std::string(br::error_name(static_cast<br::ErrorCode>(c)))] = s.refused[c];
  }
  nlohmann::json j = {
      {"speed", speed},
      {"wall_s", s.wall_s},
      {"simulated_s", s.simulated_s},
      {"lag_ms", {{"samples", s.lag_samples}, {"max", s.lag_max_ms}, {"mean", s.lag_mean_ms}, {"p50", s.lag_p50_ms},
                  {"p95", s.lag_p95_ms}, {"p99", s.lag_p99_ms}}},
      {"datagrams", s.datagrams},
      {"requests", {{"hello", s.hello}, {"move", s.move}, {"send", s.send}, {"bye", s.bye}}},
      {"sends_refused_same_slot", s.sends_refused_same_slot},
      {"frames_out", s.frames_out},
      {"refused", refused},
      {"refused_total", s.refused_total},
      {"error_replies", s.error_replies},
      {"error_replies_suppressed", s.error_replies_suppressed},
      {"send_failures", s.send_failures},
      {"nodes_joined", s.nodes_joined},
      {"nodes_left", s.nodes_left},
  };
  if (r != nullptr) {
    j["run"] = {{"blocks", r->blocks}, {"inaccuracies", r->inaccuracies}, {"sent", r->medium.sent},
                {"delivered", r->medium.delivered}, {"lost", r->medium.lost}, {"integrated", r->comm.integrated},
                {"rejected_stale", r->comm.rejected_stale}, {"rejected_malformed", r->comm.rejected_malformed}};
  }
  return j;
}

po::options_description emulate_options() {
  po::options_description opts("waggle emulate SCENARIO [options]");
  opts.add_options()
      ("help,h", "show this help")
      ("listen", po::value<std::string>()->default_value("127.0.0.1:0")->value_name("ADDR:PORT"),
       "UDP address external nodes send to (loopback unless told otherwise; port 0: a free one, printed)")
      ("speed", po::value<double>()->default_value(1.0)->value_name("X"),
       "simulated time runs X times the wall clock (1: real time)")
      ("ticks", po::value<std::string>()->value_name("N"), "ticks of the run (run.ticks)")
      ("seed", po::value<std::string>()->value_name("N"), "base seed (run.seed)")
      ("set", po::value<std::vector<std::string>>()->composing()->value_name("KEY=VALUE"), "override a key")
      ("pcap", po::value<std::string>()->value_name("FILE"), "write every transmission, external nodes' too (each record: a 12-byte header with the sender, then "
       "the frame; tools/wireshark/waggle.lua decodes it)")
      ("trace", po::value<std::string>()->value_name("FILE"), "write every link verdict (CSV)")
      ("stats", po::value<std::string>()->value_name("FILE"),
       "write the emulator's figures (lag percentiles, datagrams, refusals) and the run's totals as JSON")
      ("view", "watch the run in the browser as it runs (as waggle view --live: at the run's end the figures come "
               "at once and the page stays served until Ctrl-C); the recording holds the external nodes' positions, "
               "not their broadcasts")
      ("view-port", po::value<int>()->default_value(0)->value_name("N"), "--view: the page's port (0: a free one)")
      ("record-every", po::value<int>()->default_value(5)->value_name("N"), "--view: ticks between frames")
      ("record-beliefs", po::value<std::string>()->default_value("-1")->value_name("IDS"),
       "--view: record these robots' beliefs: ids separated by commas (0,5,7), all, or -1 for none")
      ("force", "replace existing --pcap, --trace or --stats files (never an input of the command)")
      ("quiet,q", "print only the listening line and the figures");
  add_reading_option(opts);
  return opts;
}

// The --stats, --pcap and --trace paths, checked before anything listens or
// runs: never an input (the scenario, its bases, the reading), never each
// other, an existing file only with --force (experiment::check_output_file).
struct EmulateOutputs {
  std::string stats, pcap, trace;
};

EmulateOutputs checked_outputs(const po::variables_map& vm, const std::vector<std::string>& inputs) {
  experiment::OutputFileRule rule;
  rule.force = vm.count("force") > 0;
  std::vector<std::pair<std::string, std::filesystem::path>> outputs;
  const auto writable = [&](const char* option) {
    if (!vm.count(option)) return std::string();
    const std::string path = vm[option].as<std::string>();
    try {
      experiment::check_output_file(std::string("--") + option, path, inputs, rule);
    } catch (const experiment::OutputError& e) {
      throw UsageError(e.what());
    }
    outputs.emplace_back(std::string("--") + option, path);
    return path;
  };
  EmulateOutputs out;
  out.stats = writable("stats");
  out.pcap = writable("pcap");
  out.trace = writable("trace");
  try {
    experiment::check_distinct_outputs(outputs);
  } catch (const experiment::OutputError& e) {
    throw UsageError(e.what());
  }
  return out;
}

// The lines printed at the end: the lag, the datagrams and, for a run that
// finished, its totals.
void print_figures(const br::BridgeStats& st, double speed, const experiment::RunResult* result) {
  std::printf("emulate: %.1f s simulated in %.1f s of wall clock (speed %g); lag behind the wall clock over %llu "
              "event times: max %.2f ms, p50 %.2f, p95 %.2f, p99 %.2f ms\n",
              st.simulated_s, st.wall_s, speed, static_cast<unsigned long long>(st.lag_samples), st.lag_max_ms,
              st.lag_p50_ms, st.lag_p95_ms, st.lag_p99_ms);
  std::printf("emulate: %llu datagrams (%llu refused, %llu error replies, %llu suppressed), %llu %s joined, "
              "%llu sends (%llu refused: one per tick slot), %llu frames out\n",
              static_cast<unsigned long long>(st.datagrams), static_cast<unsigned long long>(st.refused_total),
              static_cast<unsigned long long>(st.error_replies),
              static_cast<unsigned long long>(st.error_replies_suppressed),
              static_cast<unsigned long long>(st.nodes_joined), st.nodes_joined == 1 ? "node" : "nodes",
              static_cast<unsigned long long>(st.send),
              static_cast<unsigned long long>(st.sends_refused_same_slot),
              static_cast<unsigned long long>(st.frames_out));
  if (result != nullptr) {
    std::printf("run: B %llu, I %llu; radio: %llu sent, %llu delivered, %llu lost\n",
                static_cast<unsigned long long>(result->blocks), static_cast<unsigned long long>(result->inaccuracies),
                static_cast<unsigned long long>(result->medium.sent),
                static_cast<unsigned long long>(result->medium.delivered),
                static_cast<unsigned long long>(result->medium.lost));
  }
  std::fflush(stdout);
}

// --stats: the emulator's figures and the run's totals as JSON, written
// whole or not at all.
void write_stats(const std::string& path, const br::BridgeStats& st, const experiment::RunResult* result,
                 double speed) {
  const std::string tmp = path + ".partial";
  {
    std::ofstream out(tmp);
    out << stats_json(st, result, speed).dump(2) << "\n";
    if (!out) throw std::runtime_error("--stats: cannot write " + path);
  }
  std::filesystem::rename(tmp, path);
}

int emulate_command(const std::vector<std::string>& args) {
  const po::options_description opts = emulate_options();
  po::variables_map vm = parse_with_positional(args, opts, "scenario", po::value<std::string>(), 1);
  if (vm.count("help")) {
    std::cout << "Runs SCENARIO (its first replication) paced to the wall clock and lets external programs join its\n"
                 "radio as nodes over UDP: they join, move, send frames and receive what the channel delivers to\n"
                 "them, beside the simulated robots (datagrams: net/bridge/protocol.h; a Python client:\n"
                 "net/bridge/clients/waggle_radio.py). Prints how far it lagged the wall clock.\n\n"
              << opts;
    return 0;
  }
  if (!vm.count("scenario")) throw UsageError("no scenario given (e.g. waggle emulate scenarios/set9.ini)");
  const double speed = vm["speed"].as<double>();
  if (!(speed > 0 && speed <= 1e6)) throw UsageError("--speed must be in (0, 1e6]");
  br::BridgeOptions bo;
  split_listen(vm["listen"].as<std::string>(), bo.address, bo.port);
  bo.speed = speed;

  std::vector<scenario::Override> overrides = ticks_seed_and_sets(vm);
  if (vm.count("view")) {  // checked with the scenario's keys
    overrides.emplace_back("output.record_every=" + std::to_string(vm["record-every"].as<int>()), "--record-every");
    overrides.emplace_back("output.record_beliefs=" + vm["record-beliefs"].as<std::string>(), "--record-beliefs");
  }
  const scenario::Scenario s =
      load_scenarios({vm["scenario"].as<std::string>()}, overrides, reading_option(vm))
          .front();
  scenario::ModelConfig cfg = s.model;
  cfg.run.seed = experiment::replication_seed(s.model.run.seed, s.seed_name.empty() ? s.name : s.seed_name, 0);

  std::vector<std::string> inputs = {vm["scenario"].as<std::string>()};
  inputs.insert(inputs.end(), s.inputs.begin(), s.inputs.end());
  const EmulateOutputs files = checked_outputs(vm, inputs);
  const std::string& stats_path = files.stats;

  static constexpr std::string_view kNotice =
      "\nwaggle emulate: interrupted; ending the run (interrupt again to quit at once)\n";
  const std::atomic<bool>& interrupt = install_interrupt_handler(&kNotice);
  // With --view the page outlives the run: an interrupt stops the server,
  // which then ends the run (halt).
  std::atomic<bool> halt{false};
  const bool view_it = vm.count("view") > 0;
  const std::atomic<bool>& stop = view_it ? halt : interrupt;
  bo.stop = &stop;
  bo.on_warning = [](const std::string& m) { spdlog::warn("{}", m); };
  std::unique_ptr<br::Bridge> bridge;
  try {
    bridge = std::make_unique<br::Bridge>(bo);
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
  experiment::RunOptions o;
  o.stop = &stop;
  o.driver = bridge.get();
  o.pcap_path = files.pcap;
  o.trace_path = files.trace;
  o.record_every = s.record_every;
  o.record_beliefs = scenario::belief_robots(s);
  std::cout << "waggle emulate: " << s.name << " (" << cfg.run.ticks << " ticks of " << cfg.run.tick_ms << " ms, "
            << cfg.robots.count << " robots, channel " << cfg.channel.effective_spec() << ") at " << speed
            << "x on udp " << bridge->endpoint() << " (Ctrl-C to stop)" << std::endl;

  experiment::RunResult result;
  bool finished = true;
  std::string run_error;
  const auto run = [&](experiment::RunOptions& opts) {
    try {
      result = experiment::run_once(cfg, opts);
    } catch (const experiment::RunAbandoned& e) {
      finished = false;
      std::cerr << "waggle emulate: " << e.what() << "\n";
    } catch (const std::exception& e) {
      finished = false;
      run_error = e.what();
    }
  };
  // The figures (and --stats) once the run is over: at its end, or with
  // --view when it ends by itself while the page stays served. Returns the
  // exit status.
  bool reported = false;
  std::string report_error;
  const auto report = [&] {
    reported = true;
    if (!run_error.empty()) return;
    const br::BridgeStats st = bridge->stats();
    print_figures(st, speed, finished && !vm.count("quiet") ? &result : nullptr);
    try {
      if (!stats_path.empty()) write_stats(stats_path, st, finished ? &result : nullptr, speed);
    } catch (const std::exception& e) {
      report_error = e.what();
    }
  };
  if (view_it) {
    const int view_port = vm["view-port"].as<int>();
    if (view_port < 0 || view_port > 65535) throw UsageError("--view-port must be in 0..65535");
    static constexpr std::string_view kEndedNotice = "\nwaggle emulate: stopping the server (the run had ended)\n";
    LiveServing ls;
    ls.who = "waggle emulate";
    ls.speed = speed;
    ls.pace_tick_ms = 0;  // the bridge paces the run
    ls.serve.port = static_cast<unsigned short>(view_port);
    ls.serve.stop = &interrupt;
    ls.serve.on_listening = [](const std::string& url) {
      std::cout << "waggle emulate: the run is shown at " << url << std::endl;
    };
    ls.run = [&](experiment::RunOptions& opts) {
      run(opts);  // catches what the run throws: rethrown here for serve_live
      if (!run_error.empty()) throw std::runtime_error(run_error);
      if (!finished) throw experiment::RunAbandoned("the run was interrupted");
    };
    ls.on_end = report;  // the figures now, not at Ctrl-C
    ls.notice_after_end = &kEndedNotice;
    const LiveOutcome done = serve_live(ls, o, halt);
    if (!done.error.empty() && run_error.empty()) run_error = done.error;
  } else {
    run(o);
  }
  if (!run_error.empty()) {
    std::cerr << "waggle emulate: the run failed: " << run_error << "\n";
    return 1;
  }
  if (!reported) report();
  if (!report_error.empty()) {
    std::cerr << "waggle emulate: " << report_error << "\n";
    return 1;
  }
  return finished ? 0 : kInterruptedExit;
}

}  // namespace

WAGGLE_COMMAND("emulate", "run a scenario in real time with external programs on its radio (UDP, loopback)",
               emulate_command);

}  // namespace waggle::cli
