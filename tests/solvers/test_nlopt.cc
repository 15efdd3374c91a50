// `nlopt` backend: NLopt SLSQP on the condensed problem.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "common/backend_test_support.h"
#include "common/example_problems.h"
#include "common/finite_differences.h"
#include "nlopt_problem.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

using examples::ExampleProblem;
using testing_util::Name;
using testing_util::SolveWith;

// High-accuracy solution by another backend: the first available of ipopt-ss, ipopt, ceres.
const SolveResult& Reference(const ExampleProblem& ex) {
  return testing_util::Reference(ex, {"ipopt-ss", "ipopt", "ceres"});
}

class NloptExamples : public ::testing::TestWithParam<ExampleProblem> {};

TEST_P(NloptExamples, ReachesTheReferenceSolution) {
  const ExampleProblem& ex = GetParam();
  const SolveResult r = SolveWith("nlopt", ex, SolverOptions());
  if (!ex.expect_feasible) {
    testing_util::ExpectReportedInfeasible(r);
    return;
  }
  ASSERT_NO_FATAL_FAILURE(testing_util::ExpectAgrees(r, Reference(ex)));
  // The least-squares multiplier estimate is consistent with the reported stationarity and
  // makes the controls a KKT point.
  const double kkt =
      testing_util::KktResidual(*ex.problem, r.us, r.warm_start.constraint_multipliers);
  EXPECT_NEAR(kkt, r.stationarity, 1e-9 + 1e-6 * kkt);
  EXPECT_LE(kkt, 1e-4);
  EXPECT_GT(r.iterations, 0);
}

INSTANTIATE_TEST_SUITE_P(AllProblems, NloptExamples,
                         ::testing::ValuesIn(examples::GenericExampleProblems()),
                         [](const ::testing::TestParamInfo<ExampleProblem>& info) {
                           return Name(info.param.name);
                         });

TEST(NloptBackend, IsAvailableAndNamed) {
  auto solver = MakeSolver("nlopt");
  EXPECT_TRUE(solver->available());
  EXPECT_EQ(solver->id(), "nlopt");
}

// Without the Gauss-Newton variable scaling SLSQP still solves well-scaled problems.
TEST(NloptBackend, UnscaledVariantSolvesTheReach) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_reach");
  SolverOptions o;
  o.backend["nlopt.scaling"] = "none";
  const SolveResult r = SolveWith("nlopt", ex, o);
  ASSERT_TRUE(r.solved()) << r.FullReport();
  const SolveResult& ref = Reference(ex);
  EXPECT_NEAR(r.cost, ref.cost, 1e-6 * ref.cost);
}

TEST(NloptBackend, WarmStartReducesEvaluations) {
  for (const std::string name : {"chain9_halfspaces", "double_integrator"}) {
    const ExampleProblem ex = examples::GenericExampleProblem(name);
    const SolveResult cold = SolveWith("nlopt", ex, SolverOptions());
    ASSERT_TRUE(cold.solved()) << cold.FullReport();
    const SolveResult warm = SolveWith("nlopt", ex, SolverOptions(), &cold.warm_start);
    ASSERT_TRUE(warm.solved()) << warm.FullReport();
    EXPECT_LT(warm.iterations, cold.iterations) << name;
    EXPECT_NEAR(warm.cost, cold.cost, 1e-6 * cold.cost) << name;
  }
}

TEST(NloptBackend, BadOptionsAreRejectedNamingTheKey) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_reach");
  testing_util::ExpectRejectedOption("nlopt", ex, "nlopt.algorithm", "cobyla", {"nlopt.xtol_rel"});
  testing_util::ExpectRejectedOption("nlopt", ex, "nlopt.xtol_rel", "-1");
  testing_util::ExpectRejectedOption("nlopt", ex, "nlopt.scaling", "diagonal", {"diagonal"});
}

TEST(NloptBackend, IterationLimitIsReported) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_halfspaces");
  SolverOptions o;
  o.max_iterations = 1;
  const SolveResult r = SolveWith("nlopt", ex, o);
  EXPECT_EQ(r.status, SolveStatus::kIterationLimit) << r.FullReport();
  EXPECT_EQ(r.iterations, 1);
  EXPECT_NE(r.message.find("MAXEVAL"), std::string::npos) << r.message;
}

