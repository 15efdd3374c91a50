// Numdiff twins of the stage-velocity Jacobians (frames and points on every body, base and
// joints, both test robots) and of the arm manipulability gradient.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "numdiff.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/manipulability.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/stage_jacobian.h"

namespace spatialchain {
namespace {

using testing::RelativeError;

const std::string kGen3 = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";
const std::string kTestArm = std::string(SC_SOURCE_DIR) + "/tests/data/test_arm.urdf";
const std::string kPanda = std::string(SC_SOURCE_DIR) + "/data/robots/panda_mobile.urdf";

ChainConfiguration RandomConfiguration(const RobotModel& robot, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  c.x = 3 * u(rng);
  c.y = 3 * u(rng);
  c.yaw = 3 * u(rng);
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[i];
    c.q[i] = std::isfinite(j.lower)
                 ? 0.5 * (j.lower + j.upper) + 0.45 * (j.upper - j.lower) * u(rng)
                 : 3 * u(rng);
  }
  return c;
}

// [dp; dθ (frame axes)] from pose a to pose b.
Eigen::Matrix<double, 6, 1> PoseDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::AngleAxisd r(a.linear().transpose() * b.linear());
  Eigen::Matrix<double, 6, 1> d;
  d << b.translation() - a.translation(), r.angle() * r.axis();
  return d;
}

// A frame on `body` (a random offset from its body frame) after stage velocities u for time t.
Eigen::Isometry3d FrameAfter(const RobotModel& robot, const ChainConfiguration& c, int body,
                             const Eigen::Isometry3d& offset, const Eigen::VectorXd& u, double t) {
  std::vector<Eigen::Isometry3d> poses;
  ForwardKinematics(robot, StepConfiguration(robot, c, u, t), &poses, nullptr);
  return poses[body] * offset;
}

void CheckStageJacobians(const std::string& urdf, unsigned seed) {
  const RobotModel robot = LoadRobotModel(urdf);
  const int n = robot.num_stages();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const ChainConfiguration c = RandomConfiguration(robot, rng);
    std::vector<Eigen::Isometry3d> poses;
    ForwardKinematics(robot, c, &poses, nullptr);
    for (int b = 0; b < static_cast<int>(robot.bodies.size()); ++b) {
      Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
      offset.linear() = testing::RandomQuaternion(rng, trial + b).toRotationMatrix();
      offset.translation() = 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      const Eigen::Isometry3d frame = poses[b] * offset;
      Eigen::MatrixXd J(6, n), Jp(3, n), numeric(6, n);
      StageFrameJacobian(robot, poses, b, frame, J);
      StagePointJacobian(robot, poses, b, frame.translation(), Jp);
      for (int k = 0; k < n; ++k) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, k);
        const auto plus = PoseDifference(frame, FrameAfter(robot, c, b, offset, e, h));
        const auto minus = PoseDifference(frame, FrameAfter(robot, c, b, offset, e, -h));
        numeric.col(k) = (plus - minus) / (2 * h);
      }
      EXPECT_LT(RelativeError(J, numeric), 1e-6) << "body " << b << " trial " << trial << "\n"
                                                 << J << "\nvs\n"
                                                 << numeric;
      EXPECT_LT(RelativeError(Jp, J.topRows(3)), 1e-12);
      // Columns of the joints beyond the body are zero.
      for (int i = b; i < robot.num_joints(); ++i) EXPECT_EQ(J.col(3 + i).norm(), 0.0);
    }
  }
}

TEST(StageJacobian, FrameAndPointJacobiansMatchNumdiffGen3) { CheckStageJacobians(kGen3, 5); }
TEST(StageJacobian, FrameAndPointJacobiansMatchNumdiffTestArmWithPrismaticLift) {
  CheckStageJacobians(kTestArm, 6);
}

TEST(StageJacobian, FrameAndPointJacobiansMatchNumdiffPanda) { CheckStageJacobians(kPanda, 6); }

