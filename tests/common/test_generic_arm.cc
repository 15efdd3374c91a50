// The generic N-joint arms of the chain-length benchmark: structure, forward kinematics, a
// reachable reach target, and derivatives of the reach problem against finite differences.
#include "common/generic_arm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/ocp/numdiff_check.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain::examples {
namespace {

constexpr double kPi = 3.14159265358979323846;

class GenericArmOfLength : public ::testing::TestWithParam<int> {};

TEST_P(GenericArmOfLength, HasTheJointsStagesAxesAndShapesAsked) {
  const int n = GetParam();
  const RobotModel robot = GenericArm(n);
  EXPECT_EQ(robot.name, "generic_arm_" + std::to_string(n));
  ASSERT_EQ(robot.num_joints(), n);
  EXPECT_EQ(robot.num_stages(), n + 3);
  ASSERT_EQ(robot.bodies.size(), static_cast<std::size_t>(n + 1));
  EXPECT_EQ(robot.tip_link, "tool_frame");
  EXPECT_DOUBLE_EQ(robot.base_limits.vx, 0.5);
  EXPECT_DOUBLE_EQ(robot.base_limits.wz, 1.0);
  const std::vector<double> len = GenericArmLinkLengths(GenericArmOptions{n});
  EXPECT_NEAR(std::accumulate(len.begin(), len.end(), 0.0), 1.0, 1e-12);
  for (int i = 0; i < n; ++i) {
    const ChainJoint& j = robot.joints[i];
    EXPECT_EQ(j.type, JointType::kRevolute);
    const Eigen::Vector3d axis = i % 3 == 0 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
    EXPECT_TRUE(j.axis.isApprox(axis)) << "joint " << i << ": " << j.axis.transpose();
    EXPECT_DOUBLE_EQ(j.upper, 2.0);
    EXPECT_DOUBLE_EQ(j.lower, -2.0);
    if (i > 0) {
      EXPECT_LT(len[i], len[i - 1]);
    }
    // One capsule per link, as long as the link.
    const Body& b = robot.bodies[i + 1];
    ASSERT_EQ(b.shapes.size(), 1u) << b.name;
    const Eigen::AlignedBox3d box = b.shapes[0].shape.BoundingBox();
    EXPECT_NEAR(box.sizes().maxCoeff(), len[i], 1e-9) << b.name;
  }
  EXPECT_NEAR(len.back() / len.front(), (n + 1.0) / (2.0 * n), 1e-12);
}

// At q = 0 the arm is a planar arc from straight up to pointing along +x (the pitch joints'
// frames share the bend): the tool where a polyline of the link lengths puts it. Finite, and
// never beyond the reach from the mount, anywhere in the limits.
TEST_P(GenericArmOfLength, ForwardKinematicsIsAnArcAtZeroAndFinite) {
  const int n = GetParam();
  const RobotModel robot = GenericArm(n);
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  ASSERT_EQ(c.q.size(), n);
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &bodies, &tool);
  const std::vector<double> len = GenericArmLinkLengths(GenericArmOptions{n});
  const int pitches = n - (n + 2) / 3;
  Eigen::Vector3d p(0.2625, 0, 0.2745);
  double phi = 0.0;  // from +z towards +x
  for (int i = 0; i < n; ++i) {
    if (i % 3 != 0) phi += 0.5 * kPi / pitches;
    p += len[i] * Eigen::Vector3d(std::sin(phi), 0, std::cos(phi));
  }
  EXPECT_NEAR(phi, 0.5 * kPi, 1e-12);
  EXPECT_TRUE(tool.translation().isApprox(p, 1e-9)) << tool.translation().transpose();
  EXPECT_TRUE((tool.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-9));
  std::mt19937 rng(16 + n);
  std::uniform_real_distribution<double> q(-2.0, 2.0), xy(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    c.x = xy(rng);
    c.y = xy(rng);
    c.yaw = xy(rng);
    for (int i = 0; i < n; ++i) c.q[i] = q(rng);
    ForwardKinematics(robot, c, &bodies, &tool);
    EXPECT_TRUE(tool.matrix().allFinite());
    const Eigen::Vector3d mount = bodies[0] * Eigen::Vector3d(0.2625, 0, 0.2745);
    EXPECT_LE((tool.translation() - mount).norm(), 1.0 + 1e-9);  // no further than the reach
  }
}

