// Spatial-chain examples on the default robot for the backend tests: the `default` and
// `collision` problem sets of apps/problem_sets.h (reach, bounds, half-spaces, infeasible start,
// out of reach; box regions in the alpha, faces and vertices collision forms).
#pragma once

#include <vector>

#include "common/example_problems.h"

namespace spatialchain::examples {

// Names are "robot_<problem>", e.g. robot_halfspaces, robot_collision_alpha.
std::vector<ExampleProblem> DefaultRobotExampleProblems();

}  // namespace spatialchain::examples
