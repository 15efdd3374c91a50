// `ceres` backend: least squares with bounds as parameter bounds and an augmented-Lagrangian
// outer loop, and its residual form against finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "ceres_residuals.h"
#include "common/backend_test_support.h"
#include "common/example_problems.h"
#include "common/finite_differences.h"
#include "common/mpc_examples.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

using examples::ExampleProblem;
using testing_util::Name;
using testing_util::SolveWith;

// High-accuracy solution by another backend: the first available of ipopt-ss, ipopt, nlopt.
const SolveResult& Reference(const ExampleProblem& ex) {
  return testing_util::Reference(ex, {"ipopt-ss", "ipopt", "nlopt"});
}

// --------------------------------------------------------------------------- every example
using CeresCase = std::tuple<ExampleProblem, std::string>;  // problem, linear solver

class CeresExamples : public ::testing::TestWithParam<CeresCase> {};

TEST_P(CeresExamples, ReachesTheReferenceSolution) {
  const auto& [ex, linear_solver] = GetParam();
  SolverOptions o;
  o.backend["ceres.linear_solver"] = linear_solver;
  const SolveResult r = SolveWith("ceres", ex, o);
  if (!ex.expect_feasible) {
    testing_util::ExpectReportedInfeasible(r);
    return;
  }
  ASSERT_NO_FATAL_FAILURE(testing_util::ExpectAgrees(r, Reference(ex)));
  // The AL multipliers make the controls a KKT point.
  EXPECT_LE(testing_util::KktResidual(*ex.problem, r.us, r.warm_start.constraint_multipliers),
            1e-4);
  EXPECT_GE(r.stationarity, 0.0);
  EXPECT_GE(r.details.at("outer_iterations"), 1.0);
}

INSTANTIATE_TEST_SUITE_P(AllProblems, CeresExamples,
                         ::testing::Combine(::testing::ValuesIn(examples::GenericExampleProblems()),
                                            ::testing::Values("dense_qr", "dense_normal_cholesky")),
                         [](const ::testing::TestParamInfo<CeresCase>& info) {
                           return Name(std::get<0>(info.param).name + "_" +
                                       std::get<1>(info.param));
                         });

// ---------------------------------------------------------------------- solver behaviour
TEST(CeresBackend, IsAvailableAndNamed) {
  auto solver = MakeSolver("ceres");
  EXPECT_TRUE(solver->available());
  EXPECT_EQ(solver->id(), "ceres");
}

TEST(CeresBackend, UnconstrainedProblemNeedsOneRound) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_reach");
  const SolveResult r = SolveWith("ceres", ex, SolverOptions());
  ASSERT_TRUE(r.solved()) << r.FullReport();
  EXPECT_EQ(r.details.at("outer_iterations"), 1.0);
  EXPECT_EQ(r.details.at("pinned_bounds"), 0.0);
}

TEST(CeresBackend, ActiveBoundsArePinned) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_bounds");
  const SolveResult r = SolveWith("ceres", ex, SolverOptions());
  ASSERT_TRUE(r.solved()) << r.FullReport();
  const Eigen::VectorXd lo = ex.problem->StackedLowerBounds(),
                        hi = ex.problem->StackedUpperBounds();
  int at_bound = 0;
  for (int i = 0; i < r.us.size(); ++i) at_bound += (r.us[i] == lo[i] || r.us[i] == hi[i]);
  EXPECT_GT(at_bound, 0);
  EXPECT_EQ(r.details.at("pinned_bounds"), at_bound);
  // Bound multipliers: + on upper, − on lower, zero inside.
  for (int i = 0; i < r.us.size(); ++i) {
    const double mu = r.warm_start.bound_multipliers[i];
    if (r.us[i] == hi[i]) {
      EXPECT_GT(mu, 0.0) << i;
    } else if (r.us[i] == lo[i]) {
      EXPECT_LT(mu, 0.0) << i;
    } else {
      EXPECT_EQ(mu, 0.0) << i;
    }
  }
}

