#include "spatialchain/compare/problem_sets.h"

#include <cmath>
#include <stdexcept>

#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/spatial_chain.h"
#include "spatialchain/sos/alpha.h"
#include "spatialchain/sos/collision_constraint.h"

namespace spatialchain {
namespace {

// A non-singular start: joints 40 % of the way from the middle towards their upper limit
// (continuous joints at 0.4 rad), alternating sign.
ChainConfiguration Start(const RobotModel& robot) {
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  c.x = 1.0;
  c.y = -0.5;
  c.yaw = 0.3;
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[i];
    const double sign = i % 2 ? -1.0 : 1.0;
    c.q[i] = std::isfinite(j.lower) ? 0.5 * (j.lower + j.upper) + sign * 0.2 * (j.upper - j.lower)
                                    : sign * 0.4;
  }
  return c;
}

SpatialChainTask Task(const RobotModel& robot, const ChainConfiguration& c,
                      const Eigen::Vector3d& tool_shift) {
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &bodies, &tool);
  SpatialChainTask task;
  task.dt = 0.05;
  PoseTarget t;
  t.pose = tool;
  t.pose.translation() += tool_shift;
  t.pose.linear() = t.pose.linear() * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
  t.weights.resize(6);
  t.weights << 400, 400, 400, 20, 20, 20;
  task.tool_target = t;
  // A base term keeps the redundant directions well posed.
  task.knot_targets.resize(robot.num_stages() + 1);
  PoseTarget base;
  base.pose = bodies[0];
  base.pose.translation() += 0.5 * Eigen::Vector3d(tool_shift.x(), tool_shift.y(), 0.0);
  base.components = PoseComponents::kPosition;
  base.weights = Eigen::Vector3d(50, 50, 0);
  task.knot_targets[3] = base;
  task.control_weights = Eigen::VectorXd::Constant(robot.num_stages(), 1e-3);
  return task;
}

void AddHalfSpaces(const RobotModel& robot, const ChainConfiguration& c, SpatialChainTask* task) {
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &bodies, &tool);
  const int n = robot.num_stages();
  // The tool tip may rise at most 5 mm although its target is 3 cm higher.
  task->constraints.push_back({n, std::make_shared<HalfSpaceConstraint>(
                                      Eigen::Vector3d::UnitZ(), tool.translation().z() + 0.005,
                                      robot.tool.translation(), 0, "tool_below_plane")});
  // A middle link's origin may move at most 2 mm along world +x.
  const int mid = std::max(1, robot.num_joints() / 2);
  task->constraints.push_back(
      {RobotModel::BodyKnot(mid),
       std::make_shared<HalfSpaceConstraint>(Eigen::Vector3d::UnitX(),
                                             bodies[mid].translation().x() + 0.002,
                                             Eigen::Vector3d::Zero(),
                                             ChainConstraintNu(robot, RobotModel::BodyKnot(mid)),
                                             "link_behind_plane")});
  // A base corner may move at most 1 mm along world +y.
  const Eigen::Vector3d corner(0.3, 0.25, 0.0);
  task->constraints.push_back({3, std::make_shared<HalfSpaceConstraint>(
                                      Eigen::Vector3d::UnitY(), (bodies[0] * corner).y() + 0.001,
                                      corner, 1, "base_corner")});
}

// A box region (world axes) around each of the last `links` shaped bodies, 2 cm beyond the
// body's bounding box at the start but only 5 mm beyond it on the +x side: the tool target
// 4 cm along +x makes the +x faces active.
void AddBoxRegions(const RobotModel& robot, const ChainConfiguration& c, CollisionForm form,
                   int links, SpatialChainTask* task) {
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &bodies, &tool);
  CollisionConstraintOptions options;
  options.form = form;
  int added = 0;
  for (int b = static_cast<int>(robot.bodies.size()) - 1; b >= 1 && added < links; --b) {
    const Body& body = robot.bodies[b];
    if (body.shapes.empty()) continue;
    Eigen::AlignedBox3d box;
    for (const PlacedShape& s : body.shapes) {
      const Eigen::AlignedBox3d local = s.shape.BoundingBox();
      for (int k = 0; k < 8; ++k) {
        box.extend(bodies[b] * (s.origin * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k))));
      }
    }
    Eigen::MatrixX3d A(6, 3);
    Eigen::VectorXd rhs(6);
    for (int i = 0; i < 3; ++i) {
      A.row(2 * i) = Eigen::Vector3d::Unit(i).transpose();
      A.row(2 * i + 1) = -Eigen::Vector3d::Unit(i).transpose();
      rhs[2 * i] = box.max()[i] + (i == 0 ? 0.005 : 0.02);
      rhs[2 * i + 1] = -box.min()[i] + 0.02;
    }
    const int knot = RobotModel::BodyKnot(b);
    auto model = std::make_shared<const AlphaModel>(body.shapes, AlphaOptions{});
    task->constraints.push_back(
        {knot, MakeCollisionConstraint(model, ConvexRegion::FromHalfspaces(A, rhs),
                                       ChainConstraintNu(robot, knot), options)});
    ++added;
  }
}

