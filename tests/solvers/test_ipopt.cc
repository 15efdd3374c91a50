// `ipopt` (multiple shooting) and `ipopt-ss` (single shooting) backends, and the derivatives of
// their NLP transcriptions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "common/backend_test_support.h"
#include "common/example_problems.h"
#ifdef SC_WITH_CHAIN_EXAMPLES
#include "common/chain_examples.h"
#endif
#include "common/finite_differences.h"
#include "ipopt_transcription.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

using examples::ExampleProblem;
using internal::HessianMode;
using internal::MultipleShootingNlp;
using internal::NlpTranscription;
using internal::SingleShootingNlp;

using testing_util::Name;
using testing_util::SolveWith;

// High-accuracy solution of `ex` by the *other* Ipopt transcription (cached; this binary is built
// only with Ipopt, so the shared helper's availability check never skips it).
const SolveResult& Reference(const std::string& id, const ExampleProblem& ex) {
  return testing_util::Reference(ex, {id == "ipopt" ? "ipopt-ss" : "ipopt"});
}

// ------------------------------------------------------------------------- every example
using BackendCase = std::tuple<ExampleProblem, std::string, std::string>;  // problem, id, hessian

class IpoptExamples : public ::testing::TestWithParam<BackendCase> {};

TEST_P(IpoptExamples, ReachesTheReferenceSolution) {
  const auto& [ex, id, hessian] = GetParam();
  SolverOptions o;
  o.backend[id + ".hessian"] = hessian;
  // Quasi-Newton needs more iterations than the default 200 on mixed_spaces (~180 in Release).
  if (hessian == "limited-memory") o.max_iterations = 1000;
  const SolveResult r = SolveWith(id, ex, o);
  if (!ex.expect_feasible) {
    testing_util::ExpectReportedInfeasible(r);
    return;
  }
  if (id == "ipopt" && hessian == "gauss-newton" && ex.name == "chain9_out_of_reach") {
    // Documented limitation: in multiple shooting, Gauss-Newton drops the defects' curvature,
    // which the large costates of an unreachable target weight heavily; Ipopt then oscillates.
    // It must say so rather than claim a solution.
    if (r.status != SolveStatus::kSolved) {
      EXPECT_EQ(r.status, SolveStatus::kIterationLimit) << r.FullReport();
      return;
    }
  }
  testing_util::ExpectAgrees(r, Reference(id, ex));
  // Ipopt's multipliers make the returned controls a KKT point of the condensed problem.
  EXPECT_LE(testing_util::KktResidual(*ex.problem, r.us, r.warm_start.constraint_multipliers),
            1e-5);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GE(r.stationarity, 0.0);
}

INSTANTIATE_TEST_SUITE_P(AllProblems, IpoptExamples,
                         ::testing::Combine(::testing::ValuesIn(examples::GenericExampleProblems()),
                                            ::testing::Values("ipopt", "ipopt-ss"),
                                            ::testing::Values("gauss-newton", "limited-memory",
                                                              "finite-difference")),
                         [](const ::testing::TestParamInfo<BackendCase>& info) {
                           return Name(std::get<0>(info.param).name + "_" +
                                       std::get<1>(info.param) + "_" + std::get<2>(info.param));
                         });

// ----------------------------------------------------------------------- solver behaviour
class IpoptBackend : public ::testing::TestWithParam<std::string> {};

TEST_P(IpoptBackend, IsAvailableAndNamed) {
  auto solver = MakeSolver(GetParam());
  EXPECT_TRUE(solver->available());
  EXPECT_EQ(solver->id(), GetParam());
}

