// Numdiff twins of the time-domain MPC model: propagation (exact and RK4), tool/base/posture
// residuals, sphere-plane rows (plain and propagated), relaxed barriers, and the built problem's
// condensed gradient with scalar costs.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "numdiff.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/relaxed_barrier.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/sphere_plane_constraint.h"
#include "spatialchain/formulation/sphere_set.h"
#include "spatialchain/formulation/time_domain_dynamics.h"
#include "spatialchain/formulation/time_domain_problem.h"
#include "spatialchain/formulation/time_domain_residuals.h"
#include "spatialchain/formulation/whole_body_kinematics.h"

#include "common/allocation_counter.h"

namespace spatialchain {
namespace {

// max |a − b| relative to max(1, max |b|), as the shared checker measures a row.
double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

constexpr int kPoints = 60;

std::shared_ptr<const RobotModel> Robot() {
  static const auto robot = std::make_shared<const RobotModel>(
      LoadRobotModel(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf"));
  return robot;
}

Eigen::VectorXd RandomState(std::mt19937& rng, int nq) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  Eigen::VectorXd s(nq);
  for (int i = 0; i < nq; ++i) s[i] = u(rng);
  return s;
}

// Central differences of f over a vector argument (the library's checker).
Eigen::MatrixXd NumDiff(const testing_util::VectorFunction& f, const Eigen::VectorXd& x,
                        double h = 1e-6) {
  return testing_util::EuclideanDifferences(f, x, h).Central();
}

TEST(BaseArmPropagation, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const TimeIntegrator integ : {TimeIntegrator::kExact, TimeIntegrator::kRk4}) {
    for (int i = 0; i < kPoints; ++i) {
      const int nj = 1 + i % 6, extra = i % 2;
      const BaseArmPropagation f(nj, 0.05 + std::abs(u(rng)), integ, extra);
      auto data = f.CreateData();
      const Eigen::VectorXd x = RandomState(rng, 3 + nj);
      Eigen::VectorXd uu = RandomState(rng, f.nu());
      if (i % 5 == 0) uu[2] = 1e-5 * u(rng);  // the series branch of the exact step
      f.Calc(data.get(), x, uu);
      f.CalcDiff(data.get(), x, uu);
      auto fx = [&](const Eigen::VectorXd& xx) {
        auto d = f.CreateData();
        f.Calc(d.get(), xx, uu);
        return Eigen::VectorXd(d->xnext);
      };
      auto fu = [&](const Eigen::VectorXd& v) {
        auto d = f.CreateData();
        f.Calc(d.get(), x, v);
        return Eigen::VectorXd(d->xnext);
      };
      EXPECT_LT(RelativeError(data->Fx, NumDiff(fx, x)), 1e-7) << TimeIntegratorName(integ);
      EXPECT_LT(RelativeError(data->Fu, NumDiff(fu, uu)), 1e-7) << TimeIntegratorName(integ);
      if (extra) {
        EXPECT_EQ(data->Fu.col(f.nu() - 1).norm(), 0.0) << "the slack must not move the robot";
      }
    }
  }
}

// The exact step equals a fine integration of ṗ = R(yaw) v; RK4 is close to it.
TEST(BaseArmPropagation, ExactStepMatchesFineIntegration) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const double dt = 1.0;
    const BaseArmPropagation exact(2, dt, TimeIntegrator::kExact), rk4(2, dt, TimeIntegrator::kRk4);
    auto de = exact.CreateData(), dr = rk4.CreateData();
    const Eigen::VectorXd x = RandomState(rng, 5), uu = RandomState(rng, 5);
    exact.Calc(de.get(), x, uu);
    rk4.Calc(dr.get(), x, uu);
    Eigen::Vector2d p = x.head<2>();
    const int steps = 20000;
    for (int s = 0; s < steps; ++s) {
      const double yaw = x[2] + uu[2] * (s + 0.5) * dt / steps;  // midpoint rule
      p += dt / steps * Eigen::Rotation2Dd(yaw).toRotationMatrix() * uu.head<2>();
    }
    EXPECT_LT((de->xnext.head<2>() - p).norm(), 1e-8);
    EXPECT_LT((dr->xnext.head<2>() - p).norm(), 1e-2 * uu.head<2>().norm());
    EXPECT_NEAR(de->xnext[2], x[2] + uu[2] * dt, 1e-14);
    EXPECT_LT((de->xnext.tail<2>() - (x.tail<2>() + dt * uu.tail<2>())).norm(), 1e-14);
  }
}

