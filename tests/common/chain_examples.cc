#include "common/chain_examples.h"

#include "spatialchain/sim/paths.h"
#include "spatialchain/compare/problem_sets.h"
#include "spatialchain/formulation/robot_loader.h"

namespace spatialchain::examples {

std::vector<ExampleProblem> DefaultRobotExampleProblems() {
  const RobotModel robot = LoadRobotModel(DefaultRobotPath());
  std::vector<ExampleProblem> out;
  for (const char* set : {"default", "collision"}) {
    for (const NamedProblem& p : MakeProblemSet(robot, set)) {
      ExampleProblem ex;
      ex.name = "robot_" + p.name;
      ex.problem = p.problem;
      ex.initial_guess = p.initial_guess;
      ex.expect_feasible = p.expect_feasible;
      ex.description = p.description;
      out.push_back(std::move(ex));
    }
  }
  return out;
}

}  // namespace spatialchain::examples