// Defaults: finite-difference (exact) Hessian for multiple shooting, Gauss-Newton for the
// condensed NLP; the message names the Hessian used.
TEST_P(IpoptBackend, DefaultHessianIsDocumented) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_reach");
  const SolveResult r = SolveWith(GetParam(), ex, SolverOptions());
  ASSERT_TRUE(r.solved()) << r.FullReport();
  const std::string expected = GetParam() == "ipopt" ? "finite-difference" : "gauss-newton";
  EXPECT_NE(r.message.find(expected + " Hessian"), std::string::npos) << r.message;
  SolverOptions o;
  o.backend[GetParam() + ".hessian"] = "finite-difference";  // the honest name of "exact"
  const SolveResult fd = SolveWith(GetParam(), ex, o);
  ASSERT_TRUE(fd.solved()) << fd.FullReport();
  EXPECT_NE(fd.message.find("finite-difference Hessian"), std::string::npos) << fd.message;
  EXPECT_GT(fd.details.at("hessian_nonzeros"), 0.0);
  o.backend[GetParam() + ".hessian"] = "limited-memory";
  const SolveResult lm = SolveWith(GetParam(), ex, o);
  ASSERT_TRUE(lm.solved()) << lm.FullReport();
  EXPECT_EQ(lm.details.at("hessian_evaluations"), 0.0);
}

TEST_P(IpoptBackend, WarmStartReducesIterations) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_halfspaces");
  const SolveResult cold = SolveWith(GetParam(), ex, SolverOptions());
  ASSERT_TRUE(cold.solved()) << cold.FullReport();
  ASSERT_EQ(cold.warm_start.constraint_multipliers.size(), ex.problem->nc_total());
  if (GetParam() == "ipopt") {
    ASSERT_EQ(cold.warm_start.xs.size(), cold.xs.size());
    EXPECT_GT(cold.warm_start.dynamics_multipliers.size(), 0);
  }
  const SolveResult warm = SolveWith(GetParam(), ex, SolverOptions(), &cold.warm_start);
  ASSERT_TRUE(warm.solved()) << warm.FullReport();
  EXPECT_EQ(warm.details.at("warm_started_duals"), 1.0);
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_NEAR(warm.cost, cold.cost, 1e-6 * cold.cost);
  EXPECT_LE((warm.us - cold.us).cwiseAbs().maxCoeff(), 1e-4);

  // warm_start = false ignores it.
  SolverOptions no_warm;
  no_warm.warm_start = false;
  const SolveResult ignored = SolveWith(GetParam(), ex, no_warm, &cold.warm_start);
  EXPECT_EQ(ignored.iterations, cold.iterations);
}

TEST_P(IpoptBackend, PrimalOnlyWarmStartStillSolves) {
  const ExampleProblem ex = examples::GenericExampleProblem("mixed_spaces");
  const SolveResult cold = SolveWith(GetParam(), ex, SolverOptions());
  ASSERT_TRUE(cold.solved()) << cold.FullReport();
  WarmStart primal;
  primal.us = cold.us;
  const SolveResult warm = SolveWith(GetParam(), ex, SolverOptions(), &primal);
  ASSERT_TRUE(warm.solved()) << warm.FullReport();
  EXPECT_EQ(warm.details.at("warm_started_duals"), 0.0);
  EXPECT_NEAR(warm.cost, cold.cost, 1e-6 * cold.cost);
}

TEST_P(IpoptBackend, UnknownOptionIsRejectedNamingTheKey) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_reach");
  const std::string id = GetParam();
  testing_util::ExpectRejectedOption(id, ex, id + ".no_such_option", "1",
                                     {id + ".hessian"});  // lists known
  testing_util::ExpectRejectedOption(id, ex, id + ".hessian", "newton", {"newton"});
  testing_util::ExpectRejectedOption(id, ex, id + ".mu_init", "fast");
  testing_util::ExpectRejectedOption(id, ex, id + ".mu_init", "-1");

  // Other backends' options are theirs to check.
  SolverOptions o;
  o.backend["ceres.whatever"] = "1";
  const SolveResult r = SolveWith(id, ex, o);
  EXPECT_EQ(r.status, SolveStatus::kSolved) << r.FullReport();
}

TEST_P(IpoptBackend, IterationLimitIsReported) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_halfspaces");
  SolverOptions o;
  o.max_iterations = 1;
  const SolveResult r = SolveWith(GetParam(), ex, o);
  EXPECT_EQ(r.status, SolveStatus::kIterationLimit) << r.FullReport();
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(r.us.size(), ex.problem->nu_total());
  EXPECT_TRUE(r.us.allFinite());
}

