// spatialchain: the command-line front end. Subcommands live in apps/cli/cmd_*.cc.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "command.h"

namespace spatialchain::cli {

namespace {
std::vector<CommandSpec>& Registry() {
  static std::vector<CommandSpec> commands;
  return commands;
}
}  // namespace

bool RegisterCommand(CommandSpec spec) {
  Registry().push_back(std::move(spec));
  return true;
}

const std::vector<CommandSpec>& RegisteredCommands() { return Registry(); }

}  // namespace spatialchain::cli

int main(int argc, char** argv) {
  using namespace spatialchain::cli;
  CLI::App app{
      "spatialchain: whole-body-safe reactive control of mobile manipulators as a spatial "
      "trajectory along the kinematic chain, with interchangeable optimisation backends."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "spatialchain 0.1.0");
  std::vector<CommandSpec> commands = RegisteredCommands();
  std::sort(commands.begin(), commands.end(),
            [](const CommandSpec& a, const CommandSpec& b) { return a.name < b.name; });
  for (const auto& c : commands) c.setup(app);
  // The exit-code rule of every command (README "CLI reference"): see ExitCode in command.h.
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version: 0
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // CLI11's message (unknown option, bad value, missing option) and usage hint
    return kExitUsage;
  } catch (const UsageError& e) {
    std::cerr << "spatialchain: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    // Loaders and validators reject bad input files and values with invalid_argument.
    std::cerr << "spatialchain: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "spatialchain: error: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitSuccess;
}
