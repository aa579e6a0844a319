// waggle channel: check a channel spec, list the stages, or sample one link.
//   waggle channel check "range(2) | bernoulli(0.1)"
//   waggle channel stages
//   waggle channel sample "gilbert(loss=0.3, burst=5)" --distance 1 --packets 100000

#include <boost/program_options.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "cli/command.h"
#include "core/fmath.h"
#include "net/channel.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;

// Packets `channel sample` sends at most: about ten seconds for a long pipeline.
constexpr long kMaxPackets = 100'000'000;

constexpr const char* kUsage =
    "usage: waggle channel check SPEC\n"
    "       waggle channel stages\n"
    "       waggle channel sample SPEC [--distance M] [--packets N] [--seed S]";

std::unique_ptr<net::Channel> parse_or_usage(const std::string& spec) {
  try {
    return net::parse_channel(spec);
  } catch (const net::ChannelSpecError& e) {
    throw UsageError(e.what());
  }
}

int check_command(const std::vector<std::string>& args) {
  if (args.size() != 1) throw UsageError(std::string("expected one SPEC (quote it)\n") + kUsage);
  const auto c = parse_or_usage(args[0]);
  std::cout << "channel " << c->describe() << "\n"
            << "reach_m " << c->reach_m() << "\n";
  if (c->deterministic())
    std::cout << "latency " << c->constant_latency().to_string() << " (fixed)\n";
  if (c->collide_airtime() > core::Time{})
    std::cout << "airtime " << c->collide_airtime().to_string() << "\n";
  return 0;
}

int stages_command() {
  for (const net::StageInfo& s : net::known_stages()) {
    std::string name(s.name);
    name.resize(std::max<std::size_t>(name.size(), 12), ' ');
    std::cout << name << s.synopsis << "\n";
  }
  return 0;
}