TEST(WholeBodyKinematics, ToolMatchesForwardKinematics) {
  const auto robot = Robot();
  std::mt19937 rng(7);
  WholeBodyKinematics kin(*robot);
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd s = RandomState(rng, kin.nq());
    kin.Update(s);
    std::vector<Eigen::Isometry3d> bodies;
    Eigen::Isometry3d tool;
    ForwardKinematics(*robot, TimeDomainConfiguration(s), &bodies, &tool);
    EXPECT_LT((tool.matrix() - kin.tool().matrix()).norm(), 1e-12);
  }
}

template <class Model>
void CheckResidual(const Model& model, std::mt19937& rng, int nq) {
  auto data = model.CreateData();
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::VectorXd x = RandomState(rng, nq), uu = RandomState(rng, model.nu());
    model.Calc(data.get(), x, uu);
    const Eigen::VectorXd r = data->r;
    model.CalcDiff(data.get(), x, uu);
    EXPECT_LT((data->r - r).norm(), 1e-14) << "CalcDiff must keep the values";
    auto f = [&](const Eigen::VectorXd& xx) {
      auto d = model.CreateData();
      model.Calc(d.get(), xx, uu);
      return Eigen::VectorXd(d->r);
    };
    EXPECT_LT(RelativeError(data->Rx, NumDiff(f, x)), 1e-6) << model.name() << " point " << i;
    EXPECT_EQ(data->Ru.norm(), 0.0);
  }
}

TEST(TimeDomainResiduals, JacobiansMatchFiniteDifferences) {
  const auto robot = Robot();
  const int nq = 3 + robot->num_joints();
  std::mt19937 rng(8);
  for (int t = 0; t < 8; ++t) {
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() = testing::RandomQuaternion(rng, t).toRotationMatrix();
    target.translation() = RandomState(rng, 3);
    CheckResidual(ToolPoseResidual(robot, target, nq + 1), rng, nq);
    CheckResidual(BasePoseResidual(robot->num_joints(), RandomState(rng, 3), 0.3 * t, nq), rng, nq);
  }
  CheckResidual(ArmPostureResidual(RandomState(rng, robot->num_joints()), nq), rng, nq);
}

// The tool residual vanishes at its own target and grows away from it.
TEST(TimeDomainResiduals, ToolResidualZeroAtTarget) {
  const auto robot = Robot();
  std::mt19937 rng(9);
  WholeBodyKinematics kin(*robot);
  const Eigen::VectorXd s = RandomState(rng, kin.nq());
  kin.Update(s);
  const ToolPoseResidual res(robot, kin.tool(), 0);
  auto d = res.CreateData();
  res.Calc(d.get(), s, Eigen::VectorXd());
  EXPECT_LT(d->r.norm(), 1e-12);
  Eigen::VectorXd s2 = s;
  s2[0] += 0.1;
  res.Calc(d.get(), s2, Eigen::VectorXd());
  EXPECT_NEAR(d->r.head<3>().norm(), 0.1, 1e-12);
}

std::vector<SpherePlanes> RandomPlanes(std::mt19937& rng, const SphereSet& set) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<SpherePlanes> out;
  for (int i = 0; i < static_cast<int>(set.spheres.size()); i += 2) {
    SpherePlanes sp;
    sp.sphere = i;
    const int m = 1 + i % 3;
    sp.normals.resize(3, m);
    sp.offsets.resize(m);
    for (int j = 0; j < m; ++j) {
      sp.normals.col(j) = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      sp.offsets[j] = n(rng);
    }
    out.push_back(sp);
  }
  return out;
}

