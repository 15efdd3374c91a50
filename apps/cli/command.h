// Subcommands of the `spatialchain` CLI register themselves here, one file each (apps/cli/).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace spatialchain::cli {

// `setup` adds one subcommand (options + callback) to the top-level app. Callbacks report
// errors by throwing; main() prints them to stderr and exits non-zero.
struct CommandSpec {
  std::string name;
  std::function<void(CLI::App& top)> setup;
};

bool RegisterCommand(CommandSpec spec);
const std::vector<CommandSpec>& RegisteredCommands();

// Error for a bad value given on the command line or in an input file; exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace spatialchain::cli

#define SC_REGISTER_COMMAND(ident, name, setup_fn) \
  static const bool sc_command_registered_##ident = \
      ::spatialchain::cli::RegisterCommand({name, setup_fn})