TEST_P(IpoptBackend, TimeLimitIsReported) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_halfspaces");
  SolverOptions o;
  o.time_limit_s = 1e-9;
  const SolveResult r = SolveWith(GetParam(), ex, o);
  EXPECT_EQ(r.status, SolveStatus::kTimeLimit) << r.FullReport();
}

TEST_P(IpoptBackend, ProblemWithoutControlsIsUnsupported) {
  auto fixed = std::make_shared<examples::PoseStepDynamics>(Eigen::Isometry3d::Identity(),
                                                            Eigen::Matrix3Xd::Zero(3, 0),
                                                            Eigen::Matrix3Xd::Zero(3, 0), 0.1);
  StageModel s;
  s.dynamics = fixed;
  s.u_lower = s.u_upper = Eigen::VectorXd(0);
  const StagewiseProblem p(PoseSpaceInstance()->Neutral(), {s}, TerminalModel{});
  auto solver = MakeSolver(GetParam());
  std::string why;
  EXPECT_FALSE(solver->Supports(p, &why));
  EXPECT_NE(why.find("no controls"), std::string::npos) << why;
  const SolveResult r = solver->Solve(p, Eigen::VectorXd(0), SolverOptions());
  EXPECT_EQ(r.status, SolveStatus::kUnsupported);
}

INSTANTIATE_TEST_SUITE_P(Ids, IpoptBackend, ::testing::Values("ipopt", "ipopt-ss"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return Name(info.param);
                         });

// Ipopt 3.11 + MUMPS is not re-entrant: the backend serialises solves. Two threads solving
// at once must neither crash nor change the answer.
TEST(IpoptConcurrency, TwoThreadsSolveSafelyAndDeterministically) {
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_halfspaces");
  const SolveResult serial_ms = SolveWith("ipopt", ex, SolverOptions());
  const SolveResult serial_ss = SolveWith("ipopt-ss", ex, SolverOptions());
  ASSERT_TRUE(serial_ms.solved());
  ASSERT_TRUE(serial_ss.solved());
  constexpr int kRuns = 4;
  std::vector<SolveResult> ms(kRuns), ss(kRuns);
  std::thread a([&] {
    for (int i = 0; i < kRuns; ++i) ms[i] = SolveWith("ipopt", ex, SolverOptions());
  });
  std::thread b([&] {
    for (int i = 0; i < kRuns; ++i) ss[i] = SolveWith("ipopt-ss", ex, SolverOptions());
  });
  a.join();
  b.join();
  for (int i = 0; i < kRuns; ++i) {
    EXPECT_TRUE(ms[i].solved()) << ms[i].FullReport();
    EXPECT_TRUE(ss[i].solved()) << ss[i].FullReport();
    EXPECT_EQ(ms[i].iterations, serial_ms.iterations);
    EXPECT_EQ(ss[i].iterations, serial_ss.iterations);
    EXPECT_DOUBLE_EQ(ms[i].cost, serial_ms.cost);
    EXPECT_DOUBLE_EQ(ss[i].cost, serial_ss.cost);
  }
}

// ------------------------------------------------------------- transcription derivatives
// Dense Jacobian from the triplets (duplicates summed).
Eigen::MatrixXd DenseJacobian(NlpTranscription* nlp, const Eigen::VectorXd& z) {
  std::vector<double> v(nlp->jacobian_rows().size());
  EXPECT_TRUE(nlp->JacobianValues(z.data(), v.data()));
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(nlp->m(), nlp->n());
  for (std::size_t i = 0; i < v.size(); ++i)
    j(nlp->jacobian_rows()[i], nlp->jacobian_cols()[i]) += v[i];
  return j;
}

Eigen::MatrixXd DenseHessian(NlpTranscription* nlp, const Eigen::VectorXd& z, double sigma,
                             const Eigen::VectorXd& lambda) {
  std::vector<double> v(nlp->hessian_rows().size());
  EXPECT_TRUE(nlp->HessianValues(z.data(), sigma, lambda.data(), v.data()));
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(nlp->n(), nlp->n());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const int r = nlp->hessian_rows()[i], c = nlp->hessian_cols()[i];
    EXPECT_GE(r, c) << "Hessian entries must be in the lower triangle";
    h(r, c) += v[i];
    if (r != c) h(c, r) += v[i];
  }
  return h;
}

