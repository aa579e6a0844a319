// waggle keys: every scenario key with its default, unit and meaning.

#include <iomanip>
#include <iostream>

#include <boost/program_options.hpp>

#include "cli/command.h"
#include "scenario/scenario.h"

namespace waggle::cli {
namespace {

int keys_command(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  po::options_description opts("waggle keys [--ini]");
  opts.add_options()("help,h", "show this help")("ini", "print the defaults as a scenario file instead");
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(opts).run(), vm);
  if (vm.count("help")) {
    std::cout << "Lists every scenario key (section.key) with its default, unit and meaning.\n\n" << opts << "\n";
    return 0;
  }
  const scenario::Scenario defaults;
  if (vm.count("ini")) {
    std::cout << scenario::to_ini(defaults);
    return 0;
  }
  std::cout << std::left << std::setw(26) << "key" << std::setw(16) << "default" << std::setw(10) << "unit"
            << "meaning\n";
  for (const auto& k : scenario::key_table()) {
    if (k.name == "scenario.base") {
      std::cout << std::setw(26) << k.name << std::setw(16) << "(none)" << std::setw(10) << "" << k.help << "\n";
      continue;
    }
    std::string def = k.get(defaults);
    if (def.empty()) def = "''";
    std::cout << std::setw(26) << k.name << std::setw(16) << def << std::setw(10) << k.unit << k.help << "\n";
  }
  return 0;
}

}  // namespace

WAGGLE_COMMAND("keys", "list every scenario key with its default, unit and meaning", keys_command);

}  // namespace waggle::cli