TEST(StageJacobian, BadSizesThrow) {
  const RobotModel robot = LoadRobotModel(kGen3);
  std::vector<Eigen::Isometry3d> poses;
  ForwardKinematics(robot, ChainConfiguration::Neutral(robot), &poses, nullptr);
  Eigen::MatrixXd J(6, robot.num_stages()), wrong(6, 4);
  EXPECT_THROW(StageFrameJacobian(robot, poses, 99, poses[0], J), std::invalid_argument);
  EXPECT_THROW(StageFrameJacobian(robot, poses, 1, poses[1], wrong), std::invalid_argument);
  poses.pop_back();
  EXPECT_THROW(StageFrameJacobian(robot, poses, 1, poses[1], J), std::invalid_argument);
}

void CheckManipulability(const std::string& urdf, unsigned seed) {
  const RobotModel robot = LoadRobotModel(urdf);
  std::mt19937 rng(seed);
  const double h = 1e-6;
  int nonzero = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const ChainConfiguration c = RandomConfiguration(robot, rng);
    Eigen::VectorXd g;
    const double m = Manipulability(robot, c, &g);
    ASSERT_EQ(g.size(), robot.num_joints());
    // m is the product of the singular values: √det(JJᵀ) when J is square or wide.
    Eigen::MatrixXd J;
    ArmJacobian(robot, c, &J);
    const double det =
        J.cols() >= 6 ? (J * J.transpose()).determinant() : (J.transpose() * J).determinant();
    EXPECT_NEAR(m, std::sqrt(std::max(det, 0.0)), 1e-9);
    Eigen::VectorXd numeric(robot.num_joints());
    for (int i = 0; i < robot.num_joints(); ++i) {
      ChainConfiguration p = c, q = c;
      p.q[i] += h;
      q.q[i] -= h;
      numeric[i] = (Manipulability(robot, p) - Manipulability(robot, q)) / (2 * h);
    }
    EXPECT_LT(RelativeError(g, numeric), 1e-6)
        << "trial " << trial << ": " << g.transpose() << " vs " << numeric.transpose();
    nonzero += g.norm() > 1e-3;
  }
  EXPECT_GT(nonzero, 150);  // the test is not vacuous
}

TEST(Manipulability, GradientMatchesNumdiffGen3) { CheckManipulability(kGen3, 7); }
TEST(Manipulability, GradientMatchesNumdiffPanda) { CheckManipulability(kPanda, 9); }
TEST(Manipulability, GradientMatchesNumdiffTestArm) { CheckManipulability(kTestArm, 8); }

// ∂J/∂q_i of the arm Jacobian itself, column by column.
TEST(Manipulability, ArmJacobianDerivativesMatchNumdiff) {
  for (const std::string& urdf : {kGen3, kTestArm}) {
    const RobotModel robot = LoadRobotModel(urdf);
    std::mt19937 rng(9);
    for (int trial = 0; trial < 30; ++trial) {
      const ChainConfiguration c = RandomConfiguration(robot, rng);
      Eigen::MatrixXd J, Jp, Jm;
      std::vector<Eigen::MatrixXd> H;
      ArmJacobian(robot, c, &J, &H);
      for (int i = 0; i < robot.num_joints(); ++i) {
        ChainConfiguration p = c, q = c;
        p.q[i] += 1e-6;
        q.q[i] -= 1e-6;
        ArmJacobian(robot, p, &Jp);
        ArmJacobian(robot, q, &Jm);
        EXPECT_LT(RelativeError(H[i], (Jp - Jm) / 2e-6), 1e-6) << urdf << " joint " << i;
      }
      // The arm Jacobian is the stage Jacobian's arm block at the tool point (world ω).
      std::vector<Eigen::Isometry3d> poses;
      Eigen::Isometry3d tool;
      ForwardKinematics(robot, c, &poses, &tool);
      Eigen::MatrixXd S(3, robot.num_stages()), W(3, robot.num_stages());
      StagePointJacobian(robot, poses, robot.num_joints(), tool.translation(), S);
      StageAngularJacobian(robot, poses, robot.num_joints(), W);
      EXPECT_LT(RelativeError(J.topRows(3), S.rightCols(robot.num_joints())), 1e-12);
      EXPECT_LT(RelativeError(J.bottomRows(3), W.rightCols(robot.num_joints())), 1e-12);
    }
  }
}

}  // namespace
}  // namespace spatialchain
