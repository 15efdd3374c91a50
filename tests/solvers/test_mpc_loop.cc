// Receding-horizon loops on the time-domain problem reach a static target in free space:
// solve, apply u₀ for one step, shift the solution as the next warm start.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "common/mpc_examples.h"
#include "spatialchain/formulation/time_domain_dynamics.h"
#include "spatialchain/formulation/whole_body_kinematics.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

struct LoopResult {
  double tool_error = 0.0, base_error = 0.0;
  int failures = 0;
};

// Runs `ticks` MPC steps of `step_s` from x (the plant integrates u₀ exactly).
LoopResult RunLoop(const std::string& backend, TimeDomainTask task, Eigen::VectorXd x, int ticks,
                   double step_s, int first_iterations, int iterations) {
  const auto robot = examples::DefaultRobot();
  const auto solver = MakeSolver(backend);
  const BaseArmPropagation plant(robot->num_joints(), step_s, TimeIntegrator::kExact);
  auto plant_data = plant.CreateData();
  SolverOptions options;
  options.max_iterations = first_iterations;
  WarmStart warm;
  LoopResult out;
  for (int t = 0; t < ticks; ++t) {
    const StagewiseProblem p = BuildTimeDomainProblem(robot, x, task);
    const Eigen::VectorXd guess = Eigen::VectorXd::Zero(p.nu_total());
    const SolveResult r = solver->Solve(p, guess, options, warm.empty() ? nullptr : &warm);
    options.max_iterations = iterations;
    const bool usable =
        r.status == SolveStatus::kSolved || r.status == SolveStatus::kIterationLimit;
    if (!usable) {
      ++out.failures;
      warm = WarmStart();
      continue;  // the fallback: stop for this tick
    }
    plant.Calc(plant_data.get(), x, r.us.head(p.nu(0)).head(plant.nu()));
    x = plant_data->xnext;
    warm = r.warm_start;
    warm.us = ShiftControls(p, task.dts, r.us, step_s);
    warm.xs.clear();
  }
  WholeBodyKinematics kin(*robot);
  kin.Update(x);
  const TimeDomainReference& ref = task.references.back();
  if (ref.tool) out.tool_error = (kin.tool().translation() - ref.tool->translation()).norm();
  if (ref.base) out.base_error = (x.head<2>() - ref.base->head<2>()).norm();
  return out;
}

// SLQ-MPC-like: alddp, 50 iterations on the first tick then 4, horizon 10 × 0.1 s.
TEST(MpcLoop, AlddpReachesAStaticToolTarget) {
  const auto robot = examples::DefaultRobot();
  Eigen::VectorXd x0;
  const TimeDomainTask task = examples::FreeTargetTask(*robot, &x0);
  WholeBodyKinematics kin(*robot);
  kin.Update(x0);
  const double start = (kin.tool().translation() - task.references[0].tool->translation()).norm();
  const LoopResult r = RunLoop("alddp", task, x0, 80, 0.1, 50, 4);
  std::cout << "  tool error " << start << " m -> " << r.tool_error << " m\n";
  EXPECT_GT(start, 0.2);
  EXPECT_EQ(r.failures, 0);
  EXPECT_LT(r.tool_error, 0.01);
}

// Coupled-MPC-like: ipopt, RK4, 4 × 0.2 s then 1.0 s stages, slack, a far wall; base target.
TEST(MpcLoop, IpoptReachesAStaticBaseTargetWithSlackRows) {
  const auto robot = examples::DefaultRobot();
  const int n = robot->num_joints();
  TimeDomainTask task;
  task.dts = NonUniformHorizon(4, 0.2, 4, 1.0);
  task.integrator = TimeIntegrator::kRk4;
  task.weights.base << 5.5, 10.0, 2.0;
  task.weights.posture = 0.7;
  task.posture = Eigen::VectorXd::Zero(n);
  task.weights.control = Eigen::VectorXd::Constant(3 + n, 15.0);
  task.weights.control.head<3>() << 31.0, 31.0, 1.9;
  TimeDomainReference ref;
  ref.base = Eigen::Vector3d(0.8, -0.4, 0.3);
  task.references = {ref};
  task.plane_spheres = std::make_shared<SphereSet>(RoughSphereApproximation(*robot));
  for (int i = 0; i < static_cast<int>(task.plane_spheres->spheres.size()); ++i) {
    task.planes.push_back({i, Eigen::Vector3d::UnitX(), Eigen::VectorXd::Constant(1, 5.0)});
  }
  task.slack = true;
  const LoopResult r = RunLoop("ipopt", task, Eigen::VectorXd::Zero(3 + n), 80, 0.2, 200, 50);
  std::cout << "  base error -> " << r.base_error << " m\n";
  EXPECT_EQ(r.failures, 0);
  EXPECT_LT(r.base_error, 0.02);
}