int sample_command(const std::vector<std::string>& args) {
  po::options_description opts("waggle channel sample SPEC");
  opts.add_options()("help,h", "show this help")(
      "distance", po::value<double>()->default_value(1.0), "link length, m")(
      "packets", po::value<std::string>()->default_value("100000"),
      "packets to send over the link, 1 to 100000000")(
      "seed", po::value<std::string>()->default_value("1"), "run seed, 0 to 18446744073709551615")(
      "frame-bytes", po::value<int>()->default_value(6),
      "length of each frame sent, 0 to 32 (the paper's packet: 6)")(
      "math", po::value<std::string>()->default_value("portable"),
      "the draws' log and pow: libm or portable (as run.math)")(
      "spec", po::value<std::string>(), "channel spec");
  po::positional_options_description pos;
  pos.add("spec", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(opts).positional(pos).run(), vm);
  if (vm.count("help")) {
    std::cout << "Sends packets over one link (node 0 -> node 1) and reports what arrived.\n"
                 "A collide stage is not applied: one link carries no overlapping frames\n"
                 "(collisions need other senders; waggle run applies them).\n\n"
              << opts << "\n";
    return 0;
  }
  if (!vm.count("spec")) throw UsageError(std::string("missing SPEC\n") + kUsage);
  const double d = vm["distance"].as<double>();
  if (!(d >= 0.0) || !std::isfinite(d)) throw UsageError("--distance must be >= 0 m");
  const std::string& packets = vm["packets"].as<std::string>();
  long n = 0;
  const auto [end, ec] = std::from_chars(packets.data(), packets.data() + packets.size(), n);
  if (ec != std::errc() || end != packets.data() + packets.size() || n < 1 || n > kMaxPackets) {
    throw UsageError("--packets must be an integer from 1 to " + std::to_string(kMaxPackets) +
                     ", got \"" + packets + "\"");
  }
  const int frame_bytes = vm["frame-bytes"].as<int>();
  if (frame_bytes < 0 || frame_bytes > static_cast<int>(net::kMaxFrameBytes))
    throw UsageError("--frame-bytes must be from 0 to " + std::to_string(net::kMaxFrameBytes));
  const std::vector<std::uint8_t> zeros(static_cast<std::size_t>(frame_bytes), 0);
  const net::Frame sent(zeros);
  const std::string& math = vm["math"].as<std::string>();
  if (math != "libm" && math != "portable") throw UsageError("--math must be libm or portable, got \"" + math + "\"");
  const core::fm::ModeScope scope(math == "portable" ? core::fm::Mode::kPortable : core::fm::Mode::kLibm);
  auto c = parse_or_usage(vm["spec"].as<std::string>());
  // Read here, not by Boost: its unsigned parse turns "-1" into 2^64 - 1.
  const std::string& seed_text = vm["seed"].as<std::string>();
  std::uint64_t seed = 0;
  const auto [seed_end, seed_ec] = std::from_chars(seed_text.data(), seed_text.data() + seed_text.size(), seed);
  if (seed_ec != std::errc() || seed_end != seed_text.data() + seed_text.size() || seed_text.empty()) {
    throw UsageError("--seed must be a whole number from 0 to 18446744073709551615, got \"" + seed_text + "\"");
  }
  c->reset(seed);
  long delivered = 0, corrupted = 0, duplicated = 0, bursts = 0;
  bool prev_lost = false;
  double latency_sum_s = 0;
  std::vector<long> lost_by(c->stage_count(), 0);
  for (long i = 0; i < n; ++i) {
    net::Verdict v;
    v.bytes = sent;
    c->evaluate(net::LinkInput{0, 1, d * d, core::Time{}}, v);
    if (v.delivered) {
      ++delivered;
      corrupted += v.corrupted;
      duplicated += v.duplicated;
      latency_sum_s += v.latency.seconds();
    } else {
      ++lost_by[v.cause];
      if (!prev_lost) ++bursts;
    }
    prev_lost = !v.delivered;
  }
  const long lost = n - delivered;
  std::cout << "channel " << c->describe() << "\n"
            << "packets " << n << "\n"
            << "delivered " << delivered << "\n"
            << "lost " << lost << " (" << static_cast<double>(lost) / static_cast<double>(n)
            << ")\n";
  for (std::size_t i = 0; i < lost_by.size(); ++i) {
    if (lost_by[i] > 0) std::cout << "lost_by " << c->stage(i).name() << " " << lost_by[i] << "\n";
  }
  if (bursts > 0)
    std::cout << "mean_burst " << static_cast<double>(lost) / static_cast<double>(bursts) << "\n";
  std::cout << "corrupted " << corrupted << "\n"
            << "duplicated " << duplicated << "\n";
  if (delivered > 0)
    std::cout << "mean_latency_s " << latency_sum_s / static_cast<double>(delivered) << "\n";
  if (c->collide_airtime() > core::Time{}) {
    std::cout << "collisions not sampled: one link carries no overlapping frames (collide("
              << c->collide_airtime().to_string() << ") applies in waggle run)\n";
  }
  if (c->uses_layout()) {
    std::cout << "occlusion not sampled: one link has no other bodies between its ends (occlude applies in "
                 "waggle run)\n";
  }
  return 0;
}

int channel_command(const std::vector<std::string>& args) {
  if (args.empty())
    throw UsageError(std::string("missing action (check, stages or sample)\n") + kUsage);
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "check") return check_command(rest);
  if (args[0] == "stages") return stages_command();
  if (args[0] == "sample") return sample_command(rest);
  if (args[0] == "--help" || args[0] == "-h") {
    std::cout << "Checks channel specs and samples channel models.\n\n"
              << kUsage << "\n\n"
              << "sample sends N packets (1 to " << kMaxPackets
              << ", default 100000) over one link of M metres\n"
                 "(default 1) and counts what arrives. A collide stage is not applied there:\n"
                 "one link carries no overlapping frames (waggle run applies collisions).\n\n"
                 "stages:\n";
    return stages_command();
  }
  throw UsageError("unknown action \"" + args[0] + "\" (expected check, stages or sample)");
}

}  // namespace

WAGGLE_COMMAND("channel", "check a channel spec, list its stages, or sample one link",
               channel_command);

}  // namespace waggle::cli
