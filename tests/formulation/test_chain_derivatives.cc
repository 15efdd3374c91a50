// Finite-difference twins of every derivative of the spatial chain: propagation, residuals,
// the half-space constraint, and the condensed cost gradient / GN Hessian / constraint Jacobian.
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "numdiff.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/pose.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/spatial_chain.h"

// Allocation counter for the no-allocation test (counts only while enabled). GCC cannot see
// that operator new below is malloc-based, hence the pragma.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  if (g_count_allocations.load(std::memory_order_relaxed)) ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace spatialchain {
namespace {

using testing::Matches;
using testing::RandomPose;
using testing::Tolerance;

constexpr int kPoints = 120;
constexpr double kTol = 1e-6;

Eigen::Isometry3d RandomIsometry(std::mt19937& rng, int i) {
  return ToIsometry(RandomPose(rng, i + 1));
}

TEST(JointPropagation, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    const bool prismatic = i % 2 == 0;
    const JointPropagation model(RandomIsometry(rng, i), axis, prismatic,
                                 0.05 + 0.1 * std::abs(u(rng)));
    const Eigen::VectorXd x = RandomPose(rng, i);
    Eigen::VectorXd uu(1);
    uu << 3 * u(rng);
    EXPECT_TRUE(Matches(CheckDynamics(model, x, uu, Tolerance(kTol)))) << i;
  }
}

TEST(PoseResidual, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(32);
  for (int i = 0; i < kPoints; ++i) {
    for (PoseComponents c :
         {PoseComponents::kPosition, PoseComponents::kOrientation, PoseComponents::kBoth}) {
      const PoseResidual model(RandomIsometry(rng, i), c, i % 2, RandomIsometry(rng, i + 5));
      const Eigen::VectorXd x = RandomPose(rng, i);
      const Eigen::VectorXd uu = Eigen::VectorXd::Zero(model.nu());
      EXPECT_TRUE(Matches(CheckResidual(model, x, uu, Tolerance(kTol))))
          << i << " " << PoseComponentsName(c);
    }
  }
}

TEST(PoseResidual, QuaternionErrorIsThePapersAndVanishesAtTarget) {
  std::mt19937 rng(33);
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd target = RandomPose(rng, i);
    const PoseResidual model(ToIsometry(target), PoseComponents::kOrientation, 0);
    auto data = model.CreateData();
    const Eigen::VectorXd none;
    model.Calc(data.get(), target, none);
    EXPECT_LT(data->r.norm(), 1e-12);
    const Eigen::VectorXd x = RandomPose(rng, i + 1);
    model.Calc(data.get(), x, none);
    // The target is stored from its rotation matrix, so compare in that quaternion hemisphere
    // (e_r flips sign with r̂ → −r̂; the squared cost does not).
    const Eigen::Quaterniond r = PoseQuaternion(x);
    const Eigen::Quaterniond h(ToIsometry(target).rotation());
    const Eigen::Vector3d paper = r.w() * h.vec() - h.w() * r.vec() + h.vec().cross(r.vec());
    EXPECT_LT((data->r - paper).norm(), 1e-12);
  }
}

TEST(HalfSpaceConstraint, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(34);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < kPoints; ++i) {
    const HalfSpaceConstraint model(Eigen::Vector3d(u(rng), u(rng), u(rng)), u(rng),
                                    Eigen::Vector3d(u(rng), u(rng), u(rng)), 1);
    auto data = model.CreateData();
    const Eigen::VectorXd x = RandomPose(rng, i);
    const Eigen::VectorXd uu = Eigen::VectorXd::Zero(1);
    model.Calc(data.get(), x, uu);
    model.CalcDiff(data.get(), x, uu);
    EXPECT_TRUE(Matches(CheckConstraint(model, x, uu, Tolerance(kTol)))) << i;
    EXPECT_EQ(data->Cu.norm(), 0.0);
  }
}

// A full tick of the default robot and of the test arm with targets on several knots, the
// tool, and half-space constraints on several links.
struct ChainCase {
  RobotModel robot;
  ChainConfiguration config;
  SpatialChainTask task;
};

