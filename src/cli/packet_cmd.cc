// waggle packet: encode and decode the 6-byte belief packet by hand.
//   waggle packet encode --x 17 --y 42 --state has_block --entity 7 --tau 0.5   -> 112a03000780
//   waggle packet decode 112a03000780                                           -> one field per
//   line

#include <boost/program_options.hpp>
#include <charconv>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "cli/command.h"
#include "robots/message.h"

namespace waggle::cli {
namespace {

namespace po = boost::program_options;

constexpr const char* kUsage =
    "usage: waggle packet encode --x X --y Y --state STATE [--entity ID] [--tau T | --pheromone "
    "B]\n"
    "       waggle packet decode HEX";

std::uint8_t parse_byte(const std::string& name, const std::string& text) {
  int v = -1;
  const char* b = text.data();
  const char* e = b + text.size();
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || v < 0 || v > 255) {
    throw UsageError("--" + name + " must be an integer in 0..255, got \"" + text + "\"");
  }
  return static_cast<std::uint8_t>(v);
}

int encode_command(const std::vector<std::string>& args) {
  po::options_description opts("waggle packet encode");
  opts.add_options()("help,h", "show this help")("x", po::value<std::string>()->value_name("X"),
                                                 "cell column, 0..255 (required)")(
      "y", po::value<std::string>()->value_name("Y"), "cell row, 0..255 (required)")(
      "state", po::value<std::string>()->value_name("STATE"),
      "unknown, empty or has_block (required)")(
      "entity", po::value<std::string>()->value_name("ID")->default_value("0"),
      "block id 0..255 (0 = none)")("tau", po::value<std::string>()->value_name("T"),
                                    "pheromone in [0, 1], sent as round(T * 255)")(
      "pheromone", po::value<std::string>()->value_name("B"),
      "pheromone byte 0..255 (instead of --tau)");
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(opts).run(), vm);
  if (vm.count("help")) {
    std::cout << "Prints the 6 bytes of a packet in hex.\n\n" << opts << "\n";
    return 0;
  }
  for (const char* req : {"x", "y", "state"}) {
    if (!vm.count(req))
      throw UsageError(std::string("missing --") + req + " (see waggle packet encode --help)");
  }
  if (vm.count("tau") && vm.count("pheromone"))
    throw UsageError("give --tau or --pheromone, not both");
  robots::Packet p;
  p.x = parse_byte("x", vm["x"].as<std::string>());
  p.y = parse_byte("y", vm["y"].as<std::string>());
  const std::string state = vm["state"].as<std::string>();
  if (!robots::parse_cell_state(state, p.state)) {
    throw UsageError("--state must be unknown, empty or has_block, got \"" + state + "\"");
  }
  p.entity = parse_byte("entity", vm["entity"].as<std::string>());
  if (vm.count("tau")) {
    const std::string text = vm["tau"].as<std::string>();
    double tau = -1;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), tau);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !(tau >= 0.0 && tau <= 1.0)) {
      throw UsageError("--tau must be a number in [0, 1], got \"" + text + "\"");
    }
    p.pheromone = robots::Packet::quantize_tau(tau);
  } else if (vm.count("pheromone")) {
    p.pheromone = parse_byte("pheromone", vm["pheromone"].as<std::string>());
  }
  std::cout << net::to_hex(robots::encode(p)) << "\n";
  return 0;
}

int decode_command(const std::vector<std::string>& args) {
  if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
    std::cout
        << "Prints the fields of a packet given in hex (separators ' ', ':', '-' allowed).\n\n"
        << kUsage << "\n";
    return 0;
  }
  if (args.empty()) throw UsageError("missing HEX (e.g. waggle packet decode 112a03000780)");
  std::string text;
  for (const std::string& a : args) text += a;  // "11 2a 03 ..." may come as several arguments
  std::string bytes;
  if (!net::from_hex(text, bytes)) {
    throw UsageError("\"" + text +
                     "\" is not hex (two digits per byte; ' ', ':' and '-' may separate them)");
  }
  const std::span<const std::uint8_t> span(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                           bytes.size());
  const robots::DecodeResult r = robots::decode(span);
  if (!r.ok()) {
    throw UsageError("malformed packet " + net::to_hex(span) + " (" + std::to_string(bytes.size()) +
                     " bytes): " + std::string(robots::to_string(r.error())));
  }
  const robots::Packet& p = r.packet();
  std::cout << "x " << int{p.x} << "\n"
            << "y " << int{p.y} << "\n"
            << "state " << robots::to_string(p.state) << "\n"
            << "entity " << int{p.entity} << "\n"
            << "pheromone " << int{p.pheromone} << "\n"
            << "tau " << p.tau() << "\n";
  return 0;
}

int packet_command(const std::vector<std::string>& args) {
  if (args.empty()) throw UsageError("missing action: encode or decode (see waggle packet --help)");
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "encode") return encode_command(rest);
  if (args[0] == "decode") return decode_command(rest);
  if (args[0] == "--help" || args[0] == "-h") {
    std::cout << "Encodes and decodes the 6-byte belief packet.\n\n" << kUsage << "\n";
    return 0;
  }
  throw UsageError("unknown action \"" + args[0] + "\" (expected encode or decode)");
}

}  // namespace

WAGGLE_COMMAND("packet", "encode or decode a 6-byte belief packet (hex)", packet_command);

}  // namespace waggle::cli