// Gradient and Jacobian (values and structure) against the checker's differences of the values;
// the finite-difference Hessian against differences of the Lagrangian's gradient.
void CheckDerivatives(NlpTranscription* nlp, const Eigen::VectorXd& z, std::mt19937* rng) {
  const int n = nlp->n(), m = nlp->m();
  Eigen::VectorXd grad(n);
  ASSERT_TRUE(nlp->Gradient(z.data(), grad.data()));
  const Eigen::MatrixXd jac = DenseJacobian(nlp, z);
  const auto objective = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd f(1);
    EXPECT_TRUE(nlp->Objective(v.data(), f.data()));
    return f;
  };
  const auto constraints = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd g(m);
    EXPECT_TRUE(nlp->Constraints(v.data(), g.data()));
    return g;
  };
  using testing_util::EntryTolerance;
  EXPECT_TRUE(testing_util::MatchesDifferences(grad.transpose(), objective, z, EntryTolerance(1e-5),
                                               false, "grad"));
  // Entries outside the structure are 0 in `jac`: this also checks the sparsity.
  EXPECT_TRUE(
      testing_util::MatchesDifferences(jac, constraints, z, EntryTolerance(1e-5), false, "jac"));
  if (nlp->hessian_mode() != HessianMode::kFiniteDifference) return;
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::VectorXd lambda(m);
  for (int i = 0; i < m; ++i) lambda[i] = nd(*rng);
  const double sigma = 0.7;
  const Eigen::MatrixXd hess = DenseHessian(nlp, z, sigma, lambda);
  // The Lagrangian's gradient σ∇f + Jᵀλ from the (checked) first derivatives.
  const auto lagrangian_gradient = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd g(n);
    EXPECT_TRUE(nlp->Gradient(v.data(), g.data()));
    return Eigen::VectorXd(sigma * g + DenseJacobian(nlp, v).transpose() * lambda);
  };
  NumDiffOptions hessian_options = EntryTolerance(2e-4);
  hessian_options.step = 1e-5;
  EXPECT_TRUE(testing_util::MatchesDifferences(hess, lagrangian_gradient, z, hessian_options, false,
                                               "hess"));
}

Eigen::VectorXd RandomControls(const StagewiseProblem& p, std::mt19937* rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::VectorXd lo = p.StackedLowerBounds(), hi = p.StackedUpperBounds();
  Eigen::VectorXd u(p.nu_total());
  for (int i = 0; i < u.size(); ++i) u[i] = lo[i] + uni(*rng) * (hi[i] - lo[i]);
  return u;
}

class TranscriptionDerivatives : public ::testing::TestWithParam<ExampleProblem> {};

TEST_P(TranscriptionDerivatives, MultipleShootingMatchesFiniteDifferences) {
  const StagewiseProblem& p = *GetParam().problem;
  std::mt19937 rng(42);
  ProblemData data = CreateProblemData(p);
  Rollout(p, RandomControls(p, &rng), &data);
  MultipleShootingNlp nlp(p, data.xs, HessianMode::kFiniteDifference, 1e-5);
  // Random controls and knots off the reference: defects are not zero.
  std::normal_distribution<double> nd(0.0, 0.2);
  Eigen::VectorXd z = nlp.Pack(RandomControls(p, &rng), data.xs);
  for (int k = 1; k <= p.num_stages(); ++k) {
    for (int i = 0; i < p.state_space(k).ndx(); ++i) z[nlp.knot_offset(k) + i] = nd(rng);
  }
  CheckDerivatives(&nlp, z, &rng);
}

TEST_P(TranscriptionDerivatives, SingleShootingMatchesFiniteDifferences) {
  const StagewiseProblem& p = *GetParam().problem;
  std::mt19937 rng(7);
  SingleShootingNlp nlp(p, HessianMode::kFiniteDifference, 1e-5);
  const Eigen::VectorXd z = RandomControls(p, &rng);
  CheckDerivatives(&nlp, z, &rng);
}