NamedProblem Make(const RobotModel& robot, const std::string& name, const std::string& description,
                  const ChainConfiguration& c, const SpatialChainTask& task,
                  Eigen::VectorXd guess = Eigen::VectorXd()) {
  auto problem = std::make_shared<const StagewiseProblem>(BuildSpatialChainProblem(robot, c, task));
  if (guess.size() == 0) guess = Eigen::VectorXd::Zero(problem->nu_total());
  return NamedProblem{name, description, problem, guess, true};
}

}  // namespace

std::vector<std::string> ProblemSetNames() { return {"default", "collision"}; }

std::vector<NamedProblem> MakeProblemSet(const RobotModel& robot, const std::string& set) {
  if (set == "all") {
    std::vector<NamedProblem> out;
    for (const std::string& s : ProblemSetNames()) {
      std::vector<NamedProblem> part = MakeProblemSet(robot, s);
      out.insert(out.end(), part.begin(), part.end());
    }
    return out;
  }
  if (set == "collision") {
    const ChainConfiguration c = Start(robot);
    std::vector<NamedProblem> out;
    for (CollisionForm form : {CollisionForm::kAlpha, CollisionForm::kFaces, CollisionForm::kVertices}) {
      SpatialChainTask task = Task(robot, c, {0.04, 0.0, 0.0});
      AddBoxRegions(robot, c, form, 2, &task);
      out.push_back(Make(robot, std::string("collision_") + CollisionFormName(form),
                         std::string("box regions on the last two links, +x faces active, form ") +
                             CollisionFormName(form),
                         c, task));
    }
    return out;
  }
  if (set != "default") {
    std::string known;
    for (const auto& s : ProblemSetNames()) known += (known.empty() ? "" : ", ") + s;
    known += ", all";
    throw std::invalid_argument("unknown problem set '" + set + "' (known: " + known + ")");
  }
  const ChainConfiguration c = Start(robot);
  std::vector<NamedProblem> out;
  out.push_back(Make(robot, "reach", "tool target 3 cm away, reachable in one step", c,
                     Task(robot, c, {0.01, 0.02, 0.02})));
  ChainConfiguration near = c;
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[i];
    if (std::isfinite(j.upper)) near.q[i] = (i % 2 ? j.lower + 0.003 : j.upper - 0.004);
  }
  out.push_back(Make(robot, "bounds", "joints 3-4 mm from their limits, far target: bounds active",
                     near, Task(robot, near, {-0.1, 0.08, -0.12})));
  SpatialChainTask hs = Task(robot, c, {0.0, 0.0, 0.03});
  AddHalfSpaces(robot, c, &hs);
  out.push_back(Make(robot, "halfspaces", "half-spaces on the base, a middle link and the tool",
                     c, hs));
  Eigen::VectorXd bad = Eigen::VectorXd::Zero(robot.num_stages());
  bad[1] = robot.base_limits.vy;  // pushes the base corner through its plane
  for (int i = 0; i < robot.num_joints(); ++i) bad[3 + i] = i % 2 ? 0.8 : -0.8;
  out.push_back(Make(robot, "infeasible_start", "the half-space problem from a violating guess",
                     c, hs, bad));
  out.push_back(Make(robot, "out_of_reach", "target 2 m away: speed bounds active", c,
                     Task(robot, c, {1.5, -1.2, 0.3})));
  return out;
}

}  // namespace spatialchain
