// waggle: command-line entry. Global options, then a subcommand and its own
// options, e.g. `waggle --log-level debug run scenarios/paper.ini --jobs 2`.

#include <algorithm>
#include <cstdio>
#include <string_view>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <boost/program_options.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "cli/command.h"
#include "scenario/scenario.h"
#include "waggle/version.h"
#include "world/footbot_physics.h"

namespace po = boost::program_options;

namespace waggle::cli {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}
}  // namespace

CommandRegistrar::CommandRegistrar(Command c) {
  auto& r = registry();
  r.insert(std::upper_bound(r.begin(), r.end(), c,
                            [](const Command& a, const Command& b) { return std::string(a.name) < b.name; }),
           c);
}

const std::vector<Command>& commands() { return registry(); }

namespace {

void print_help(std::ostream& os, const po::options_description& global) {
  os << "waggle " << kVersion
     << ": discrete-event network emulation of swarm-robot foraging with byte-exact radio packets\n\n"
        "usage: waggle [global options] <command> [command options]\n\ncommands:\n";
  for (const Command& c : commands()) {
    std::string name = c.name;
    name.resize(std::max<std::size_t>(name.size(), 10), ' ');
    os << "  " << name << "  " << c.summary << "\n";
  }
  os << "\n" << global << "\n`waggle <command> --help` describes a command's options.\n"
     << "Outputs go only to --out folders waggle made (marked .waggle-output; --force replaces only what it wrote "
        "there) and to named files that are no input and, unless --force, new or waggle's own.\n";
}

// An error message as printed: control bytes other than line breaks (which
// multi-line messages such as a channel spec's caret use) escaped, and at most
// 4 kB, so a message echoing binary input cannot garble the terminal.
std::string printable(std::string_view message) {
  constexpr std::size_t kMax = 4096;
  std::string out;
  for (std::size_t k = 0; k < message.size() && k < kMax; ++k) {
    const auto c = static_cast<unsigned char>(message[k]);
    if ((c < 0x20 && c != '\n') || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (message.size() > kMax) out += " ... (message cut at 4096 bytes)";
  return out;
}

bool set_log_level(const std::string& name) {
  const auto level = spdlog::level::from_str(name);
  // from_str maps anything unknown to "off"; accept "off" only when asked for.
  if (level == spdlog::level::off && name != "off") return false;
  spdlog::set_level(level);
  return true;
}

int run_main(int argc, char** argv) {
  auto logger = spdlog::stderr_color_st("waggle");
  logger->set_pattern("[%l] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::info);

  po::options_description global("global options");
  global.add_options()
      ("help,h", "show this help")
      ("version", "print the version and git commit")
      ("log-level", po::value<std::string>()->value_name("LEVEL"),
       "trace, debug, info (default), warn, error, critical or off");
  po::options_description hidden;
  hidden.add_options()
      ("command", po::value<std::string>())
      ("args", po::value<std::vector<std::string>>());
  po::options_description all;
  all.add(global).add(hidden);
  po::positional_options_description pos;
  pos.add("command", 1).add("args", -1);

  po::variables_map vm;
  po::parsed_options parsed = po::command_line_parser(argc, argv)
                                  .options(all)
                                  .positional(pos)
                                  .allow_unregistered()
                                  .run();
  po::store(parsed, vm);
  po::notify(vm);

  if (vm.count("log-level") && !set_log_level(vm["log-level"].as<std::string>())) {
    std::cerr << "waggle: unknown log level '" << vm["log-level"].as<std::string>()
              << "' (use trace, debug, info, warn, error, critical or off)\n";
    return 2;
  }
  if (vm.count("version")) {
    std::cout << "waggle " << kVersion << " (commit " << kGitCommit << ")\n";
    return 0;
  }
  if (!vm.count("command")) {
    std::vector<std::string> stray = po::collect_unrecognized(parsed.options, po::exclude_positional);
    if (!stray.empty()) {
      std::cerr << "waggle: unknown option " << scenario::excerpt(stray.front()) << " (see waggle --help)\n";
      return 2;
    }
    print_help(vm.count("help") ? std::cout : std::cerr, global);
    return vm.count("help") ? 0 : 2;
  }

  const std::string name = vm["command"].as<std::string>();
  // Everything after the command name, in order, except the global options
  // po already consumed; a --help after the command is the command's.
  std::vector<std::string> args = po::collect_unrecognized(parsed.options, po::include_positional);
  if (!args.empty() && args.front() == name) args.erase(args.begin());
  if (vm.count("help")) args.insert(args.begin(), "--help");

  const auto& cmds = commands();
  const auto it = std::find_if(cmds.begin(), cmds.end(), [&](const Command& c) { return name == c.name; });
  if (it == cmds.end()) {
    std::cerr << "waggle: unknown command " << scenario::excerpt(name) << " (see waggle --help)\n";
    return 2;
  }
  try {
    return it->run(args);
  } catch (const UsageError& e) {
    std::cerr << "waggle " << name << ": " << printable(e.what()) << "\n";
    return 2;
  } catch (const po::error& e) {
    std::cerr << "waggle " << name << ": " << printable(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "waggle " << name << ": error: " << printable(e.what()) << "\n";
    return 1;
  }
}

}  // namespace
}  // namespace waggle::cli

int main(int argc, char** argv) {
  // Before any thread: the physics engine's banner must not reach stdout.
  waggle::world::FootbotWorld::silence_engine_banner();
  try {
    return waggle::cli::run_main(argc, argv);
  } catch (const boost::program_options::error& e) {
    std::cerr << "waggle: " << waggle::cli::printable(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "waggle: error: " << waggle::cli::printable(e.what()) << "\n";
    return 1;
  }
}
