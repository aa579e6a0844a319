// waggle view: watch a recorded run in the browser.
//   waggle view out/set9/run_000/rec.wgr                  serve it on 127.0.0.1, a free port
//   waggle view rec.wgr --port 8080 --bind 0.0.0.0        another port, every interface
//   waggle view rec.wgr --export set9.html                one self-contained page
//   waggle view --live scenarios/set9.ini --speed 10      run it and watch it as it runs

#include <spdlog/spdlog.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <thread>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/interrupt.h"
#include "cli/run_support.h"
#include "experiment/output.h"
#include "experiment/frame_image.h"
#include "experiment/recording.h"
#include "experiment/replicate.h"
#include "experiment/runner.h"
#include "view/page.h"
#include "view/server.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;

constexpr std::uintmax_t kMaxExportBytes = 64u << 20;

constexpr const char* kColours =
    "Colours: robots exploring blue, going to a believed block orange, waiting (pick-up or drop penalty)\n"
    "purple, carrying a block green (the block drawn on it); blocks brown squares; the nest pale yellow,\n"
    "the source region grey. Broadcasts of the shown tick are lines from sender to receiver: green\n"
    "integrated, light grey rejected as stale, purple discarded by the receive draw or rejected, red\n"
    "lost by a channel stage, orange collided, blue in flight or not yet read. The chosen robot\n"
    "(--record-beliefs when recording) is ringed in magenta; its beliefs are shaded by tau (blue: empty,\n"
    "magenta: block), and a magenta outline marks a ghost, a block it believes in where none is. The robot\n"
    "picked in the page is ringed in black; external nodes (waggle emulate) are cyan diamonds; a traced\n"
    "claim's relays are magenta lines and dots, its first sender ringed.\n";

// The recording at the first tick frame >= t, as JSON: what the viewer must
// show there (tests compare the page with it).
// The index of the first tick frame >= t (the last frame if none is).
std::size_t frame_at(const experiment::Recording& rec, long long t) {
  std::size_t i = 0;
  while (i + 1 < rec.ticks.size() && rec.ticks[i].tick < t) ++i;
  return i;
}

std::string frame_json(const experiment::Recording& rec, long long t) {
  const experiment::TickFrame& f = rec.ticks.at(frame_at(rec, t));
  std::map<std::string, std::uint64_t> verdicts;
  std::uint64_t links = 0;
  const auto header = nlohmann::json::parse(rec.header_json);
  for (const auto& b : f.broadcasts) {
    for (const auto& l : b.links) {
      const std::string name =
          l.verdict >= experiment::kVerdictLostBase
              ? "lost:" + header["stages"][l.verdict - experiment::kVerdictLostBase].get<std::string>()
              : experiment::kRecordVerdictNames[l.verdict];
      ++verdicts[name];
      ++links;
    }
  }
  nlohmann::ordered_json j;
  j["tick"] = f.tick;
  j["blocks"] = f.blocks;
  j["inaccuracies"] = f.inaccuracies;
  j["robots"] = f.robots.size();
  j["broadcasts"] = f.broadcasts.size();
  j["links"] = links;
  j["verdicts"] = verdicts;
  // External nodes (waggle emulate) at this tick: [id, x, y].
  nlohmann::json nodes = nlohmann::json::array();
  for (const auto& n : rec.nodes) {
    if (n.tick != f.tick) continue;
    for (const auto& node : n.nodes) nodes.push_back({node.id, node.x, node.y});
  }
  j["nodes"] = nodes;
  // Each recorded robot's beliefs rebuilt from its last keyframe, tau
  // decayed to f.tick: "beliefs" the first robot's (header belief_robot),
  // "beliefs_of" every robot's by id.
  struct Cell {
    int state;
    int block;
    double tau;
    std::int64_t tick;
  };
  const double keep = 1.0 - header["memory"]["rho"].get<double>();
  std::vector<int> robots;
  if (header.contains("belief_robots")) robots = header["belief_robots"].get<std::vector<int>>();
  else if (header.value("belief_robot", -1) >= 0) robots.push_back(header["belief_robot"].get<int>());
  nlohmann::ordered_json beliefs_of = nlohmann::ordered_json::object();
  for (int robot : robots) {
    std::map<std::uint32_t, Cell> cells;
    for (const auto& b : rec.beliefs) {
      if (b.tick > f.tick) break;
      if (b.robot != static_cast<std::uint32_t>(robot)) continue;
      if (b.keyframe) cells.clear();
      for (const auto& c : b.cells) {
        if (c.state == 0) cells.erase(c.cell);
        else cells[c.cell] = Cell{c.state, c.block, c.tau, b.tick};
      }
    }
    nlohmann::json beliefs = nlohmann::json::array();
    for (const auto& [cell, c] : cells) {
      beliefs.push_back({cell, c.state, c.block, c.tau * std::pow(keep, static_cast<double>(f.tick - c.tick))});
    }
    beliefs_of[std::to_string(robot)] = beliefs;
  }
  j["beliefs"] = robots.empty() ? nlohmann::json::array() : nlohmann::json(beliefs_of[std::to_string(robots.front())]);
  j["beliefs_of"] = beliefs_of;
  return j.dump() + "\n";
}