TEST(CeresBackend, WarmStartReducesIterations) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_halfspaces");
  const SolveResult cold = SolveWith("ceres", ex, SolverOptions());
  ASSERT_TRUE(cold.solved()) << cold.FullReport();
  ASSERT_EQ(cold.warm_start.constraint_multipliers.size(), ex.problem->nc_total());
  EXPECT_GT(cold.warm_start.constraint_multipliers.maxCoeff(), 0.0);  // active planes
  const SolveResult warm = SolveWith("ceres", ex, SolverOptions(), &cold.warm_start);
  ASSERT_TRUE(warm.solved()) << warm.FullReport();
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_LT(warm.details.at("outer_iterations"), cold.details.at("outer_iterations"));
  EXPECT_NEAR(warm.cost, cold.cost, 1e-6 * cold.cost);
  EXPECT_LE((warm.us - cold.us).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(CeresBackend, BadOptionsAreRejectedNamingTheKey) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_reach");
  testing_util::ExpectRejectedOption("ceres", ex, "ceres.trust_region", "dogleg",
                                     {"ceres.linear_solver"});
  testing_util::ExpectRejectedOption("ceres", ex, "ceres.linear_solver", "sparse_schur",
                                     {"sparse_schur"});
  testing_util::ExpectRejectedOption("ceres", ex, "ceres.penalty_factor", "0.5");
  testing_util::ExpectRejectedOption("ceres", ex, "ceres.max_outer_iterations", "2.5");

  SolverOptions o;
  o.backend["ipopt.hessian"] = "whatever";  // not ours to judge
  const SolveResult r = SolveWith("ceres", ex, o);
  EXPECT_EQ(r.status, SolveStatus::kSolved) << r.FullReport();
}

TEST(CeresBackend, IterationLimitIsReported) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_halfspaces");
  SolverOptions o;
  o.max_iterations = 1;
  const SolveResult r = SolveWith("ceres", ex, o);
  EXPECT_EQ(r.status, SolveStatus::kIterationLimit) << r.FullReport();
  EXPECT_EQ(r.iterations, 1);
  EXPECT_TRUE(r.us.allFinite());
}

TEST(CeresBackend, OuterLoopLimitIsReported) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_halfspaces");
  SolverOptions o;
  o.backend["ceres.max_outer_iterations"] = "1";
  const SolveResult r = SolveWith("ceres", ex, o);
  EXPECT_NE(r.status, SolveStatus::kSolved) << r.FullReport();
  EXPECT_NE(r.message.find("ceres.max_outer_iterations"), std::string::npos) << r.message;
}

TEST(CeresBackend, TimeLimitIsReported) {
  const ExampleProblem ex = examples::GenericExampleProblem("double_integrator");
  SolverOptions o;
  o.time_limit_s = 1e-9;
  const SolveResult r = SolveWith("ceres", ex, o);
  EXPECT_EQ(r.status, SolveStatus::kTimeLimit) << r.FullReport();
}

TEST(CeresBackend, ProblemsItCannotMinimiseAreUnsupported) {
  auto solver = MakeSolver("ceres");
  std::string why;
  {
    // No controls.
    StageModel s;
    s.dynamics = std::make_shared<examples::PoseStepDynamics>(Eigen::Isometry3d::Identity(),
                                                              Eigen::Matrix3Xd::Zero(3, 0),
                                                              Eigen::Matrix3Xd::Zero(3, 0), 0.1);
    s.u_lower = s.u_upper = Eigen::VectorXd(0);
    const StagewiseProblem p(PoseSpaceInstance()->Neutral(), {s}, TerminalModel{});
    EXPECT_FALSE(solver->Supports(p, &why));
    EXPECT_NE(why.find("no controls"), std::string::npos) << why;
  }
  {
    // Controls but neither residuals nor constraints: nothing for least squares.
    StageModel s;
    s.dynamics = examples::PoseStepDynamics::Revolute(Eigen::Isometry3d::Identity(),
                                                      Eigen::Vector3d::UnitZ(), 0.1);
    s.u_lower = Eigen::VectorXd::Constant(1, -1.0);
    s.u_upper = Eigen::VectorXd::Constant(1, 1.0);
    const StagewiseProblem p(PoseSpaceInstance()->Neutral(), {s}, TerminalModel{});
    EXPECT_FALSE(solver->Supports(p, &why));
    EXPECT_NE(why.find("neither cost residuals nor constraints"), std::string::npos) << why;
    const SolveResult r = solver->Solve(p, Eigen::VectorXd::Zero(1), SolverOptions());
    EXPECT_EQ(r.status, SolveStatus::kUnsupported);
    EXPECT_EQ(r.message, why);
  }
}