// The finite-difference Hessian is the stage-wise assembly of central differences of the
// stages' Lagrangian gradients with a lean evaluation. It must equal, to rounding, the plain
// central differences (same steps) of the NLP's full Lagrangian gradient σ∇f + Jᵀλ built from
// Gradient() and JacobianValues(), symmetrised; entries outside the structure are 0 in both.
void ExpectFdHessianEqualsFullDifferences(const StagewiseProblem& p) {
  std::mt19937 rng(5);
  ProblemData data = CreateProblemData(p);
  Rollout(p, RandomControls(p, &rng), &data);
  const double fd_step = 1e-5;
  MultipleShootingNlp nlp(p, data.xs, HessianMode::kFiniteDifference, fd_step);
  std::normal_distribution<double> nd(0.0, 0.2);
  Eigen::VectorXd z = nlp.Pack(RandomControls(p, &rng), data.xs);
  for (int k = 1; k <= p.num_stages(); ++k) {
    for (int i = 0; i < p.state_space(k).ndx(); ++i) z[nlp.knot_offset(k) + i] += nd(rng);
  }
  Eigen::VectorXd lambda(nlp.m());
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = 3.0 * nd(rng);
  const double sigma = 0.7;
  const Eigen::MatrixXd hess = DenseHessian(&nlp, z, sigma, lambda);
  const auto lagrangian_gradient = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd g(nlp.n());
    EXPECT_TRUE(nlp.Gradient(v.data(), g.data()));
    return Eigen::VectorXd(sigma * g + DenseJacobian(&nlp, v).transpose() * lambda);
  };
  Eigen::MatrixXd diff(nlp.n(), nlp.n());
  Eigen::VectorXd zp = z;
  for (int j = 0; j < nlp.n(); ++j) {
    const double step = fd_step * std::max(1.0, std::abs(z[j]));
    zp[j] = z[j] + step;
    const Eigen::VectorXd g_plus = lagrangian_gradient(zp);
    zp[j] = z[j] - step;
    const Eigen::VectorXd g_minus = lagrangian_gradient(zp);
    zp[j] = z[j];
    diff.col(j) = (g_plus - g_minus) / (2.0 * step);
  }
  const Eigen::MatrixXd reference = 0.5 * (diff + diff.transpose());
  const double scale = reference.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  const double error = (hess - reference).cwiseAbs().maxCoeff();
  // Rounding of the differences only: observed ≤ 3e-12 on every example.
  EXPECT_LE(error, 1e-9 * scale) << "max |H| " << scale;
}

TEST_P(TranscriptionDerivatives, MultipleShootingFdHessianEqualsFullLagrangianDifferences) {
  ExpectFdHessianEqualsFullDifferences(*GetParam().problem);
}

// At the rollout of u, the knots are consistent: zero defects, and cost / constraints equal
// the problem's own evaluation. Pack/Knots and the multiplier layout round-trip.
TEST_P(TranscriptionDerivatives, MultipleShootingIsConsistentWithTheProblem) {
  const StagewiseProblem& p = *GetParam().problem;
  std::mt19937 rng(3);
  ProblemData ref = CreateProblemData(p);
  Rollout(p, RandomControls(p, &rng), &ref);
  MultipleShootingNlp nlp(p, ref.xs, HessianMode::kGaussNewton, 1e-5);
  const Eigen::VectorXd us = RandomControls(p, &rng);
  ProblemData data = CreateProblemData(p);
  const double cost = Evaluate(p, us, &data, false);
  const Eigen::VectorXd z = nlp.Pack(us, data.xs);
  double f = 0.0;
  Eigen::VectorXd g(nlp.m());
  ASSERT_TRUE(nlp.Objective(z.data(), &f));
  ASSERT_TRUE(nlp.Constraints(z.data(), g.data()));
  EXPECT_NEAR(f, cost, 1e-10 * (1.0 + cost));
  Eigen::VectorXd cons, dyn;
  nlp.SplitMultipliers(g, &cons, &dyn);
  ASSERT_EQ(cons.size(), p.nc_total());
  EXPECT_GT(dyn.size(), 0);
  EXPECT_LE(dyn.lpNorm<Eigen::Infinity>(), 1e-10);
  if (p.nc_total() > 0) {
    EXPECT_LE((cons - data.constraints).lpNorm<Eigen::Infinity>(), 1e-10);
  }
  Eigen::VectorXd joined;
  ASSERT_TRUE(nlp.JoinMultipliers(cons, dyn, &joined));
  EXPECT_EQ(joined, g);
  Eigen::VectorXd us_back;
  nlp.Controls(z.data(), &us_back);
  EXPECT_EQ(us_back, us);
  std::vector<Eigen::VectorXd> xs;
  nlp.Knots(z.data(), &xs);
  for (int k = 0; k <= p.num_stages(); ++k) {
    Eigen::VectorXd d(p.state_space(k).ndx());
    p.state_space(k).Difference(data.xs[k], xs[k], d);
    EXPECT_LE(d.norm(), 1e-10) << "knot " << k;
  }
}

