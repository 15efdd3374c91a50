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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const UsageError& e) {
    std::cerr << "spatialchain: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "spatialchain: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
