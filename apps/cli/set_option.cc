#include "set_option.h"

#include <stdexcept>

#include <CLI/CLI.hpp>

#include "command.h"

namespace spatialchain::cli {

void AddSetOption(CLI::App* cmd, std::vector<std::string>* texts) {
  cmd->add_option("--set", *texts,
                  "change a scenario key before it is read: KEY=VALUE with a dotted key path "
                  "and a YAML value, e.g. --set controller.collision_form=faces (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

ScenarioOverrides ScenarioOverridesOf(const std::vector<std::string>& texts) {
  ScenarioOverrides overrides;
  try {
    for (const std::string& t : texts) overrides.push_back(ParseScenarioOverride(t));
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return overrides;
}

}  // namespace spatialchain::cli
