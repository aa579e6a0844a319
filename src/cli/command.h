#pragma once
// Subcommand registry. Each subcommand lives in its own file and registers
// itself with WAGGLE_COMMAND; main dispatches on the first argument.
//
// A command receives its own arguments (argv without "waggle <name>") and
// returns the process exit code: 0 success, 1 failure while running, 2 bad
// usage or bad input (with a one-line message on stderr naming the fault).

#include <stdexcept>
#include <string>
#include <vector>

namespace waggle::cli {

using CommandFn = int (*)(const std::vector<std::string>& args);

struct Command {
  const char* name;
  const char* summary;  // one line for `waggle --help`
  CommandFn run;
};

// Commands sorted by name.
const std::vector<Command>& commands();

struct CommandRegistrar {
  explicit CommandRegistrar(Command c);
};

// Thrown by commands for bad usage or input; main prints "waggle <cmd>: <what>" and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace waggle::cli

#define WAGGLE_COMMAND_CONCAT2(a, b) a##b
#define WAGGLE_COMMAND_CONCAT(a, b) WAGGLE_COMMAND_CONCAT2(a, b)
#define WAGGLE_COMMAND(name, summary, fn)                                           \
  static const ::waggle::cli::CommandRegistrar WAGGLE_COMMAND_CONCAT(kRegistrar_, \
                                                                     __LINE__){    \
      ::waggle::cli::Command{name, summary, fn}}
