// Named sets of spatial-chain problems for the solver comparison (`spatialchain compare`) and
// the backend tests. Built for any robot from its forward kinematics.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/ocp/problem.h"

namespace spatialchain {

struct NamedProblem {
  std::string name;
  std::string description;
  std::shared_ptr<const StagewiseProblem> problem;
  Eigen::VectorXd initial_guess;
  bool expect_feasible = true;
};

// "default": reach, bounds, halfspaces, infeasible_start, out_of_reach; "collision":
// collision_alpha, collision_faces, collision_vertices — the same box regions on the last two
// shaped links in each collision form, with active faces (see problem_sets.cc). "all" (not
// listed here) is every listed set in this order.
std::vector<std::string> ProblemSetNames();
// Throws std::invalid_argument for an unknown set, naming the known ones.
std::vector<NamedProblem> MakeProblemSet(const RobotModel& robot, const std::string& set);

}  // namespace spatialchain