// alddp solves the reach problem within the speed limits (no control bound active): the tool ends
// within 2 mm of a target 3 cm away (the control weights keep it from the last millimetre).
TEST_P(GenericArmOfLength, ReachTargetIsReached) {
  const int n = GetParam();
  const ExampleProblem ex = GenericArmReach(n);
  const StagewiseProblem& p = *ex.problem;
  EXPECT_EQ(ex.name, "arm" + std::to_string(n) + "_reach");
  ASSERT_EQ(p.num_stages(), n + 3);
  ProblemData data = CreateProblemData(p);
  auto tool_error = [&](const Eigen::VectorXd& us) {
    Evaluate(p, us, &data, false);
    const auto& terms = p.terminal().costs;
    for (std::size_t t = 0; t < terms.size(); ++t) {
      if (terms[t].name == "tool")
        return data.stages[p.num_stages()].residuals[t]->r.head<3>().norm();
    }
    ADD_FAILURE() << "no tool term";
    return 0.0;
  };
  EXPECT_NEAR(tool_error(ex.initial_guess), 0.03, 1e-9);
  const SolveResult r = MakeSolver("alddp")->Solve(p, ex.initial_guess, SolverOptions{});
  ASSERT_TRUE(r.solved()) << r.BriefReport();
  EXPECT_LT(tool_error(r.us), 2e-3) << r.BriefReport();
  EXPECT_EQ(r.max_violation, 0.0);
  const Eigen::VectorXd lo = p.StackedLowerBounds(), hi = p.StackedUpperBounds();
  for (int i = 0; i < p.nu_total(); ++i) {
    EXPECT_LT(r.us[i], hi[i] - 1e-6) << "control " << i;
    EXPECT_GT(r.us[i], lo[i] + 1e-6) << "control " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Lengths, GenericArmOfLength, ::testing::Values(6, 12, 24, 48));

// Dynamics, residuals and the condensed derivatives of the reach problem at random points.
class GenericArmDerivatives : public ::testing::TestWithParam<int> {};

TEST_P(GenericArmDerivatives, MatchFiniteDifferences) {
  const ExampleProblem ex = GenericArmReach(GetParam());
  const StagewiseProblem& p = *ex.problem;
  NumDiffOptions o;
  o.tolerance = 1e-6;
  o.entry_scale = true;
  std::mt19937 rng(1600 + GetParam());
  const Eigen::VectorXd lo = p.StackedLowerBounds(), hi = p.StackedUpperBounds();
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  ProblemData data = CreateProblemData(p);
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd us(p.nu_total());
    for (int i = 0; i < us.size(); ++i) us[i] = lo[i] + uni(rng) * (hi[i] - lo[i]);
    Rollout(p, us, &data);
    for (int k = 0; k <= p.num_stages(); ++k) {
      const bool stage = k < p.num_stages();
      const Eigen::VectorXd u =
          stage ? Eigen::VectorXd(us.segment(p.control_offset(k), p.nu(k))) : Eigen::VectorXd();
      auto expect = [&](const JacobianCheck& c, const std::string& what) {
        EXPECT_TRUE(c.pass) << "knot " << k << " " << what << ": " << c.worst << " "
                            << c.max_rel_error;
        EXPECT_EQ(c.kinks, 0) << "knot " << k << " " << what;
      };
      if (stage) expect(CheckDynamics(*p.stage(k).dynamics, data.xs[k], u, o), "dynamics");
      for (const auto& t : stage ? p.stage(k).costs : p.terminal().costs) {
        expect(CheckResidual(*t.residual, data.xs[k], u, o), "residual " + t.name);
      }
    }
    NumDiffOptions co = o;
    co.tolerance = 1e-5;  // sums over up to 51 stages
    const CondensedCheck c = CheckCondensed(p, us, co);
    EXPECT_TRUE(c.gradient.pass) << c.gradient.worst << " " << c.gradient.max_rel_error;
    EXPECT_TRUE(c.hessian_gn.pass) << c.hessian_gn.worst << " " << c.hessian_gn.max_rel_error;
  }
}

INSTANTIATE_TEST_SUITE_P(Lengths, GenericArmDerivatives, ::testing::Values(6, 24));

TEST(GenericArm, IsDeterministicAndRejectsBadOptions) {
  GenericArmOptions o;
  o.joints = 12;
  EXPECT_EQ(GenericArmUrdf(o), GenericArmUrdf(o));
  EXPECT_EQ(GenericArmSidecar(o), GenericArmSidecar(o));
  EXPECT_NE(GenericArmUrdf(o), GenericArmUrdf(GenericArmOptions{}));
  for (int bad : {0, -3, 501}) {
    o.joints = bad;
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_NE(why.find("got " + std::to_string(bad)), std::string::npos) << why;
    EXPECT_THROW(GenericArm(o), std::invalid_argument);
  }
  o = GenericArmOptions{};
  o.reach = std::nan("");
  EXPECT_THROW(GenericArmUrdf(o), std::invalid_argument);
  o = GenericArmOptions{};
  o.joint_velocity = 0.0;
  EXPECT_THROW(GenericArmLinkLengths(o), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain::examples
