// The alddp backend: convergence and KKT conditions on every generic example, iterates inside
// the control box, warm starts, failure statuses, options, and an allocation-free iteration loop.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include "alddp_test_hooks.h"  // solvers/src (private test hooks)
#include "common/example_problems.h"
#include "common/solver_printers.h"
#include "spatialchain/solvers/solver.h"

// ---------------------------------------------------------------------------------------------
#include "common/allocation_counter.h"

namespace spatialchain {
namespace {

using examples::ExampleProblem;
using examples::GenericExampleProblem;
using examples::GenericExampleProblems;

std::unique_ptr<Solver> Alddp() { return MakeSolver("alddp"); }

SolveResult SolveExample(const ExampleProblem& ex, const SolverOptions& o = SolverOptions(),
                         const WarmStart* warm = nullptr) {
  return Alddp()->Solve(*ex.problem, ex.initial_guess, o, warm);
}

// ----------------------------------------------------------------------------- convergence
class AlddpExamples : public ::testing::TestWithParam<ExampleProblem> {};

// KKT conditions checked independently of the backend, with the problem's own condensed
// derivatives: ∇J + Jcᵀλ + ν = 0, λ ≥ 0, λ_i c_i ≈ 0, c ≤ tol, bounds and the signs of ν.
TEST_P(AlddpExamples, ReachesAKktPoint) {
  const ExampleProblem& ex = GetParam();
  const StagewiseProblem& p = *ex.problem;
  SolverOptions o;
  o.cost_change_tolerance = 0.0;  // stop on stationarity only: the KKT check below is strict
  const SolveResult r = SolveExample(ex, o);
  if (!ex.expect_feasible) {
    EXPECT_EQ(r.status, SolveStatus::kInfeasible) << r.BriefReport();
    EXPECT_FALSE(r.message.empty());
    EXPECT_GT(r.max_violation, 1.0);
    return;
  }
  ASSERT_EQ(r.status, SolveStatus::kSolved) << r.BriefReport();
  EXPECT_LE(r.max_violation, o.constraint_tolerance);
  EXPECT_LE(r.stationarity, o.stationarity_tolerance);
  EXPECT_GE(r.iterations, 1);
  EXPECT_GE(r.details.at("outer_iterations"), 1.0);

  ProblemData d = CreateProblemData(p);
  Evaluate(p, r.us, &d, true, true);
  const Eigen::VectorXd lo = p.StackedLowerBounds(), hi = p.StackedUpperBounds();
  ASSERT_EQ(r.warm_start.constraint_multipliers.size(), p.nc_total());
  const Eigen::VectorXd& lambda = r.warm_start.constraint_multipliers;
  Eigen::VectorXd grad = d.gradient;
  if (p.nc_total() > 0) grad += d.constraint_jacobian.transpose() * lambda;
  for (int i = 0; i < p.nc_total(); ++i) {
    EXPECT_GE(lambda[i], 0.0) << "row " << i;
    EXPECT_LE(d.constraints[i], o.constraint_tolerance) << "row " << i;
    EXPECT_LE(lambda[i] * std::abs(d.constraints[i]), 1e-6 * (1.0 + lambda[i])) << "row " << i;
  }
  for (int j = 0; j < p.nu_total(); ++j) {
    ASSERT_GE(r.us[j], lo[j]);
    ASSERT_LE(r.us[j], hi[j]);
    // Free controls: zero Lagrangian gradient; a control at its lower bound may only be pushed
    // down (g ≥ 0), at its upper bound only up (g ≤ 0).
    const double g = grad[j];
    const double tol = 1e-5 * (1.0 + lambda.cwiseAbs().sum());
    if (r.us[j] <= lo[j]) {
      EXPECT_GE(g, -tol) << "control " << j << " at its lower bound";
    } else if (r.us[j] >= hi[j]) {
      EXPECT_LE(g, tol) << "control " << j << " at its upper bound";
    } else {
      EXPECT_NEAR(g, 0.0, tol) << "control " << j;
    }
  }
}

// Every accepted iterate (inner loop and polish) stays inside the control box.
std::vector<Eigen::VectorXd>* g_iterates = nullptr;
void RecordIterate(const Eigen::VectorXd& us) {
  if (g_iterates) g_iterates->push_back(us);
}

TEST_P(AlddpExamples, EveryIterateStaysInTheBox) {
  const ExampleProblem& ex = GetParam();
  const StagewiseProblem& p = *ex.problem;
  std::vector<Eigen::VectorXd> iterates;
  g_iterates = &iterates;
  internal::alddp_test_hooks.iterate = &RecordIterate;
  const SolveResult r = SolveExample(ex);
  internal::alddp_test_hooks.iterate = nullptr;
  g_iterates = nullptr;
  ASSERT_FALSE(iterates.empty());
  EXPECT_LE(static_cast<int>(iterates.size()), r.iterations);
  const Eigen::VectorXd lo = p.StackedLowerBounds(), hi = p.StackedUpperBounds();
  for (std::size_t i = 0; i < iterates.size(); ++i) {
    EXPECT_TRUE((iterates[i].array() >= lo.array()).all()) << "iterate " << i;
    EXPECT_TRUE((iterates[i].array() <= hi.array()).all()) << "iterate " << i;
  }
}

TEST_P(AlddpExamples, WarmStartFromTheSolutionConvergesAtOnce) {
  const ExampleProblem& ex = GetParam();
  if (!ex.expect_feasible) return;  // nothing to warm start from
  const SolveResult first = SolveExample(ex);
  ASSERT_TRUE(first.solved()) << first.BriefReport();
  const SolveResult second = SolveExample(ex, SolverOptions(), &first.warm_start);
  ASSERT_TRUE(second.solved()) << second.BriefReport();
  EXPECT_LE(second.iterations, 2) << second.BriefReport();
  EXPECT_NEAR(second.cost, first.cost, 1e-7 * (1.0 + std::abs(first.cost)));
  EXPECT_LT((second.us - first.us).lpNorm<Eigen::Infinity>(), 1e-5);
  // The same warm start switched off in the options: a cold solve again.
  SolverOptions off;
  off.warm_start = false;
  const SolveResult cold = SolveExample(ex, off, &first.warm_start);
  EXPECT_EQ(cold.iterations, first.iterations);
}

// The iteration loop does not allocate: counted between the loop hooks for a whole solve (every
// inner, outer and polish iteration), after a first solve has cached the workspace.
void LoopHook(bool entering) { g_counting.store(entering); }

TEST_P(AlddpExamples, IterationLoopDoesNotAllocate) {
  const ExampleProblem& ex = GetParam();
  const auto solver = Alddp();
  const SolverOptions o;
  solver->Solve(*ex.problem, ex.initial_guess, o);  // workspace now cached
  g_allocations = 0;
  internal::alddp_test_hooks.loop = &LoopHook;
  const SolveResult r = solver->Solve(*ex.problem, ex.initial_guess, o);
  internal::alddp_test_hooks.loop = nullptr;
  g_counting = false;
  EXPECT_GE(r.iterations, 1);
  EXPECT_EQ(g_allocations.load(), 0) << r.BriefReport();
}

INSTANTIATE_TEST_SUITE_P(Generic, AlddpExamples, ::testing::ValuesIn(GenericExampleProblems()),
                         [](const auto& info) { return info.param.name; });

// The counter itself sees Eigen's and the standard library's allocations (otherwise the test
// above would pass vacuously).
TEST(AllocationCounter, SeesEigenAndOperatorNew) {
  g_allocations = 0;
  g_counting = true;
  Eigen::VectorXd v(1000);
  v.setZero();
  auto* i = new int(3);
  g_counting = false;
  delete i;
  EXPECT_GE(g_allocations.load(), 2);
  EXPECT_EQ(v.sum(), 0.0);
}

// Two problem objects with equal content but distinct models (a workspace-cache miss) and a
// repeated solve (a hit) give bit-identical results: no state leaks from one solve to the next.
TEST(Alddp, FreshProblemsSolveAlike) {
  const SolveResult a = SolveExample(GenericExampleProblem("chain9_halfspaces"));
  const SolveResult b = SolveExample(GenericExampleProblem("chain9_halfspaces"));
  ASSERT_TRUE(a.solved());
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ((a.us - b.us).lpNorm<Eigen::Infinity>(), 0.0);
  const ExampleProblem ex = GenericExampleProblem("mixed_spaces");
  const auto solver = Alddp();
  const SolveResult c = solver->Solve(*ex.problem, ex.initial_guess, SolverOptions());
  const SolveResult d = solver->Solve(*ex.problem, ex.initial_guess, SolverOptions());
  EXPECT_EQ(c.iterations, d.iterations);
  EXPECT_EQ((c.us - d.us).lpNorm<Eigen::Infinity>(), 0.0);
}

// Unbounded controls (±infinity) and the same problem with its boxes: both solve, the box-free
// one to a cost no higher.
TEST(Alddp, InfiniteBoundsAreNoBounds) {
  for (const char* name : {"chain9_bounds", "chain9_halfspaces", "double_integrator"}) {
    const ExampleProblem ex = GenericExampleProblem(name);
    std::vector<StageModel> stages = ex.problem->stages();
    for (StageModel& s : stages) {
      s.u_lower.setConstant(-std::numeric_limits<double>::infinity());
      s.u_upper.setConstant(std::numeric_limits<double>::infinity());
    }
    const StagewiseProblem free(ex.problem->x0(), stages, ex.problem->terminal());
    SolverOptions o;
    o.cost_change_tolerance = 0.0;
    const SolveResult r = Alddp()->Solve(free, ex.initial_guess, o);
    const SolveResult boxed = SolveExample(ex, o);
    ASSERT_TRUE(r.solved()) << name << ": " << r.BriefReport();
    ASSERT_TRUE(boxed.solved()) << name;
    EXPECT_LE(r.cost, boxed.cost * (1.0 + 1e-9)) << name;
    EXPECT_LE(r.stationarity, o.stationarity_tolerance) << name;
  }
}

// ----------------------------------------------------------------------------- statuses
TEST(Alddp, IterationLimitIsReported) {
  SolverOptions o;
  o.max_iterations = 2;
  const SolveResult r = SolveExample(GenericExampleProblem("chain9_halfspaces"), o);
  EXPECT_EQ(r.status, SolveStatus::kIterationLimit) << r.BriefReport();
  EXPECT_EQ(r.iterations, 2);
  EXPECT_NE(r.message.find("iteration limit"), std::string::npos) << r.message;
  EXPECT_EQ(r.us.size(), 9);
}

// Cut short by the iteration limit, the answer is never worse than the best feasible point
// seen (the initial guess included), while the warm start holds the last iterate to resume from.
TEST(Alddp, IterationLimitReturnsTheBestFeasibleIterate) {
  int restored = 0, feasible_starts = 0;
  for (const ExampleProblem& ex : GenericExampleProblems()) {
    const StagewiseProblem& p = *ex.problem;
    if (p.nc_total() == 0) continue;
    ProblemData d = CreateProblemData(p);
    const double start_cost = Evaluate(p, ex.initial_guess, &d, false);
    const bool start_feasible = MaxConstraintViolation(d) <= SolverOptions().constraint_tolerance;
    feasible_starts += start_feasible ? 1 : 0;
    for (int limit = 1; limit <= 12; ++limit) {
      SolverOptions o;
      o.max_iterations = limit;
      std::vector<Eigen::VectorXd> iterates;
      g_iterates = &iterates;
      internal::alddp_test_hooks.iterate = &RecordIterate;
      const SolveResult r = SolveExample(ex, o);
      internal::alddp_test_hooks.iterate = nullptr;
      g_iterates = nullptr;
      if (r.status != SolveStatus::kIterationLimit) continue;
      // An iterate of the solve (a failed polish goes back to the AL iterate before it).
      double nearest = (r.warm_start.us - ex.initial_guess).lpNorm<Eigen::Infinity>();
      for (const Eigen::VectorXd& it : iterates) {
        nearest = std::min(nearest, (r.warm_start.us - it).lpNorm<Eigen::Infinity>());
      }
      EXPECT_LT(nearest, 1e-12) << ex.name << " limit " << limit << ": the warm start is no iterate";
      const bool was_restored = r.details.at("best_feasible_iterate") == 1.0;
      if (was_restored) {
        ++restored;
        EXPECT_LE(r.max_violation, o.constraint_tolerance) << ex.name << " limit " << limit;
        EXPECT_NE(r.message.find("best feasible"), std::string::npos) << r.message;
      }
      if (start_feasible) {
        EXPECT_LE(r.max_violation, o.constraint_tolerance) << ex.name << " limit " << limit;
        EXPECT_LE(r.cost, start_cost + 1e-12 * (1.0 + std::abs(start_cost)))
            << ex.name << " limit " << limit;
      }
    }
  }
  EXPECT_GT(feasible_starts, 0) << "no example starts feasible: the test checks nothing";
  EXPECT_GT(restored, 0) << "no limited solve needed the best feasible iterate";
}

TEST(Alddp, MaxOuterIsReported) {
  SolverOptions o;
  o.backend["alddp.max_outer"] = "1";
  o.backend["alddp.polish"] = "0";
  const SolveResult r = SolveExample(GenericExampleProblem("chain9_halfspaces"), o);
  EXPECT_EQ(r.status, SolveStatus::kIterationLimit) << r.BriefReport();
  EXPECT_NE(r.message.find("max_outer"), std::string::npos) << r.message;
}

TEST(Alddp, WithoutPolishTheAlLoopAloneConverges) {
  SolverOptions o;
  o.backend["alddp.polish"] = "0";
  for (const char* name : {"chain9_halfspaces", "double_integrator", "mixed_spaces"}) {
    const ExampleProblem ex = GenericExampleProblem(name);
    const SolveResult r = SolveExample(ex, o);
    const SolveResult polished = SolveExample(ex);
    ASSERT_TRUE(r.solved()) << name << ": " << r.BriefReport();
    EXPECT_EQ(r.details.at("polish_iterations"), 0.0);
    EXPECT_GT(r.details.at("outer_iterations"), 1.0) << name;
    EXPECT_NEAR(r.cost, polished.cost, 1e-5 * polished.cost) << name;
  }
}

TEST(Alddp, TimeLimitIsReported) {
  SolverOptions o;
  o.time_limit_s = 1e-12;
  const SolveResult r = SolveExample(GenericExampleProblem("double_integrator"), o);
  EXPECT_EQ(r.status, SolveStatus::kTimeLimit) << r.BriefReport();
}

TEST(Alddp, InfeasibleProblemIsReportedAsSuch) {
  const SolveResult r = SolveExample(GenericExampleProblem("double_integrator_infeasible"));
  EXPECT_EQ(r.status, SolveStatus::kInfeasible);
  EXPECT_NE(r.message.find("penalty_max"), std::string::npos) << r.message;
  EXPECT_TRUE(r.us.allFinite());
}

// A propagation that returns NaN (always, or only in its Jacobians) and a NaN constraint.
class NanDynamics final : public DynamicsModel {
 public:
  NanDynamics(bool nan_value, bool nan_jacobian)
      : DynamicsModel(std::make_shared<EuclideanSpace>(1), std::make_shared<EuclideanSpace>(1), 1),
        nan_value_(nan_value),
        nan_jacobian_(nan_jacobian) {}
  void Calc(DynamicsData* d, const ConstVectorRef& x, const ConstVectorRef& u) const override {
    d->xnext[0] = nan_value_ ? std::numeric_limits<double>::quiet_NaN() : x[0] + u[0];
  }
  void CalcDiff(DynamicsData* d, const ConstVectorRef&, const ConstVectorRef&) const override {
    d->Fx(0, 0) = 1.0;
    d->Fu(0, 0) = nan_jacobian_ ? std::numeric_limits<double>::quiet_NaN() : 1.0;
  }

