// Forward kinematics against an independent computation: KDL chains built straight from the
// URDF with urdfdom (not through spatialchain's loader).
#include <random>

#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <urdf_parser/urdf_parser.h>

#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/pose.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/spatial_chain.h"

namespace spatialchain {
namespace {

KDL::Frame ToKdl(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

Eigen::Isometry3d ToEigen(const KDL::Frame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = f.M(r, c);
    T.translation()[r] = f.p[r];
  }
  return T;
}

// KDL chain: base x, base y, base yaw, then the URDF path root → tip. Records the segment
// index after which each path link's frame is reached.
struct KdlRobot {
  KDL::Chain chain;
  std::vector<std::pair<std::string, int>> link_segments;
};

KdlRobot BuildKdl(const std::string& path, const std::string& tip, double base_height) {
  const auto model = urdf::parseURDFFile(path);
  EXPECT_TRUE(model);
  KdlRobot out;
  out.chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(0, 0, base_height))));
  out.chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::TransX)));
  out.chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::TransY)));
  out.chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ)));
  std::vector<urdf::LinkConstSharedPtr> links;
  for (auto l = model->getLink(tip); l; l = l->getParent()) links.push_back(l);
  std::reverse(links.begin(), links.end());
  out.link_segments.emplace_back(links[0]->name, out.chain.getNrOfSegments());
  for (std::size_t i = 1; i < links.size(); ++i) {
    const auto& j = links[i]->parent_joint;
    out.chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), ToKdl(j->parent_to_joint_origin_transform)));
    const KDL::Vector axis(j->axis.x, j->axis.y, j->axis.z);
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      out.chain.addSegment(KDL::Segment(KDL::Joint("j", KDL::Vector::Zero(), axis / axis.Norm(), KDL::Joint::RotAxis)));
    } else if (j->type == urdf::Joint::PRISMATIC) {
      out.chain.addSegment(KDL::Segment(KDL::Joint("j", KDL::Vector::Zero(), axis / axis.Norm(), KDL::Joint::TransAxis)));
    }
    out.link_segments.emplace_back(links[i]->name, out.chain.getNrOfSegments());
  }
  return out;
}

void CompareWithKdl(const std::string& path, const std::string& tip, int seed) {
  const RobotModel robot = LoadRobotModel(path);
  ASSERT_EQ(robot.tip_link, tip);
  const KdlRobot kdl = BuildKdl(path, tip, robot.base_height);
  ASSERT_EQ(static_cast<int>(kdl.chain.getNrOfJoints()), robot.num_stages());
  KDL::ChainFkSolverPos_recursive fk(kdl.chain);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    ChainConfiguration c = ChainConfiguration::Neutral(robot);
    if (trial > 0) {
      c.x = 5 * u(rng);
      c.y = 5 * u(rng);
      c.yaw = 3 * u(rng);
      for (int i = 0; i < robot.num_joints(); ++i) {
        const auto& j = robot.joints[i];
        const double lo = std::isfinite(j.lower) ? j.lower : -M_PI;
        const double hi = std::isfinite(j.upper) ? j.upper : M_PI;
        c.q[i] = lo + (hi - lo) * 0.5 * (u(rng) + 1.0);
      }
    }
    KDL::JntArray q(robot.num_stages());
    q(0) = c.x;
    q(1) = c.y;
    q(2) = c.yaw;
    for (int i = 0; i < robot.num_joints(); ++i) q(3 + i) = c.q[i];
    const auto ours = LinkPoses(robot, c);
    for (const auto& [link, segment] : kdl.link_segments) {
      KDL::Frame f;
      ASSERT_GE(fk.JntToCart(q, f, segment), 0);
      const Eigen::Isometry3d expected = ToEigen(f);
      bool found = false;
      for (const auto& [name, pose] : ours) {
        if (name != link) continue;
        found = true;
        EXPECT_LT((pose.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-9)
            << link << " at trial " << trial;
      }
      EXPECT_TRUE(found) << link;
    }
  }
}

TEST(Kinematics, DefaultRobotMatchesKdl) {
  CompareWithKdl(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf", "tool_frame", 11);
}

TEST(Kinematics, TestArmMatchesKdl) {
  CompareWithKdl(std::string(SC_SOURCE_DIR) + "/tests/data/test_arm.urdf", "hand", 12);
}

TEST(Kinematics, PandaMatchesKdl) {
  CompareWithKdl(std::string(SC_SOURCE_DIR) + "/data/robots/panda_mobile.urdf", "panda_hand_tcp",
                 13);
}

// Key identity: rolling the spatial chain out with controls u from the measured state gives
// the link poses of forward kinematics at the configuration after one step.
void CheckRolloutIdentity(const std::string& path, int seed) {
  const RobotModel robot = LoadRobotModel(path);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    ChainConfiguration c = ChainConfiguration::Neutral(robot);
    c.x = 3 * u(rng);
    c.y = 3 * u(rng);
    c.yaw = 3 * u(rng);
    for (int i = 0; i < robot.num_joints(); ++i) {
      const auto& j = robot.joints[i];
      c.q[i] = std::isfinite(j.lower) ? 0.5 * (j.lower + j.upper) + 0.4 * (j.upper - j.lower) * u(rng)
                                      : 3 * u(rng);
    }
    SpatialChainTask task;
    task.dt = 0.05 + 0.1 * (u(rng) + 1.0);
    const StagewiseProblem problem = BuildSpatialChainProblem(robot, c, task);
    Eigen::VectorXd us(robot.num_stages());
    const Eigen::VectorXd lo = problem.StackedLowerBounds(), hi = problem.StackedUpperBounds();
    for (int k = 0; k < us.size(); ++k) us[k] = lo[k] + (hi[k] - lo[k]) * 0.5 * (u(rng) + 1.0);
    ProblemData data = CreateProblemData(problem);
    Rollout(problem, us, &data);
    std::vector<Eigen::Isometry3d> bodies;
    Eigen::Isometry3d tool;
    ForwardKinematics(robot, StepConfiguration(robot, c, us, task.dt), &bodies, &tool);
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      const Eigen::Isometry3d knot = ToIsometry(data.xs[RobotModel::BodyKnot(static_cast<int>(b))]);
      EXPECT_LT((knot.matrix() - bodies[b].matrix()).cwiseAbs().maxCoeff(), 1e-9)
          << "body " << b << " trial " << trial;
    }
    const Eigen::Isometry3d knot_tool = ToIsometry(data.xs.back()) * robot.tool;
    EXPECT_LT((knot_tool.matrix() - tool.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(SpatialChain, RolloutEqualsForwardKinematicsAfterOneStepDefaultRobot) {
  CheckRolloutIdentity(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf", 21);
}

TEST(SpatialChain, RolloutEqualsForwardKinematicsAfterOneStepTestArm) {
  CheckRolloutIdentity(std::string(SC_SOURCE_DIR) + "/tests/data/test_arm.urdf", 22);
}

TEST(SpatialChain, RolloutEqualsForwardKinematicsAfterOneStepPanda) {
  CheckRolloutIdentity(std::string(SC_SOURCE_DIR) + "/data/robots/panda_mobile.urdf", 23);
}

}  // namespace
}  // namespace spatialchain