TEST(SpherePlaneConstraint, RowsMatchDefinitionAndFiniteDifferences) {
  const auto robot = Robot();
  const int nq = 3 + robot->num_joints(), nu = nq + 1;
  const SphereSet set = RoughSphereApproximation(*robot);
  std::mt19937 rng(10);
  const auto planes = RandomPlanes(rng, set);
  const auto con = std::make_shared<SpherePlaneConstraint>(robot, set, planes, 0.02, nu, nq);
  auto dynamics =
      std::make_shared<BaseArmPropagation>(robot->num_joints(), 0.2, TimeIntegrator::kRk4, 1);
  const PropagatedConstraint next(dynamics, con);
  auto data = con->CreateData();
  auto ndata = next.CreateData();
  WholeBodyKinematics kin(*robot);
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::VectorXd x = RandomState(rng, nq);
    Eigen::VectorXd uu = RandomState(rng, nu);
    uu[nq] = std::abs(uu[nq]);
    con->CalcDiff(data.get(), x, uu);
    // Definition: n_jᵀ c_i − b_j + r_i + m − σ.
    kin.Update(x);
    int row = 0;
    for (const auto& sp : planes) {
      const BodySphere& s = set.spheres[sp.sphere];
      const Eigen::Vector3d c = kin.body(s.body) * s.centre;
      for (int j = 0; j < sp.offsets.size(); ++j, ++row) {
        EXPECT_NEAR(data->c[row],
                    sp.normals.col(j).dot(c) - sp.offsets[j] + s.radius + 0.02 - uu[nq], 1e-12);
      }
    }
    auto fx = [&](const Eigen::VectorXd& xx) {
      auto d = con->CreateData();
      con->Calc(d.get(), xx, uu);
      return Eigen::VectorXd(d->c);
    };
    auto fu = [&](const Eigen::VectorXd& v) {
      auto d = con->CreateData();
      con->Calc(d.get(), x, v);
      return Eigen::VectorXd(d->c);
    };
    EXPECT_LT(RelativeError(data->Cx, NumDiff(fx, x)), 1e-6);
    EXPECT_LT(RelativeError(data->Cu, NumDiff(fu, uu)), 1e-6);
    next.Calc(ndata.get(), x, uu);
    next.CalcDiff(ndata.get(), x, uu);
    auto gx = [&](const Eigen::VectorXd& xx) {
      auto d = next.CreateData();
      next.Calc(d.get(), xx, uu);
      return Eigen::VectorXd(d->c);
    };
    auto gu = [&](const Eigen::VectorXd& v) {
      auto d = next.CreateData();
      next.Calc(d.get(), x, v);
      return Eigen::VectorXd(d->c);
    };
    EXPECT_LT(RelativeError(ndata->Cx, NumDiff(gx, x)), 1e-6);
    EXPECT_LT(RelativeError(ndata->Cu, NumDiff(gu, uu)), 1e-6);
  }
}

TEST(RelaxedBarrier, ContinuousWithFiniteDifferenceDerivatives) {
  const RelaxedBarrier b{5e-3, 1e-2};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 0.5);
  for (int i = 0; i < 200; ++i) {
    const double h = u(rng);
    if (std::abs(h - b.delta) < 1e-5) continue;
    const Eigen::VectorXd at = Eigen::VectorXd::Constant(1, h);
    const auto value = [&](const Eigen::VectorXd& x) {
      return Eigen::VectorXd::Constant(1, b.Value(x[0]));
    };
    const auto slope = [&](const Eigen::VectorXd& x) {
      return Eigen::VectorXd::Constant(1, b.Derivative(x[0]));
    };
    EXPECT_TRUE(testing_util::MatchesDifferences(Eigen::MatrixXd::Constant(1, 1, b.Derivative(h)),
                                                 value, at, 1e-6));
    EXPECT_TRUE(testing_util::MatchesDifferences(
        Eigen::MatrixXd::Constant(1, 1, b.SecondDerivative(h)), slope, at,
        testing_util::EntryTolerance(1e-4)));
  }
  // C² at δ: both branches agree in value, slope and curvature.
  for (const double e : {1e-9}) {
    EXPECT_NEAR(b.Value(b.delta + e), b.Value(b.delta - e), 1e-8);
    EXPECT_NEAR(b.Derivative(b.delta + e), b.Derivative(b.delta - e), 1e-5);
    EXPECT_NEAR(b.SecondDerivative(b.delta + e), b.SecondDerivative(b.delta - e), 1e-2);
  }
  EXPECT_NEAR(b.Value(0.3), -5e-3 * std::log(0.3), 1e-15);
}