// Where residuals and propagation are linear (the double integrator), Gauss-Newton is the
// exact Hessian: both modes must agree there, and the GN structure must hold it.
TEST(TranscriptionHessian, GaussNewtonIsExactForLinearQuadraticProblems) {
  const ExampleProblem ex = examples::GenericExampleProblem("double_integrator");
  const StagewiseProblem& p = *ex.problem;
  std::mt19937 rng(11);
  ProblemData data = CreateProblemData(p);
  Rollout(p, RandomControls(p, &rng), &data);
  for (int ss = 0; ss < 2; ++ss) {
    std::unique_ptr<NlpTranscription> gn, fd;
    Eigen::VectorXd z;
    if (ss) {
      gn = std::make_unique<SingleShootingNlp>(p, HessianMode::kGaussNewton, 1e-5);
      fd = std::make_unique<SingleShootingNlp>(p, HessianMode::kFiniteDifference, 1e-5);
      z = RandomControls(p, &rng);
    } else {
      auto ms = std::make_unique<MultipleShootingNlp>(p, data.xs, HessianMode::kGaussNewton, 1e-5);
      z = ms->Pack(RandomControls(p, &rng), data.xs);
      gn = std::move(ms);
      fd = std::make_unique<MultipleShootingNlp>(p, data.xs, HessianMode::kFiniteDifference, 1e-5);
    }
    std::normal_distribution<double> nd(0.0, 1.0);
    Eigen::VectorXd lambda(gn->m());
    for (int i = 0; i < lambda.size(); ++i) lambda[i] = nd(rng);
    const Eigen::MatrixXd h_gn = DenseHessian(gn.get(), z, 1.3, lambda);
    const Eigen::MatrixXd h_fd = DenseHessian(fd.get(), z, 1.3, lambda);
    EXPECT_LE((h_gn - h_fd).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + h_fd.cwiseAbs().maxCoeff()))
        << (ss ? "single" : "multiple") << " shooting";
    EXPECT_GT(h_gn.cwiseAbs().maxCoeff(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(AllProblems, TranscriptionDerivatives,
                         ::testing::ValuesIn(examples::GenericExampleProblems()),
                         [](const ::testing::TestParamInfo<ExampleProblem>& info) {
                           return Name(info.param.name);
                         });

#ifdef SC_WITH_CHAIN_EXAMPLES
// The spatial-chain problems (kinematic residuals, collision constraints) on the default robot.
class ChainTranscriptionHessian : public ::testing::TestWithParam<ExampleProblem> {};

TEST_P(ChainTranscriptionHessian, FdHessianEqualsFullLagrangianDifferences) {
  ExpectFdHessianEqualsFullDifferences(*GetParam().problem);
}

INSTANTIATE_TEST_SUITE_P(DefaultRobot, ChainTranscriptionHessian,
                         ::testing::ValuesIn(examples::DefaultRobotExampleProblems()),
                         [](const ::testing::TestParamInfo<ExampleProblem>& info) {
                           return Name(info.param.name);
                         });
#endif

}  // namespace
}  // namespace spatialchain
