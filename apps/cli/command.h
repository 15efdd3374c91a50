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

// Exit codes, the same in every command (main.cc maps errors to them):
//   0  success (also --help, --version; contacts in an episode are results, not failures)
//   1  run-time failure: a check that failed (gradcheck), an output that cannot be written, an
//      internal or solver error
//   2  bad input: a command-line parse error (unknown option, bad or missing value), a UsageError,
//      or a std::invalid_argument from a loader or validator (missing, unreadable or bad file)
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// Error for a bad value given on the command line or in an input file; exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace spatialchain::cli

#define SC_REGISTER_COMMAND(ident, name, setup_fn) \
  static const bool sc_command_registered_##ident = \
      ::spatialchain::cli::RegisterCommand({name, setup_fn})