// Separate Ceres problems are independent: concurrent solves give the serial answer.
TEST(CeresBackend, ConcurrentSolvesAgree) {
  const ExampleProblem ex = examples::GenericExampleProblem("mixed_spaces");
  const SolveResult serial = SolveWith("ceres", ex, SolverOptions());
  ASSERT_TRUE(serial.solved());
  SolveResult a, b;
  std::thread ta([&] { a = SolveWith("ceres", ex, SolverOptions()); });
  std::thread tb([&] { b = SolveWith("ceres", ex, SolverOptions()); });
  ta.join();
  tb.join();
  EXPECT_EQ(a.us, serial.us);
  EXPECT_EQ(b.us, serial.us);
}

// ------------------------------------------------------------------- least-squares form
class LeastSquaresForm : public ::testing::TestWithParam<ExampleProblem> {};

// Bounds to sample controls in: infinite ones (slacks) replaced by `fallback`.
Eigen::VectorXd FiniteOr(Eigen::VectorXd bounds, double fallback) {
  for (int i = 0; i < bounds.size(); ++i) {
    if (!std::isfinite(bounds[i])) bounds[i] = fallback;
  }
  return bounds;
}

// ½‖ρ‖² of the cost rows is the problem's cost; of the penalty rows, the AL penalty.
TEST_P(LeastSquaresForm, HalfSquaredNormIsCostPlusPenalty) {
  const StagewiseProblem& p = *GetParam().problem;
  internal::CondensedLeastSquares ls(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::VectorXd lo = FiniteOr(p.StackedLowerBounds(), -1.0),
                        hi = FiniteOr(p.StackedUpperBounds(), 1.0);
  Eigen::VectorXd u(p.nu_total());
  for (int i = 0; i < u.size(); ++i) u[i] = lo[i] + uni(rng) * (hi[i] - lo[i]);
  Eigen::VectorXd lambda(p.nc_total());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = 2.0 * uni(rng);
  const double rho = 7.0;
  Eigen::VectorXd res(ls.num_rows());
  ASSERT_TRUE(ls.Evaluate(u.data(), lambda, rho, res.data(), nullptr));
  ProblemData data = CreateProblemData(p);
  const double cost = Evaluate(p, u, &data, false);
  // Scalar-cost rows carry ℓ − ℓ_lo: the offset is Σ ℓ_lo.
  EXPECT_NEAR(0.5 * res.head(ls.num_cost_rows()).squaredNorm() + ls.cost_offset(), cost,
              1e-12 * (1.0 + std::abs(cost) + std::abs(ls.cost_offset())));
  double penalty = 0.0;
  for (int i = 0; i < p.nc_total(); ++i) {
    const double s = std::max(0.0, data.constraints[i] + lambda[i] / rho);
    penalty += 0.5 * rho * s * s;
  }
  EXPECT_NEAR(0.5 * res.tail(p.nc_total()).squaredNorm(), penalty, 1e-12 * (1.0 + penalty));
}

TEST_P(LeastSquaresForm, JacobianMatchesFiniteDifferences) {
  const StagewiseProblem& p = *GetParam().problem;
  internal::CondensedLeastSquares ls(p);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::VectorXd lo = FiniteOr(p.StackedLowerBounds(), -1.0),
                        hi = FiniteOr(p.StackedUpperBounds(), 1.0);
  const int rows = ls.num_rows(), n = ls.num_controls();
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd u(n);
    for (int i = 0; i < n; ++i) u[i] = lo[i] + uni(rng) * (hi[i] - lo[i]);
    Eigen::VectorXd lambda(p.nc_total());
    for (int i = 0; i < lambda.size(); ++i) lambda[i] = uni(rng);
    const double rho = 3.0;
    Eigen::VectorXd res(rows);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jac(rows, n);
    ASSERT_TRUE(ls.Evaluate(u.data(), lambda, rho, res.data(), jac.data()));
    // The penalty rows kink where constraint + λ/ρ = 0: the checker tells those apart.
    const auto residuals = [&](const Eigen::VectorXd& v) {
      Eigen::VectorXd r(rows);
      EXPECT_TRUE(ls.Evaluate(v.data(), lambda, rho, r.data(), nullptr));
      return r;
    };
    EXPECT_TRUE(testing_util::MatchesDifferences(jac, residuals, u,
                                                 testing_util::EntryTolerance(1e-5), true))
        << "trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(AllProblems, LeastSquaresForm,
                         ::testing::ValuesIn(examples::GenericExampleProblems()),
                         [](const ::testing::TestParamInfo<ExampleProblem>& info) {
                           return Name(info.param.name);
                         });
// The time-domain examples have scalar (barrier) costs: rows sqrt(2 (ℓ − ℓ_lo)).
INSTANTIATE_TEST_SUITE_P(TimeDomain, LeastSquaresForm,
                         ::testing::ValuesIn(examples::TimeDomainExampleProblems()),
                         [](const ::testing::TestParamInfo<ExampleProblem>& info) {
                           return Name(info.param.name);
                         });

// A scalar cost without a finite lower bound has no least-squares form: declined, with why.
class UnboundedScalarCost final : public ScalarCostModel {
 public:
  UnboundedScalarCost() : ScalarCostModel(std::make_shared<EuclideanSpace>(1), 0) {}
  std::string name() const override { return "linear"; }
  void Calc(ScalarCostData* d, const ConstVectorRef& x, const ConstVectorRef&) const override {
    d->value = x[0];
  }
  void CalcDiff(ScalarCostData* d, const ConstVectorRef& x,
                const ConstVectorRef& u) const override {
    Calc(d, x, u);
    d->Lx.setConstant(1.0);
  }
};

TEST(CeresBackend, DeclinesScalarCostsWithoutALowerBound) {
  StageModel s;
  s.dynamics = std::make_shared<examples::LinearDynamics>(
      Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Identity(1, 1), Eigen::VectorXd::Zero(1));
  s.u_lower = Eigen::VectorXd::Constant(1, -1.0);
  s.u_upper = Eigen::VectorXd::Constant(1, 1.0);
  TerminalModel t;
  t.scalar_costs.push_back(std::make_shared<UnboundedScalarCost>());
  const StagewiseProblem p(Eigen::VectorXd::Zero(1), {s}, t);
  std::string why;
  EXPECT_FALSE(MakeSolver("ceres")->Supports(p, &why));
  EXPECT_NE(why.find("lower bound"), std::string::npos) << why;
  // The others take it: the minimum is at the lower control bound.
  SolverOptions o;
  const SolveResult r = MakeSolver("alddp")->Solve(p, Eigen::VectorXd::Zero(1), o);
  EXPECT_TRUE(r.solved()) << r.BriefReport();
  EXPECT_NEAR(r.us[0], -1.0, 1e-8);
  EXPECT_NEAR(r.cost, -1.0, 1e-8);
}

}  // namespace
}  // namespace spatialchain
