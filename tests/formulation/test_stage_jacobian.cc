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

// Pose coordinates [p; qx qy qz qw] (the PoseSpace's, whose tangent is [dp; dθ frame axes]).
Eigen::VectorXd PoseCoordinates(const Eigen::Isometry3d& pose) {
  Eigen::VectorXd x(7);
  x << pose.translation(), Eigen::Quaterniond(pose.linear()).coeffs();
  return x;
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
      Eigen::MatrixXd J(6, n), Jp(3, n);
      StageFrameJacobian(robot, poses, b, frame, J);
      StagePointJacobian(robot, poses, b, frame.translation(), Jp);
      // Column k: the frame's velocity under unit stage velocity k, by the checker's central
      // differences in the pose tangent of the stage velocities' time integral (at 0).
      const EuclideanSpace velocities(n);
      const FiniteDifferences fd = NumDiff(
          velocities, PoseSpaceInstance().get(), Eigen::VectorXd::Zero(n), 7,
          [&](const Eigen::VectorXd& v, Eigen::VectorXd* x) {
            *x = PoseCoordinates(FrameAfter(robot, c, b, offset, v, 1.0));
          },
          h);
      EXPECT_TRUE(testing::Matches(CompareJacobian(J, fd, testing::Tolerance(1e-6))))
          << "body " << b << " trial " << trial << "\n"
          << J << "\nvs\n"
          << fd.Central();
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
    const auto manipulability = [&](const Eigen::VectorXd& q) {
      ChainConfiguration p = c;
      p.q = q;
      return Eigen::VectorXd::Constant(1, Manipulability(robot, p));
    };
    EXPECT_TRUE(testing_util::MatchesDifferences(g.transpose(), manipulability, c.q, 1e-6))
        << "trial " << trial << ": " << g.transpose();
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
      Eigen::MatrixXd J;
      std::vector<Eigen::MatrixXd> H;
      ArmJacobian(robot, c, &J, &H);
      // Column i: ∂J/∂q_i flattened, against the checker's differences of q → J(q) flattened.
      Eigen::MatrixXd dJ(J.size(), robot.num_joints());
      for (int i = 0; i < robot.num_joints(); ++i) {
        dJ.col(i) = Eigen::Map<const Eigen::VectorXd>(H[i].data(), H[i].size());
      }
      const auto jacobian = [&](const Eigen::VectorXd& q) {
        ChainConfiguration p = c;
        p.q = q;
        Eigen::MatrixXd Jq;
        ArmJacobian(robot, p, &Jq);
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(Jq.data(), Jq.size()));
      };
      EXPECT_TRUE(testing_util::MatchesDifferences(dJ, jacobian, c.q, 1e-6)) << urdf;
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