 private:
  bool nan_value_, nan_jacobian_;
};

class NanConstraint final : public ConstraintModel {
 public:
  NanConstraint() : ConstraintModel(std::make_shared<EuclideanSpace>(1), 1, 0) {}
  std::string name() const override { return "nan"; }
  void Calc(ConstraintData* d, const ConstVectorRef&, const ConstVectorRef&) const override {
    d->c[0] = std::numeric_limits<double>::quiet_NaN();
  }
  void CalcDiff(ConstraintData* d, const ConstVectorRef&, const ConstVectorRef&) const override {
    d->Cx(0, 0) = 1.0;
  }
};

StagewiseProblem ScalarProblem(std::shared_ptr<const DynamicsModel> f, bool nan_constraint) {
  const auto space = f->state_ptr();
  StageModel s;
  s.dynamics = std::move(f);
  s.costs.push_back({"u", std::make_shared<ControlResidual>(space, Eigen::VectorXd::Zero(1)),
                     Eigen::VectorXd::Ones(1)});
  s.u_lower = Eigen::VectorXd::Constant(1, -1.0);
  s.u_upper = Eigen::VectorXd::Constant(1, 1.0);
  TerminalModel t;
  t.costs.push_back({"x", std::make_shared<StateResidual>(space, Eigen::VectorXd::Ones(1), 0),
                     Eigen::VectorXd::Ones(1)});
  if (nan_constraint) t.constraints.push_back(std::make_shared<NanConstraint>());
  return StagewiseProblem(Eigen::VectorXd::Zero(1), {s, s}, t);
}

TEST(Alddp, NanInTheProblemIsANumericalFailure) {
  struct Case {
    bool value, jacobian, constraint;
    const char* expect;
  };
  for (const Case& c :
       {Case{true, false, false, "initial rollout"}, Case{false, true, false, "non-finite"},
        Case{false, false, true, "initial rollout"}}) {
    const StagewiseProblem p =
        ScalarProblem(std::make_shared<NanDynamics>(c.value, c.jacobian), c.constraint);
    const SolveResult r = Alddp()->Solve(p, Eigen::VectorXd::Constant(2, 0.5), SolverOptions());
    EXPECT_EQ(r.status, SolveStatus::kNumericalFailure) << r.BriefReport();
    EXPECT_NE(r.message.find(c.expect), std::string::npos) << r.message;
    EXPECT_EQ(r.us.size(), 2);
  }
  // The healthy twin of the same problem solves.
  const StagewiseProblem ok = ScalarProblem(std::make_shared<NanDynamics>(false, false), false);
  EXPECT_TRUE(Alddp()->Solve(ok, Eigen::VectorXd::Zero(2), SolverOptions()).solved());
}

// ----------------------------------------------------------------------------- options
TEST(Alddp, InvalidOptionsAreInvalidInput) {
  const ExampleProblem ex = GenericExampleProblem("chain9_reach");
  struct Case {
    const char* key;
    const char* value;
    const char* expect;
  };
  for (const Case& c : {Case{"alddp.nonsense", "1", "unknown option 'alddp.nonsense'"},
                        Case{"alddp.mu_max", "abc", "is not a number"},
                        Case{"alddp.penalty_scaling", "0.5", "expected a value > 1, got 0.5"},
                        Case{"alddp.max_outer", "2.5", "expected an integer >= 1, got 2.5"},
                        Case{"alddp.mu_init", "-1", "mu_init"},
                        Case{"alddp.line_search_factor", "1", "line_search_factor"},
                        Case{"alddp.polish", "2", "expected 0 or 1"}}) {
    SolverOptions o;
    o.backend[c.key] = c.value;
    const SolveResult r = SolveExample(ex, o);
    EXPECT_EQ(r.status, SolveStatus::kInvalidInput) << c.key;
    EXPECT_NE(r.message.find(c.expect), std::string::npos) << c.key << ": " << r.message;
  }
  // Unknown keys list the known ones.
  SolverOptions o;
  o.backend["alddp.nonsense"] = "1";
  EXPECT_NE(SolveExample(ex, o).message.find("alddp.penalty_init"), std::string::npos);
}

TEST(Alddp, KnownOptionsAreUsedAndOtherBackendsKeysIgnored) {
  const ExampleProblem ex = GenericExampleProblem("chain9_halfspaces");
  SolverOptions o;
  o.backend["ipopt.hessian"] = "exact";  // not ours
  o.backend["alddp.penalty_init"] = "1000";
  o.backend["alddp.mu_init"] = "1e-3";
  const SolveResult r = SolveExample(ex, o);
  ASSERT_TRUE(r.solved()) << r.BriefReport();
  const SolveResult d = SolveExample(ex);
  EXPECT_GE(r.details.at("penalty_max"), 1000.0);
  EXPECT_LT(d.details.at("penalty_max"), 1000.0);
  EXPECT_NEAR(r.cost, d.cost, 1e-6 * d.cost);
}

TEST(Alddp, ReportsDetails) {
  const SolveResult r = SolveExample(GenericExampleProblem("chain9_halfspaces"));
  for (const char* key : {"outer_iterations", "inner_iterations", "polish_iterations",
                          "penalty_max", "regularization"}) {
    EXPECT_TRUE(r.details.count(key)) << key;
  }
  EXPECT_EQ(r.details.at("inner_iterations"), r.iterations);
  EXPECT_GT(r.details.at("penalty_max"), 0.0);
  EXPECT_TRUE(r.warm_start.scalars.count("alddp.penalty"));
  EXPECT_EQ(r.warm_start.xs.size(), 10u);
  EXPECT_EQ(r.warm_start.bound_multipliers.size(), 9);
}

}  // namespace
}  // namespace spatialchain
