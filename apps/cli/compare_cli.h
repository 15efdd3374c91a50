// Options shared by the compare, bench and demo commands.
#pragma once

#include <string>
#include <vector>

#include "spatialchain/compare/comparison.h"

namespace CLI {
class App;
}

namespace spatialchain::cli {

struct CompareArgs {
  std::string robot;  // empty: the default robot
  std::string problems = "default";
  std::string backends;  // comma-separated; empty: all
  int repeats = 3;
  int max_iterations = 200;
  bool json = false;
  bool per_problem = false;
  // --problems closed-loop: the run to snap problems from.
  std::string scenario;  // empty: DefaultClosedLoopScenario()
  int seed = -1;         // replaces the scenario's seeds (>= 0)
  int pair = -1;         // forest start-goal pair (>= 0)
  int every = 20, first = 0, snaps = 20;
  std::string controller;    // whose problems are snapped (empty: the scenario's; mpc: slq-mpc)
  std::string snap_backend;  // backend of the snapped run (empty: the scenario's)
  bool cold = false;         // a fresh solver object per solve
  bool profile = false;      // time our callbacks
  int verbosity = 0;         // the backends' trace on stderr (SolverOptions::verbosity)
  std::vector<std::string> options;  // "BACKEND.NAME=VALUE"
};

void AddCompareOptions(CLI::App* cmd, CompareArgs* args);
// Loads the robot, builds the problem set, runs the comparison. Bad values → UsageError.
ComparisonReport RunCompareArgs(const CompareArgs& args);

}  // namespace spatialchain::cli
