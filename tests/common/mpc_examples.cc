#include "common/mpc_examples.h"

#include <string>

#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/sphere_set.h"
#include "spatialchain/formulation/whole_body_kinematics.h"

namespace spatialchain::examples {

std::shared_ptr<const RobotModel> DefaultRobot() {
  static const auto robot = std::make_shared<const RobotModel>(
      LoadRobotModel(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf"));
  return robot;
}

TimeDomainTask FreeTargetTask(const RobotModel& robot, Eigen::VectorXd* x0) {
  const int n = robot.num_joints();
  x0->setZero(3 + n);
  (*x0)[4] = 1.9;  // joint 2 near its limit 2.24 − 5°
  (*x0)[5] = -1.0;
  // Target: the tool pose of a nearby configuration.
  Eigen::VectorXd goal = *x0;
  goal.head<3>() << 0.25, -0.15, 0.3;
  goal.tail(n) += Eigen::VectorXd::LinSpaced(n, -0.4, 0.3);
  WholeBodyKinematics kin(robot);
  kin.Update(goal);
  TimeDomainTask task;
  task.dts.assign(10, 0.1);
  task.integrator = TimeIntegrator::kExact;
  task.weights.tool = Eigen::VectorXd::Constant(6, 10.0);  // BASELINES §2
  task.weights.control = Eigen::VectorXd::Ones(3 + n);
  task.weights.control.head<3>().setConstant(5.0);
  TimeDomainReference ref;
  ref.tool = kin.tool();
  task.references = {ref};
  task.joint_barrier = JointLimitBarrierOptions();
  return task;
}

namespace {

ExampleProblem FreeTarget() {
  const auto robot = DefaultRobot();
  Eigen::VectorXd x0;
  const TimeDomainTask task = FreeTargetTask(*robot, &x0);
  auto p = std::make_shared<StagewiseProblem>(BuildTimeDomainProblem(robot, x0, task));
  return {"mpc_free_target", p, Eigen::VectorXd::Zero(p->nu_total()), true,
          "SLQ-MPC-like tool tracking with a joint-limit barrier"};
}

ExampleProblem PlaneSlack() {
  const auto robot = DefaultRobot();
  const int n = robot->num_joints();
  TimeDomainTask task;
  task.dts = NonUniformHorizon(4, 0.2, 2, 1.0);
  task.integrator = TimeIntegrator::kRk4;
  task.weights.base << 5.5, 10.0, 2.0;  // lag, contour, yaw (BASELINES §3)
  task.weights.posture = 0.7;
  task.posture = Eigen::VectorXd::Zero(n);
  task.weights.control = Eigen::VectorXd::Constant(3 + n, 15.0);
  task.weights.control.head<3>() << 31.0, 31.0, 1.9;
  TimeDomainReference ref;
  ref.base = Eigen::Vector3d(1.5, 0.2, 0.0);
  task.references = {ref};
  // A wall x ≤ 0.9 for every sphere: the chassis front stops short of it, slack priced 1e4.
  task.plane_spheres = std::make_shared<SphereSet>(RoughSphereApproximation(*robot));
  for (int i = 0; i < static_cast<int>(task.plane_spheres->spheres.size()); ++i) {
    SpherePlanes sp;
    sp.sphere = i;
    sp.normals = Eigen::Vector3d::UnitX();
    sp.offsets = Eigen::VectorXd::Constant(1, 0.9);
    task.planes.push_back(sp);
  }
  task.plane_margin = 0.02;
  task.slack = true;
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3 + n);
  auto p = std::make_shared<StagewiseProblem>(BuildTimeDomainProblem(robot, x0, task));
  return {"mpc_plane_slack", p, Eigen::VectorXd::Zero(p->nu_total()), true,
          "Coupled-MPC-like base tracking against sphere-plane rows with slack"};
}

}  // namespace

std::vector<ExampleProblem> TimeDomainExampleProblems() { return {FreeTarget(), PlaneSlack()}; }

}  // namespace spatialchain::examples