// A smooth distance field: distance to the nearest of a few points, minus nothing (kinks only
// where two points tie, which the random states avoid with probability one).
double PointsField(const Eigen::Matrix3Xd& pts, const Eigen::Vector3d& p, Eigen::Vector3d* g) {
  int best = 0;
  for (int i = 1; i < pts.cols(); ++i) {
    if ((pts.col(i) - p).squaredNorm() < (pts.col(best) - p).squaredNorm()) best = i;
  }
  const Eigen::Vector3d d = p - pts.col(best);
  if (g) *g = d.normalized();
  return d.norm();
}

TEST(SphereBarrierCost, GradientAndGaussNewtonHessian) {
  const auto robot = Robot();
  const int nq = 3 + robot->num_joints();
  const SphereSet set = Ocs2SphereApproximation(*robot);
  std::mt19937 rng(12);
  Eigen::Matrix3Xd pts = 2.0 * Eigen::Matrix3Xd::Random(3, 4);
  SphereBarrierOptions o;
  o.barrier = {5e-3, 0.05};  // a large δ so that both branches are visited
  o.map_margin = 0.5 * std::sqrt(3.0) * 0.05;
  o.max_distance = 1.0;
  o.weight = 0.1;
  const SphereBarrierCost cost(
      robot, set,
      [&](const Eigen::Vector3d& p, Eigen::Vector3d* g) { return PointsField(pts, p, g); }, o, nq);
  auto data = cost.CreateData();
  int clamped_seen = 0, relaxed_seen = 0;
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::VectorXd x = RandomState(rng, nq), uu = RandomState(rng, nq);
    cost.CalcDiff(data.get(), x, uu);
    auto f = [&](const Eigen::VectorXd& xx) {
      auto d = cost.CreateData();
      cost.Calc(d.get(), xx, uu);
      return Eigen::VectorXd::Constant(1, d->value);
    };
    EXPECT_NEAR(f(x)[0], data->value, 1e-12);
    EXPECT_GE(data->value, cost.LowerBound());
    const Eigen::MatrixXd g = NumDiff(f, x);
    EXPECT_LT(RelativeError(data->Lx.transpose(), g), 1e-5) << "point " << i;
    // Hessian: Σ B''(h_i) ∇h_i ∇h_iᵀ with ∇h_i the finite-difference gradient of h_i.
    Eigen::MatrixXd hess = Eigen::MatrixXd::Zero(nq, nq);
    WholeBodyKinematics kin(*robot);
    for (const BodySphere& s : set.spheres) {
      auto h = [&](const Eigen::VectorXd& xx) {
        kin.Update(xx);
        const double d = std::min(PointsField(pts, kin.body(s.body) * s.centre, nullptr), 1.0);
        return Eigen::VectorXd::Constant(1, d - s.radius - o.map_margin);
      };
      const double hv = h(x)[0];
      if (hv + s.radius + o.map_margin >= 1.0) {
        ++clamped_seen;
        continue;
      }
      if (hv <= o.barrier.delta) ++relaxed_seen;
      const Eigen::VectorXd gh = NumDiff(h, x).transpose();
      hess += o.weight * o.barrier.SecondDerivative(hv) * gh * gh.transpose();
    }
    EXPECT_LT(RelativeError(data->Lxx, hess), 1e-5);
    EXPECT_EQ(data->Lu.norm() + data->Luu.norm() + data->Lux.norm(), 0.0);
  }
  EXPECT_GT(clamped_seen, 0);
  EXPECT_GT(relaxed_seen, 0);
}