ChainCase MakeCase(const std::string& path, std::mt19937& rng, int i) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ChainCase cc{LoadRobotModel(path), {}, {}};
  const RobotModel& robot = cc.robot;
  cc.config = ChainConfiguration::Neutral(robot);
  cc.config.x = u(rng);
  cc.config.y = u(rng);
  cc.config.yaw = 3 * u(rng);
  for (int j = 0; j < robot.num_joints(); ++j) {
    const auto& joint = robot.joints[j];
    if (!std::isfinite(joint.lower)) {
      cc.config.q[j] = 3 * u(rng);
    } else if (i % 5 == 0) {  // joints exactly at their limits
      cc.config.q[j] = j % 2 ? joint.upper : joint.lower;
    } else {
      cc.config.q[j] =
          0.5 * (joint.lower + joint.upper) + 0.45 * (joint.upper - joint.lower) * u(rng);
    }
  }
  const int n = robot.num_stages();
  cc.task.knot_targets.resize(n + 1);
  for (int k = 1; k <= n; k += 2) {
    PoseTarget t;
    t.pose = ToIsometry(RandomPose(rng, i + k));
    t.components = static_cast<PoseComponents>(k % 3);
    t.weights = Eigen::VectorXd::Constant(t.components == PoseComponents::kBoth ? 6 : 3, 0.5 + k);
    cc.task.knot_targets[k] = t;
  }
  PoseTarget tool;
  tool.pose = ToIsometry(RandomPose(rng, i + 3));
  tool.weights = Eigen::VectorXd::LinSpaced(6, 1.0, 6.0);
  cc.task.tool_target = tool;
  cc.task.control_reference = Eigen::VectorXd::Constant(n, 0.1);
  cc.task.control_weights = Eigen::VectorXd::Constant(n, 0.01);
  for (int k : {3, n / 2 + 1, n}) {
    cc.task.constraints.push_back(
        {k, std::make_shared<HalfSpaceConstraint>(Eigen::Vector3d(u(rng), u(rng), 1.0), u(rng),
                                                  Eigen::Vector3d(0.1, 0.0, 0.05),
                                                  ChainConstraintNu(robot, k))});
  }
  return cc;
}

Eigen::VectorXd RandomControls(const StagewiseProblem& p, std::mt19937& rng, int i) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::VectorXd lo = p.StackedLowerBounds(), hi = p.StackedUpperBounds();
  Eigen::VectorXd us(p.nu_total());
  for (int k = 0; k < us.size(); ++k) {
    // Some controls exactly at their bounds.
    us[k] = (i + k) % 7 == 0 ? hi[k] : (i + k) % 7 == 1 ? lo[k] : lo[k] + (hi[k] - lo[k]) * u(rng);
  }
  return us;
}

void CheckCondensedDerivatives(const std::string& path, int seed) {
  std::mt19937 rng(seed);
  for (int i = 0; i < kPoints; ++i) {
    const ChainCase cc = MakeCase(path, rng, i);
    const StagewiseProblem problem = BuildSpatialChainProblem(cc.robot, cc.config, cc.task);
    ProblemData data = CreateProblemData(problem);
    const Eigen::VectorXd us = RandomControls(problem, rng, i);
    const double cost = Evaluate(problem, us, &data, true, true);
    EXPECT_TRUE(std::isfinite(cost));
    const CondensedCheck check = CheckCondensed(problem, us, Tolerance(kTol));
    EXPECT_TRUE(Matches(check.gradient)) << path << " point " << i;
    EXPECT_TRUE(Matches(check.hessian_gn)) << i;
    EXPECT_TRUE(Matches(check.constraint_jacobian)) << i;
    // Stage-wise gradients agree with the condensed one through the sensitivities.
    const int nu = problem.nu_total();
    Eigen::VectorXd g = Eigen::VectorXd::Zero(nu);
    for (int k = 0; k <= problem.num_stages(); ++k) {
      g += data.sensitivity[k].transpose() * data.stages[k].Lx;
      if (k < problem.num_stages()) g[k] += data.stages[k].Lu[0];
    }
    EXPECT_LT((g - data.gradient).cwiseAbs().maxCoeff() /
                  std::max(1.0, data.gradient.cwiseAbs().maxCoeff()),
              1e-12);
  }
}

