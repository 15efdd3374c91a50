// The second shipped robot, data/robots/panda_mobile.urdf: a 7-DOF arm with the published
// Franka Panda kinematics on gen3_mobile's base. Its tool pose is checked against the
// modified-DH product written out here from the published table, and against two
// configurations computed by hand.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"

namespace spatialchain {
namespace {

const std::string kPanda = std::string(SC_SOURCE_DIR) + "/data/robots/panda_mobile.urdf";

// Craig's modified DH: Rx(alpha) Tx(a) Rz(theta) Tz(d).
Eigen::Isometry3d Dh(double a, double d, double alpha, double theta) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  T.translate(Eigen::Vector3d(a, 0, 0));
  T.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(0, 0, d));
  return T;
}

// World pose of the tool (hand TCP) from the published table and the mount of the URDF.
Eigen::Isometry3d DhTool(const ChainConfiguration& c) {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(c.x, c.y, 0));
  T.rotate(Eigen::AngleAxisd(c.yaw, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(-0.05, 0, 0.26));  // arm mount on the base
  for (int i = 0; i < 7; ++i) T = T * Dh(a[i], d[i], alpha[i], c.q[i]);
  T.translate(Eigen::Vector3d(0, 0, 0.107));  // flange
  T.rotate(Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(0, 0, 0.1034));  // hand TCP
  return T;
}

Eigen::Isometry3d Tool(const RobotModel& robot, const ChainConfiguration& c) {
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &bodies, &tool);
  return tool;
}

TEST(Panda, LoadsWithTenStagesAndPublishedLimits) {
  const RobotModel robot = LoadRobotModel(kPanda);
  EXPECT_EQ(robot.num_stages(), 10);
  EXPECT_EQ(robot.num_joints(), 7);
  EXPECT_EQ(robot.tip_link, "panda_hand_tcp");
  EXPECT_EQ(robot.bodies[0].name, "base_link");
  EXPECT_EQ(robot.StageNames()[9], "panda_joint7");
  EXPECT_DOUBLE_EQ(robot.joints[3].lower, -3.0718);
  EXPECT_DOUBLE_EQ(robot.joints[3].upper, -0.0698);
  EXPECT_DOUBLE_EQ(robot.joints[5].upper, 3.7525);
  EXPECT_DOUBLE_EQ(robot.joints[0].velocity, 2.175);
  EXPECT_DOUBLE_EQ(robot.joints[6].velocity, 2.61);
  for (const ChainJoint& j : robot.joints) EXPECT_EQ(j.type, JointType::kRevolute);
  // Every moving body has shapes; the sidecar's capsules replace the URDF cylinders.
  for (const Body& b : robot.bodies) EXPECT_FALSE(b.shapes.empty()) << b.name;
  EXPECT_EQ(robot.bodies[5].shapes[0].shape.kind(), ShapeKind::kCapsule);
  // The home posture is the sidecar's and within the limits.
  ASSERT_EQ(robot.home.size(), 7);
  EXPECT_NE(robot.sources.home.find("panda_mobile.sidecar.yaml"), std::string::npos);
  EXPECT_NO_THROW(ChainConfiguration::Neutral(robot).Validate(robot));
  EXPECT_TRUE(robot.warnings.empty()) << robot.warnings.front();
  // Without the sidecar it still loads: URDF cylinders and the default home.
  RobotLoadOptions none;
  none.sidecar = "none";
  const RobotModel bare = LoadRobotModel(kPanda, none);
  EXPECT_EQ(bare.num_stages(), 10);
  EXPECT_EQ(bare.bodies[5].shapes[0].shape.kind(), ShapeKind::kCylinder);
  EXPECT_EQ(bare.home.size(), 0);
}

// Two configurations by hand. q = 0 (joint 4 outside its limits, FK does not care): the
// flange is at (0.088, 0, 0.333 + 0.316 + 0.384 - 0.107) in link0, the TCP 0.1034 below it,
// pointing down. The "ready" posture (0, -π/4, 0, -3π/4, 0, π/2, π/4): TCP at the well-known
// (0.307, 0, 0.487) in link0, pointing down.
TEST(Panda, ToolMatchesHandComputation) {
  const RobotModel robot = LoadRobotModel(kPanda);
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  c.q.setZero();
  Eigen::Isometry3d tool = Tool(robot, c);
  EXPECT_LT((tool.translation() - Eigen::Vector3d(-0.05 + 0.088, 0, 0.26 + 0.926 - 0.1034)).norm(),
            1e-12);
  EXPECT_NEAR(tool.linear().col(2).z(), -1.0, 1e-12);  // tool z points down

  c.q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
  tool = Tool(robot, c);
  // Upper arm tilted back by 45°: elbow (joint 4 axis) at 0.316 along the arm plus the 0.0825
  // offset across it; the forearm then points level forward (+x), its 0.0825 offset up (+z);
  // the wrist adds 0.088 forward and flange + TCP hang 0.2104 straight down.
  const double s = std::sqrt(0.5);
  const Eigen::Vector3d elbow(-0.316 * s + 0.0825 * s, 0, 0.333 + 0.316 * s + 0.0825 * s);
  const Eigen::Vector3d wrist = elbow + Eigen::Vector3d(0.384, 0, 0.0825);
  const Eigen::Vector3d tcp = wrist + Eigen::Vector3d(0.088, 0, -0.107 - 0.1034);
  EXPECT_LT((tcp - Eigen::Vector3d(0.307, 0, 0.487)).norm(), 1e-3);  // the published figure
  EXPECT_LT((tool.translation() - (Eigen::Vector3d(-0.05, 0, 0.26) + tcp)).norm(), 1e-9)
      << tool.translation().transpose();
  EXPECT_NEAR(tool.linear().col(2).z(), -1.0, 1e-9);
}

TEST(Panda, ToolMatchesPublishedDhTableAtRandomConfigurations) {
  const RobotModel robot = LoadRobotModel(kPanda);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    ChainConfiguration c = ChainConfiguration::Neutral(robot);
    c.x = 4 * u(rng) - 2;
    c.y = 4 * u(rng) - 2;
    c.yaw = 6 * u(rng) - 3;
    for (int i = 0; i < 7; ++i) {
      const ChainJoint& j = robot.joints[i];
      c.q[i] = j.lower + (j.upper - j.lower) * u(rng);
    }
    const Eigen::Isometry3d ours = Tool(robot, c), dh = DhTool(c);
    EXPECT_LT((ours.matrix() - dh.matrix()).cwiseAbs().maxCoeff(), 1e-12) << trial;
  }
}

}  // namespace
}  // namespace spatialchain
