// The --set KEY=VALUE option of the commands that read a scenario (simulate, audit, experiment).
#pragma once

#include <string>
#include <vector>

#include "spatialchain/sim/scenario.h"

namespace CLI {
class App;
}

namespace spatialchain::cli {

// Adds a repeatable `--set KEY=VALUE` filling `texts`.
void AddSetOption(CLI::App* cmd, std::vector<std::string>* texts);

// The overrides of `texts`; a malformed one is a UsageError.
ScenarioOverrides ScenarioOverridesOf(const std::vector<std::string>& texts);

}  // namespace spatialchain::cli