// --live: runs replication 0 of `scenario` on a thread, recording into a
// live feed, paced so that simulated time runs `speed` times the wall clock
// (the page can pause, step and change the speed), and serves it
// (serve_live).
int live(const std::string& scenario_path, const std::vector<scenario::Override>& overrides,
         const std::string& reading, int every, const std::string& beliefs, double speed, view::ServeOptions so) {
  std::vector<scenario::Override> all = overrides;
  all.emplace_back("output.record_every=" + std::to_string(every), "--record-every");
  all.emplace_back("output.record_beliefs=" + beliefs, "--record-beliefs");
  const scenario::Scenario s = load_scenarios({scenario_path}, all, reading).front();
  scenario::ModelConfig cfg = s.model;
  cfg.run.seed = experiment::replication_seed(s.model.run.seed, s.seed_name.empty() ? s.name : s.seed_name, 0);
  experiment::RunOptions o;
  o.record_every = s.record_every;
  o.record_beliefs = scenario::belief_robots(s);
  static constexpr std::string_view kEndedNotice = "\nwaggle view: stopping the server (the run had ended)\n";
  LiveServing ls;
  ls.who = "waggle view";
  ls.speed = speed;
  ls.pace_tick_ms = cfg.run.tick_ms;
  ls.serve = std::move(so);
  ls.serve.on_listening = [&](const std::string& url) {
    std::cout << "waggle view: live " << s.name << " (" << cfg.run.ticks << " ticks at " << speed << "x) at " << url
              << " (Ctrl-C to stop)" << std::endl;
  };
  ls.run = [&cfg](experiment::RunOptions& opts) { (void)experiment::run_once(cfg, opts); };
  ls.notice_after_end = &kEndedNotice;
  std::atomic<bool> halt{false};
  const LiveOutcome done = serve_live(ls, o, halt);
  if (!done.error.empty()) {
    std::cerr << "waggle view: the run failed: " << done.error << "\n";
    return 1;
  }
  return 0;
}

// --frame T --png FILE: the first tick frame >= T drawn, with the first
// recorded robot's beliefs.
int write_png(const experiment::Recording& rec, long long t, int width, const fs::path& file) {
  const std::size_t i = frame_at(rec, t);
  int belief_robot = -1;
  const auto header = nlohmann::json::parse(rec.header_json);
  if (header.contains("belief_robots") && header["belief_robots"].is_array() && !header["belief_robots"].empty()) {
    belief_robot = header["belief_robots"][0].get<int>();
  }
  std::string png;
  try {
    png = experiment::encode_png(experiment::draw_frame(rec, i, width, belief_robot));
  } catch (const experiment::RecordingError& e) {
    throw UsageError(std::string("--png: ") + e.what());
  }
  try {
    experiment::write_file_atomic(file, png);
  } catch (const experiment::OutputError& e) {
    throw UsageError(std::string("--png: ") + e.what());
  }
  std::cout << "waggle view: wrote " << file.string() << " (tick " << rec.ticks[i].tick << ", " << (png.size() >> 10)
            << " KiB)\n";
  return 0;
}