TEST(JointLimitBarrierCost, GradientHessianAndLowerBound) {
  const auto robot = Robot();
  const int nq = 3 + robot->num_joints();
  JointLimitBarrierOptions o;
  o.weight = 0.3;
  const JointLimitBarrierCost cost(*robot, o, 0);
  EXPECT_EQ(cost.num_limited(), 3);  // joints 2, 3, 5 of the Gen3 (1, 4, 6 are continuous)
  std::mt19937 rng(13);
  auto data = cost.CreateData();
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::VectorXd x = 1.7 * RandomState(rng, nq);  // beyond the limits too
    cost.CalcDiff(data.get(), x, Eigen::VectorXd());
    auto f = [&](const Eigen::VectorXd& xx) {
      auto d = cost.CreateData();
      cost.Calc(d.get(), xx, Eigen::VectorXd());
      return Eigen::VectorXd::Constant(1, d->value);
    };
    auto g = [&](const Eigen::VectorXd& xx) {
      auto d = cost.CreateData();
      cost.CalcDiff(d.get(), xx, Eigen::VectorXd());
      return Eigen::VectorXd(d->Lx);
    };
    EXPECT_GT(data->value, cost.LowerBound());
    EXPECT_LT(RelativeError(data->Lx.transpose(), NumDiff(f, x)), 1e-6);
    EXPECT_LT(RelativeError(data->Lxx, NumDiff(g, x)), 1e-4);
  }
}

// Every feature at once: tool, base, posture, both barriers, planes with slack, RK4.
TimeDomainTask FullTask(std::mt19937& rng, const Eigen::Matrix3Xd* pts) {
  const auto robot = Robot();
  const int n = robot->num_joints();
  TimeDomainTask task;
  task.dts = NonUniformHorizon(2, 0.2, 2, 1.0);
  task.integrator = TimeIntegrator::kRk4;
  task.weights.tool = Eigen::VectorXd::Constant(6, 10.0);
  task.weights.base << 5.5, 10.0, 2.0;
  task.weights.posture = 0.7;
  task.posture = Eigen::VectorXd::Zero(n);
  TimeDomainReference ref;
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translation() << 1.0, 0.2, 0.8;
  ref.tool = tool;
  ref.base = Eigen::Vector3d(0.5, 0.1, 0.2);
  ref.path_heading = 0.4;
  task.references = {ref};
  task.joint_barrier = JointLimitBarrierOptions();
  task.barrier_spheres = std::make_shared<SphereSet>(RoughSphereApproximation(*robot));
  task.distance_field = [pts](const Eigen::Vector3d& p, Eigen::Vector3d* g) {
    return PointsField(*pts, p, g);
  };
  task.plane_spheres = task.barrier_spheres;
  task.planes = RandomPlanes(rng, *task.plane_spheres);
  task.slack = true;
  return task;
}

TEST(TimeDomainProblem, EvaluationDoesNotAllocateOnceDataExists) {
  std::mt19937 rng(15);
  const Eigen::Matrix3Xd pts = 2.0 * Eigen::Matrix3Xd::Random(3, 3);
  const auto robot = Robot();
  const StagewiseProblem p = BuildTimeDomainProblem(
      robot, 0.5 * RandomState(rng, 3 + robot->num_joints()), FullTask(rng, &pts));
  ProblemData data = CreateProblemData(p);
  const Eigen::VectorXd us = 0.3 * RandomState(rng, p.nu_total());
  // Stage-wise evaluation (what alddp and ipopt-ss use). The condensed derivatives of sc_ocp
  // allocate Eigen temporaries of their own (triple products), independent of these models.
  Evaluate(p, us, &data, true, false);  // warm-up
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 10; ++i) Evaluate(p, us, &data, true, false);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

