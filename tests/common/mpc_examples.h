// Time-domain MPC examples (the baselines' problem, time_domain_problem.h) on the default
// robot, for the every-backend tests:
//   mpc_free_target      horizon 10 × 0.1 s, exact steps, static tool target in free space,
//                        joint-limit relaxed barrier (a scalar cost), joint 2 near its limit
//   mpc_plane_slack      horizon 4 × 0.2 s + 2 × 1.0 s, RK4, base tracking past a wall plane
//                        on the rough spheres with slack (the rows are active at the optimum)
#pragma once

#include <memory>
#include <vector>

#include "common/example_problems.h"
#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/formulation/time_domain_problem.h"

namespace spatialchain::examples {

// The default robot (data/robots/gen3_mobile.urdf), loaded once.
std::shared_ptr<const RobotModel> DefaultRobot();

// The task and start state of mpc_free_target (for the receding-horizon test).
TimeDomainTask FreeTargetTask(const RobotModel& robot, Eigen::VectorXd* x0);

std::vector<ExampleProblem> TimeDomainExampleProblems();

}  // namespace spatialchain::examples