// The options of `waggle view`.
po::options_description view_options() {
  po::options_description opts("waggle view FILE [options]");
  opts.add_options()
      ("help,h", "show this help")
      ("port", po::value<int>()->default_value(0)->value_name("N"), "port to listen on (0: a free one, printed)")
      ("bind", po::value<std::string>()->default_value("127.0.0.1")->value_name("ADDR"),
       "address to listen on (loopback unless told otherwise)")
      ("frame", po::value<long long>()->value_name("T"),
       "print what the recording holds at tick T (the first recorded tick >= T) as JSON, and exit: counts, "
       "each broadcast's verdicts, external nodes (waggle emulate), the recorded robots' beliefs (beliefs: the first "
       "one's; beliefs_of: each by id)")
      ("png", po::value<std::string>()->value_name("FILE.png"),
       "with --frame: draw that frame as a PNG instead (the page's default layers and colours, the first "
       "recorded robot's beliefs); an existing file is replaced only if waggle drew it, or with --force")
      ("width", po::value<int>()->default_value(960)->value_name("PX"), "--png: the image's width (16..8192)")
      ("live", po::value<std::string>()->value_name("SCENARIO"),
       "run SCENARIO (its first replication) and show it as it runs, instead of a recording")
      ("speed", po::value<double>()->default_value(1.0)->value_name("X"),
       "--live: simulated time runs X times the wall clock (the page can change it)")
      ("ticks", po::value<std::string>()->value_name("N"), "--live: ticks of the run (run.ticks)")
      ("seed", po::value<std::string>()->value_name("N"), "--live: base seed (run.seed)")
      ("set", po::value<std::vector<std::string>>()->composing()->value_name("KEY=VALUE"), "--live: override a key")
      ("record-every", po::value<int>()->default_value(5)->value_name("N"), "--live: ticks between frames")
      ("record-beliefs", po::value<std::string>()->default_value("-1")->value_name("IDS"),
       "--live: record these robots' beliefs: ids separated by commas (0,5,7), all, or -1 for none")
      ("export", po::value<std::string>()->value_name("PAGE.html"),
       "write one self-contained HTML page holding the recording instead of serving it (recordings up to 64 MB); "
       "an existing file is replaced only if it is a page waggle exported, or with --force, never the recording")
      ("force", "--export, --png: replace an existing file waggle did not write");
  add_reading_option(opts, "--live: ");
  return opts;
}