TEST(NloptBackend, TimeLimitIsReported) {
  const ExampleProblem ex = examples::GenericExampleProblem("double_integrator");
  SolverOptions o;
  o.time_limit_s = 1e-9;
  const SolveResult r = SolveWith("nlopt", ex, o);
  EXPECT_EQ(r.status, SolveStatus::kTimeLimit) << r.FullReport();
}

TEST(NloptBackend, ProblemWithoutControlsIsUnsupported) {
  StageModel s;
  s.dynamics = std::make_shared<examples::PoseStepDynamics>(Eigen::Isometry3d::Identity(),
                                                            Eigen::Matrix3Xd::Zero(3, 0),
                                                            Eigen::Matrix3Xd::Zero(3, 0), 0.1);
  s.u_lower = s.u_upper = Eigen::VectorXd(0);
  const StagewiseProblem p(PoseSpaceInstance()->Neutral(), {s}, TerminalModel{});
  const SolveResult r = MakeSolver("nlopt")->Solve(p, Eigen::VectorXd(0), SolverOptions());
  EXPECT_EQ(r.status, SolveStatus::kUnsupported);
  EXPECT_NE(r.message.find("no controls"), std::string::npos) << r.message;
}

// The callbacks NLopt sees: gradients in the scaled variables against finite differences.
class ScaledCallbacks : public ::testing::TestWithParam<ExampleProblem> {};

TEST_P(ScaledCallbacks, GradientsMatchFiniteDifferences) {
  const StagewiseProblem& p = *GetParam().problem;
  const int n = p.nu_total(), m = p.nc_total();
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::VectorXd lo = p.StackedLowerBounds(), hi = p.StackedUpperBounds();
  Eigen::VectorXd u(n);
  for (int i = 0; i < n; ++i) u[i] = lo[i] + uni(rng) * (hi[i] - lo[i]);
  const Eigen::VectorXd scale = internal::ScaledCondensedProblem::GaussNewtonScaling(p, u);
  ASSERT_TRUE((scale.array() > 0.0).all());
  EXPECT_GT(scale.maxCoeff() / scale.minCoeff(), 1.5);  // a non-trivial scaling is tested
  internal::ScaledCondensedProblem sp(p, scale);
  const Eigen::VectorXd y = u.cwiseProduct(scale);
  Eigen::VectorXd grad(n), c(m), cp(m);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jac(m, n);
  const double f = internal::ScaledCondensedProblem::Objective(n, y.data(), grad.data(), &sp);
  internal::ScaledCondensedProblem::Constraints(m, c.data(), n, y.data(), jac.data(), &sp);
  ProblemData data = CreateProblemData(p);
  EXPECT_NEAR(f, Evaluate(p, u, &data, false), 1e-12 * (1.0 + std::abs(f)));
  const auto objective = [&](const Eigen::VectorXd& v) {
    return Eigen::VectorXd::Constant(
        1, internal::ScaledCondensedProblem::Objective(n, v.data(), nullptr, &sp));
  };
  const auto constraints = [&](const Eigen::VectorXd& v) {
    internal::ScaledCondensedProblem::Constraints(m, cp.data(), n, v.data(), nullptr, &sp);
    return Eigen::VectorXd(cp);
  };
  EXPECT_TRUE(testing_util::MatchesDifferences(grad.transpose(), objective, y,
                                               testing_util::EntryTolerance(1e-5), false, "grad"));
  EXPECT_TRUE(testing_util::MatchesDifferences(jac, constraints, y,
                                               testing_util::EntryTolerance(1e-5), false, "jac"));
  // Re-asking at the same point does not re-evaluate.
  const int evaluations = sp.evaluations();
  internal::ScaledCondensedProblem::Objective(n, y.data(), grad.data(), &sp);
  internal::ScaledCondensedProblem::Constraints(m, c.data(), n, y.data(), jac.data(), &sp);
  EXPECT_EQ(sp.evaluations(), evaluations + 1);
}

INSTANTIATE_TEST_SUITE_P(AllProblems, ScaledCallbacks,
                         ::testing::ValuesIn(examples::GenericExampleProblems()),
                         [](const ::testing::TestParamInfo<ExampleProblem>& info) {
                           return Name(info.param.name);
                         });

}  // namespace
}  // namespace spatialchain
