// Options shared by the compare, bench and demo commands.
#pragma once

#include <string>

#include "spatialchain/apps/comparison.h"

namespace CLI {
class App;
}

namespace spatialchain::cli {

struct CompareArgs {
  std::string robot;     // empty: the default robot
  std::string problems = "default";
  std::string backends;  // comma-separated; empty: all
  int repeats = 3;
  int max_iterations = 200;
  bool json = false;
  bool per_problem = false;
};

void AddCompareOptions(CLI::App* cmd, CompareArgs* args);
// Loads the robot, builds the problem set, runs the comparison. Bad values → UsageError.
ComparisonReport RunCompareArgs(const CompareArgs& args);

}  // namespace spatialchain::cli