TEST(SpatialChainProblem, CondensedDerivativesMatchFiniteDifferencesDefaultRobot) {
  CheckCondensedDerivatives(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf", 41);
}

TEST(SpatialChainProblem, CondensedDerivativesMatchFiniteDifferencesTestArm) {
  CheckCondensedDerivatives(std::string(SC_SOURCE_DIR) + "/tests/data/test_arm.urdf", 42);
}

TEST(SpatialChainProblem, CondensedDerivativesMatchFiniteDifferencesPanda) {
  CheckCondensedDerivatives(std::string(SC_SOURCE_DIR) + "/data/robots/panda_mobile.urdf", 43);
}

TEST(SpatialChainProblem, StageDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(43);
  const PoseSpace space;
  for (int i = 0; i < kPoints; ++i) {
    const ChainCase cc =
        MakeCase(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf", rng, i);
    const StagewiseProblem problem = BuildSpatialChainProblem(cc.robot, cc.config, cc.task);
    ProblemData data = CreateProblemData(problem);
    const Eigen::VectorXd us = RandomControls(problem, rng, i);
    Evaluate(problem, us, &data, true);
    const int k = 1 + i % problem.num_stages();  // a knot with a target
    const auto& costs =
        k < problem.num_stages() ? problem.stage(k).costs : problem.terminal().costs;
    const Eigen::VectorXd uk = k < problem.num_stages() ? us.segment(k, 1) : Eigen::VectorXd();
    const NumDiffOptions o = Tolerance(kTol);
    const FiniteDifferences fd = NumDiff(
        space, nullptr, data.xs[k], 1,
        [&](const Eigen::VectorXd& x, Eigen::VectorXd* v) {
          double c = 0;
          for (const auto& t : costs) {
            auto d = t.residual->CreateData();
            t.residual->Calc(d.get(), x, uk);
            c += (t.weights.array() * d->r.array().square()).sum();
          }
          (*v)[0] = c;
        },
        o.step);
    EXPECT_TRUE(Matches(CompareJacobian(data.stages[k].Lx.transpose(), fd, o, "Lx")))
        << "knot " << k;
  }
}

TEST(SpatialChainProblem, ControlBoundsFollowVelocityAndPositionLimits) {
  const RobotModel robot =
      LoadRobotModel(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf");
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  const double dt = 0.05;
  c.q[1] = 2.24 - 0.01;  // joint_2 near its upper limit: at most 0.01 rad in one step
  c.q[2] = -2.57;        // joint_3 at its lower limit
  c.q[4] = 2.2;          // joint_5 beyond its upper limit (2.09)
  Eigen::VectorXd lo, hi;
  ChainControlBounds(robot, c, dt, &lo, &hi);
  EXPECT_DOUBLE_EQ(lo[0], -0.5);
  EXPECT_DOUBLE_EQ(hi[2], 1.0);
  EXPECT_DOUBLE_EQ(lo[3], -1.3963);  // continuous joint_1: velocity only
  EXPECT_NEAR(hi[4], 0.01 / dt, 1e-9);
  EXPECT_DOUBLE_EQ(lo[4], -1.3963);
  EXPECT_NEAR(lo[5], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(hi[5], 1.3963);
  EXPECT_DOUBLE_EQ(lo[7], -1.2218);  // beyond the limit: back as fast as allowed
  EXPECT_DOUBLE_EQ(hi[7], -1.2218);
}

TEST(SpatialChainProblem, InvalidInputsAreRejectedWithReasons) {
  const RobotModel robot =
      LoadRobotModel(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf");
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  SpatialChainTask task;
  c.q[3] = std::nan("");
  try {
    BuildSpatialChainProblem(robot, c, task);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("q[3]"), std::string::npos) << e.what();
  }
  c.q[3] = 0.0;
  task.dt = -1;
  EXPECT_THROW(BuildSpatialChainProblem(robot, c, task), std::invalid_argument);
  task.dt = 0.05;
  task.constraints.push_back({9, std::make_shared<HalfSpaceConstraint>(
                                     Eigen::Vector3d::UnitZ(), 1.0, Eigen::Vector3d::Zero(), 1)});
  try {
    BuildSpatialChainProblem(robot, c, task);
    FAIL() << "wrong nu accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected nu = 0"), std::string::npos) << e.what();
  }
}

TEST(SpatialChainProblem, EvaluationDoesNotAllocateOnceDataExists) {
  std::mt19937 rng(44);
  const ChainCase cc =
      MakeCase(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf", rng, 1);
  const StagewiseProblem problem = BuildSpatialChainProblem(cc.robot, cc.config, cc.task);
  ProblemData data = CreateProblemData(problem);
  const Eigen::VectorXd us = RandomControls(problem, rng, 1);
  Evaluate(problem, us, &data, true, true);  // warm-up
  g_allocations = 0;
  g_count_allocations = true;
  for (int i = 0; i < 10; ++i) Evaluate(problem, us, &data, true, true);
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

// Issue #16: a problem kept across ticks and updated in place (new measured state, targets,
// weights, dt; the same constraint models) is the problem built afresh, value for value and
// derivative for derivative, and its derivatives match finite differences. Update allocates
// nothing.
TEST(SpatialChainProblem, UpdatedInPlaceEqualsAFreshBuild) {
  std::mt19937 rng(45);
  const std::string path = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";
  const ChainCase first = MakeCase(path, rng, 1);
  SpatialChainProblem kept(first.robot, first.config, first.task);
  ProblemData kept_data = CreateProblemData(kept.problem());
  for (int i = 0; i < kPoints; ++i) {
    ChainCase cc = MakeCase(path, rng, i);
    cc.task.constraints = first.task.constraints;  // the caller's models, kept
    cc.task.dt = 0.04 + 0.01 * (i % 3);
    ASSERT_TRUE(kept.Fits(cc.task));
    g_allocations = 0;
    g_count_allocations = true;
    kept.Update(cc.config, cc.task);
    g_count_allocations = false;
    EXPECT_EQ(g_allocations.load(), 0) << "point " << i;
    const StagewiseProblem fresh = BuildSpatialChainProblem(first.robot, cc.config, cc.task);
    const StagewiseProblem& p = kept.problem();
    EXPECT_EQ(p.x0(), fresh.x0());
    EXPECT_EQ(p.StackedLowerBounds(), fresh.StackedLowerBounds());
    EXPECT_EQ(p.StackedUpperBounds(), fresh.StackedUpperBounds());
    ProblemData fresh_data = CreateProblemData(fresh);
    const Eigen::VectorXd us = RandomControls(fresh, rng, i);
    EXPECT_EQ(Evaluate(p, us, &kept_data, true, true),
              Evaluate(fresh, us, &fresh_data, true, true));
    for (int k = 0; k <= p.num_stages(); ++k) EXPECT_EQ(kept_data.xs[k], fresh_data.xs[k]);
    EXPECT_EQ(kept_data.constraints, fresh_data.constraints);
    EXPECT_EQ(kept_data.gradient, fresh_data.gradient);
    EXPECT_EQ(kept_data.hessian_gn, fresh_data.hessian_gn);
    EXPECT_EQ(kept_data.constraint_jacobian, fresh_data.constraint_jacobian);
    const CondensedCheck check = CheckCondensed(p, us, Tolerance(kTol));
    EXPECT_TRUE(Matches(check.gradient)) << "point " << i;
    EXPECT_TRUE(Matches(check.hessian_gn)) << i;
    EXPECT_TRUE(Matches(check.constraint_jacobian)) << i;
  }
  // Another structure does not fit: a target fewer, another constraint model.
  SpatialChainTask other = first.task;
  other.tool_target.reset();
  EXPECT_FALSE(kept.Fits(other));
  EXPECT_THROW(kept.Update(first.config, other), std::invalid_argument);
  other = first.task;
  other.knot_targets[1]->components = PoseComponents::kBoth;
  other.knot_targets[1]->weights = Eigen::VectorXd::Ones(6);
  EXPECT_FALSE(kept.Fits(other));
  other = first.task;
  other.constraints[0].constraint = std::make_shared<HalfSpaceConstraint>(
      Eigen::Vector3d::UnitZ(), 1.0, Eigen::Vector3d::Zero(), ChainConstraintNu(first.robot, 3));
  EXPECT_FALSE(kept.Fits(other));
  EXPECT_TRUE(kept.Fits(first.task));
}

}  // namespace
}  // namespace spatialchain