// The wall rows of mpc_plane_slack are active at the solution (the base stops at the wall).
TEST(MpcRows, WallRowsActiveAtTheSolution) {
  for (const auto& ex : examples::TimeDomainExampleProblems()) {
    if (ex.name != "mpc_plane_slack") continue;
    SolverOptions o;
    o.max_iterations = 500;
    const SolveResult r = MakeSolver("alddp")->Solve(*ex.problem, ex.initial_guess, o);
    ASSERT_TRUE(r.solved()) << r.BriefReport();
    ProblemData d = CreateProblemData(*ex.problem);
    Evaluate(*ex.problem, r.us, &d, false);
    EXPECT_GT(d.constraints.maxCoeff(), -1e-5) << "no wall row is active";
    EXPECT_LT(d.constraints.maxCoeff(), 1e-6);
  }
}

// Coupled-MPC's "done when": in a corridor narrower than 2(r + m) for the chassis spheres the
// slack must take the excess, at every stage, and the rows hold with it.
TEST(MpcRows, SlackFlaggedInACorridorNarrowerThanTheSpheres) {
  const auto robot = examples::DefaultRobot();
  const int n = robot->num_joints(), nq = 3 + n;
  TimeDomainTask task;
  task.dts = NonUniformHorizon(4, 0.2, 2, 1.0);
  task.integrator = TimeIntegrator::kRk4;
  task.weights.base << 5.5, 10.0, 2.0;
  task.weights.control = Eigen::VectorXd::Constant(nq, 15.0);
  TimeDomainReference ref;
  ref.base = Eigen::Vector3d(1.0, 0.0, 0.0);
  task.references = {ref};
  auto spheres = std::make_shared<SphereSet>(RoughSphereApproximation(*robot));
  task.plane_spheres = spheres;
  const double half_width = 0.3;  // corridor |y| ≤ 0.3 < r_chassis + m = 0.403
  double worst = 0.0;             // the largest r + m − half_width over the spheres
  for (int i = 0; i < static_cast<int>(spheres->spheres.size()); ++i) {
    Eigen::Matrix3Xd normals(3, 2);
    normals << 0, 0, 1, -1, 0, 0;
    task.planes.push_back({i, normals, Eigen::VectorXd::Constant(2, half_width)});
    worst = std::max(worst, spheres->spheres[i].radius + task.plane_margin - half_width);
  }
  task.slack = true;
  const StagewiseProblem p = BuildTimeDomainProblem(robot, Eigen::VectorXd::Zero(nq), task);
  SolverOptions o;
  o.max_iterations = 500;
  for (const std::string id : {"alddp", "ipopt"}) {
    const SolveResult r = MakeSolver(id)->Solve(p, Eigen::VectorXd::Zero(p.nu_total()), o);
    ASSERT_TRUE(r.solved()) << id << ": " << r.BriefReport();
    EXPECT_LT(r.max_violation, 1e-6) << id;
    for (int k = 0; k < p.num_stages(); ++k) {
      // Two opposite rows: 2 σ ≥ 2 (r + m) − 2 half_width at least, so σ ≥ worst.
      EXPECT_GT(r.us[p.control_offset(k) + nq], worst - 1e-4) << id << " stage " << k;
    }
  }
}

}  // namespace
}  // namespace spatialchain