int view_command(const std::vector<std::string>& args) {
  const po::options_description opts = view_options();
  po::variables_map vm = parse_with_positional(args, opts, "file", po::value<std::string>(), 1);
  if (vm.count("help")) {
    std::cout << "Shows a recording (waggle run --record FILE) in the browser: the arena to scale, the robots by\n"
                 "state, each recorded tick's broadcasts by verdict, one robot's beliefs, B and I over time.\n\n"
              << opts << "\n"
              << kColours;
    return 0;
  }
  const int port = vm["port"].as<int>();
  if (port < 0 || port > 65535) throw UsageError("--port must be in 0..65535");
  if (vm.count("live")) {
    if (vm.count("file")) throw UsageError("give a recording or --live SCENARIO, not both");
    if (vm.count("export") || vm.count("frame")) throw UsageError("--export and --frame read a recording, not --live");
    const double speed = vm["speed"].as<double>();
    if (!(speed > 0 && speed <= 1e6)) throw UsageError("--speed must be in (0, 1e6]");
    const std::vector<scenario::Override> overrides = ticks_seed_and_sets(vm);
    view::ServeOptions so;
    so.bind = vm["bind"].as<std::string>();
    so.port = static_cast<unsigned short>(port);
    static constexpr std::string_view kLiveNotice =
        "\nwaggle view: interrupted; stopping the live run and the server (interrupt again to quit at once)\n";
    so.stop = &install_interrupt_handler(&kLiveNotice);
    return live(vm["live"].as<std::string>(), overrides, reading_option(vm),
                vm["record-every"].as<int>(), vm["record-beliefs"].as<std::string>(), speed, so);
  }
  if (!vm.count("file")) throw UsageError("no recording given (e.g. waggle view out/set9/run_000/rec.wgr)");
  const std::string path = vm["file"].as<std::string>();
  if (vm.count("png") && !vm.count("frame")) throw UsageError("--png draws one frame: give --frame T");
  if (vm.count("png") && vm.count("export")) throw UsageError("give --export or --png, not both");
  if (vm.count("png")) {  // before reading anything: the picture must never replace its input
    experiment::OutputFileRule rule;
    rule.force = vm.count("force") > 0;
    rule.ours = [](const fs::path& p) { return experiment::file_holds(p, experiment::kPngSoftware); };
    try {
      experiment::check_output_file("--png", vm["png"].as<std::string>(), {path}, rule);
    } catch (const experiment::OutputError& e) {
      throw UsageError(e.what());
    }
    const int width = vm["width"].as<int>();
    if (width < 16 || width > 8192) throw UsageError("--width must be in 16..8192, got " + std::to_string(width));
  }
  if (vm.count("export")) {  // before reading anything: the page must never replace its input
    experiment::OutputFileRule rule;
    rule.force = vm.count("force") > 0;
    rule.ours = [](const fs::path& p) { return experiment::file_holds(p, "<title>waggle view</title>"); };
    try {
      experiment::check_output_file("--export", vm["export"].as<std::string>(), {path}, rule);
    } catch (const experiment::OutputError& e) {
      throw UsageError(e.what());
    }
  }
  {
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw UsageError("'" + path + "' is a folder, not a recording");
  }

  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("cannot open recording '" + path + "'");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    (void)experiment::read_recording(
        std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  } catch (const experiment::RecordingError& e) {
    throw UsageError(path + ": " + e.what());
  }

  if (vm.count("frame")) {
    if (vm["frame"].as<long long>() < 0) {
      throw UsageError("--frame must be a tick >= 0, got " + std::to_string(vm["frame"].as<long long>()));
    }
    const experiment::Recording rec = experiment::read_recording(
        std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
    if (vm.count("png")) return write_png(rec, vm["frame"].as<long long>(), vm["width"].as<int>(), vm["png"].as<std::string>());
    std::cout << frame_json(rec, vm["frame"].as<long long>());
    return 0;
  }
  if (vm.count("export")) {
    if (bytes.size() > kMaxExportBytes) {
      throw UsageError("--export: the recording is " + std::to_string(bytes.size() >> 20) +
                       " MB; a page holds at most 64 MB (record fewer ticks or a larger output.record_every)");
    }
    const fs::path page = vm["export"].as<std::string>();
    try {
      experiment::write_file_atomic(page, view::export_page(bytes));
    } catch (const experiment::OutputError& e) {
      throw UsageError(std::string("--export: ") + e.what());
    }
    std::cout << "waggle view: wrote " << page.string() << " (" << (fs::file_size(page) >> 10) << " KiB)\n";
    return 0;
  }

  view::ServeOptions so;
  so.bind = vm["bind"].as<std::string>();
  so.port = static_cast<unsigned short>(port);
  static constexpr std::string_view kViewNotice =
      "\nwaggle view: interrupted; stopping the server (interrupt again to quit at once)\n";
  so.stop = &install_interrupt_handler(&kViewNotice);
  so.on_listening = [&](const std::string& url) {
    std::cout << "waggle view: " << path << " at " << url << " (Ctrl-C to stop)" << std::endl;
  };
  view::Feed feed = view::Feed::whole(bytes);
  try {
    view::serve(feed, so);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  return 0;
}

}  // namespace

WAGGLE_COMMAND("view", "watch a recorded run in the browser (waggle run --record FILE), or export it as one page",
               view_command);

}  // namespace waggle::cli
