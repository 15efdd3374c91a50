#include "spatialchain/apps/compare_cli.h"

#include <sstream>

#include <CLI/CLI.hpp>

#include "spatialchain/apps/command.h"
#include "spatialchain/apps/paths.h"
#include "spatialchain/formulation/robot_loader.h"

namespace spatialchain::cli {

void AddCompareOptions(CLI::App* cmd, CompareArgs* a) {
  cmd->add_option("--robot", a->robot, "URDF (default: data/robots/gen3_mobile.urdf)");
  cmd->add_option("--problems", a->problems, "problem set: default")->capture_default_str();
  cmd->add_option("--backends", a->backends,
                  "comma-separated backend ids (default: alddp,ipopt,ipopt-ss,ceres,nlopt)");
  cmd->add_option("--repeats", a->repeats, "solves per (backend, problem); time = median")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-iterations", a->max_iterations, "iteration limit of every backend")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
}

ComparisonReport RunCompareArgs(const CompareArgs& a) {
  const RobotModel robot = LoadRobotModel(a.robot.empty() ? DefaultRobotPath() : a.robot);
  std::vector<NamedProblem> problems;
  try {
    problems = MakeProblemSet(robot, a.problems);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--problems: ") + e.what());
  }
  ComparisonOptions options;
  options.repeats = a.repeats;
  options.solver.max_iterations = a.max_iterations;
  if (!a.backends.empty()) {
    options.backends.clear();
    std::stringstream ss(a.backends);
    std::string id;
    while (std::getline(ss, id, ',')) options.backends.push_back(id);
  }
  std::string why;
  if (!options.IsValid(&why)) throw UsageError("--backends: " + why);
  return RunComparison(problems, options);
}

}  // namespace spatialchain::cli