// The built problem: condensed gradient (residual + scalar costs, through the rollout) against
// finite differences of the total cost, on a Coupled-MPC-like horizon with slack.
TEST(TimeDomainProblem, CondensedGradientMatchesFiniteDifferences) {
  const auto robot = Robot();
  const int n = robot->num_joints(), nq = 3 + n;
  std::mt19937 rng(14);
  const Eigen::Matrix3Xd pts = 2.0 * Eigen::Matrix3Xd::Random(3, 3);
  const TimeDomainTask task = FullTask(rng, &pts);
  const Eigen::VectorXd x0 = 0.5 * RandomState(rng, nq);
  const StagewiseProblem p = BuildTimeDomainProblem(robot, x0, task);
  ASSERT_EQ(p.num_stages(), 4);
  ASSERT_EQ(p.nu(0), nq + 1);
  EXPECT_TRUE(p.has_scalar_costs());
  EXPECT_EQ(p.scalar_costs(0).size(), 0u);  // knot 0 is fixed
  EXPECT_EQ(p.scalar_costs(1).size(), 2u);
  EXPECT_EQ(p.scalar_costs(4).size(), 2u);  // terminal
  ProblemData data = CreateProblemData(p);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd us = 0.3 * RandomState(rng, p.nu_total());
    for (int k = 0; k < 4; ++k)
      us[p.control_offset(k) + nq] = std::abs(us[p.control_offset(k) + nq]);
    Evaluate(p, us, &data, true, true);
    const Eigen::VectorXd grad = data.gradient;
    ProblemData scratch = CreateProblemData(p);
    auto f = [&](const Eigen::VectorXd& v) {
      return Eigen::VectorXd::Constant(1, Evaluate(p, v, &scratch, false));
    };
    EXPECT_LT(RelativeError(grad.transpose(), NumDiff(f, us)), 1e-5);
    auto c = [&](const Eigen::VectorXd& v) {
      Evaluate(p, v, &scratch, false);
      return Eigen::VectorXd(scratch.constraints);
    };
    EXPECT_LT(RelativeError(data.constraint_jacobian, NumDiff(c, us)), 1e-6);
  }
  // Invalid tasks are refused with a reason.
  TimeDomainTask bad = task;
  bad.dts.push_back(-1.0);
  EXPECT_THROW(BuildTimeDomainProblem(robot, x0, bad), std::invalid_argument);
  bad = task;
  bad.references.resize(2);
  EXPECT_THROW(BuildTimeDomainProblem(robot, x0, bad), std::invalid_argument);
  EXPECT_THROW(BuildTimeDomainProblem(robot, Eigen::VectorXd::Zero(3), task),
               std::invalid_argument);
}

TEST(TimeDomainProblem, ShiftMovesControlsByTheShift) {
  const auto robot = Robot();
  TimeDomainTask task;
  task.dts = NonUniformHorizon(4, 0.2, 2, 1.0);
  task.references = {TimeDomainReference()};
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3 + robot->num_joints());
  const StagewiseProblem p = BuildTimeDomainProblem(robot, x0, task);
  Eigen::VectorXd us(p.nu_total());
  for (int k = 0; k < p.num_stages(); ++k) us.segment(p.control_offset(k), p.nu(k)).setConstant(k);
  const Eigen::VectorXd s = ShiftControls(p, task.dts, us, 0.2);
  // Stage k starts at t_k + 0.2 in the old horizon: 0.2→1, 0.4→2, 0.6→3, 0.8→4, 1.8→4, 2.8→5.
  const double expected[] = {1, 2, 3, 4, 4, 5};
  for (int k = 0; k < p.num_stages(); ++k) EXPECT_EQ(s[p.control_offset(k)], expected[k]) << k;
}

}  // namespace
}  // namespace spatialchain
