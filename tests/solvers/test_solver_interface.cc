// The backend-independent solver interface: ids, factory, input validation, options, results.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "common/example_problems.h"
#include "common/solver_printers.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

using examples::ExampleProblem;
using examples::GenericExampleProblem;

TEST(SolverIds, AreTheFiveBackendsInAStableOrder) {
  EXPECT_EQ(SolverIds(),
            (std::vector<std::string>{"alddp", "ipopt", "ipopt-ss", "ceres", "nlopt"}));
}

TEST(MakeSolver, BuildsEveryKnownIdAndRejectsUnknownOnes) {
  for (const auto& id : SolverIds()) {
    const auto s = MakeSolver(id);
    ASSERT_TRUE(s) << id;
    EXPECT_EQ(s->id(), id);
  }
  try {
    MakeSolver("gurobi");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("gurobi"), std::string::npos) << m;
    for (const auto& id : SolverIds()) EXPECT_NE(m.find(id), std::string::npos) << m;
  }
  EXPECT_THROW(MakeSolver(""), std::invalid_argument);
  EXPECT_THROW(MakeSolver("ALDDP"), std::invalid_argument);  // ids are case-sensitive
}

TEST(MakeSolver, AlddpIsAlwaysAvailable) {
  const auto s = MakeSolver("alddp");
  EXPECT_TRUE(s->available());
  std::string why;
  EXPECT_TRUE(s->Supports(*GenericExampleProblem("mixed_spaces").problem, &why)) << why;
}

TEST(MakeSolver, UnavailableBackendsSayWhy) {
  const ExampleProblem ex = GenericExampleProblem("chain9_reach");
  for (const auto& id : SolverIds()) {
    const auto s = MakeSolver(id);
    if (s->available()) continue;  // this build has it: nothing to decline
    std::string why;
    EXPECT_FALSE(s->Supports(*ex.problem, &why)) << id;
    EXPECT_NE(why.find(id), std::string::npos) << why;
    const SolveResult r = s->Solve(*ex.problem, ex.initial_guess, SolverOptions());
    EXPECT_EQ(r.status, SolveStatus::kUnavailable) << id;
    EXPECT_FALSE(r.message.empty());
  }
}

// ----------------------------------------------------------------------------- Solve() checks
TEST(Solve, RejectsAnInitialGuessOfTheWrongSize) {
  const ExampleProblem ex = GenericExampleProblem("chain9_reach");
  const SolveResult r = MakeSolver("alddp")->Solve(*ex.problem, Eigen::VectorXd::Zero(4), {});
  EXPECT_EQ(r.status, SolveStatus::kInvalidInput);
  EXPECT_NE(r.message.find("4 controls, expected 9"), std::string::npos) << r.message;
  EXPECT_EQ(r.solver_id, "alddp");
}

TEST(Solve, RejectsANonFiniteInitialGuess) {
  const ExampleProblem ex = GenericExampleProblem("chain9_reach");
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Eigen::VectorXd guess = ex.initial_guess;
    guess[3] = bad;
    const SolveResult r = MakeSolver("alddp")->Solve(*ex.problem, guess, {});
    EXPECT_EQ(r.status, SolveStatus::kInvalidInput);
    EXPECT_NE(r.message.find("NaN or infinity"), std::string::npos) << r.message;
  }
}

TEST(Solve, RejectsInvalidOptions) {
  const ExampleProblem ex = GenericExampleProblem("chain9_reach");
  SolverOptions o;
  o.stationarity_tolerance = -1.0;
  const SolveResult r = MakeSolver("alddp")->Solve(*ex.problem, ex.initial_guess, o);
  EXPECT_EQ(r.status, SolveStatus::kInvalidInput);
  EXPECT_NE(r.message.find("options: stationarity_tolerance"), std::string::npos) << r.message;
}

TEST(Solve, ClipsAGuessOutsideTheBounds) {
  const ExampleProblem ex = GenericExampleProblem("chain9_bounds");
  SolverOptions o;
  o.max_iterations = 1;
  const Eigen::VectorXd far = Eigen::VectorXd::Constant(9, 50.0);
  const SolveResult r = MakeSolver("alddp")->Solve(*ex.problem, far, o);
  ASSERT_NE(r.status, SolveStatus::kInvalidInput) << r.message;
  EXPECT_TRUE((r.us.array() <= ex.problem->StackedUpperBounds().array()).all());
  EXPECT_TRUE((r.us.array() >= ex.problem->StackedLowerBounds().array()).all());
  EXPECT_EQ(r.max_violation, 0.0);
}

// The result's cost, knots and violation come from the problem itself, not from the backend.
TEST(Solve, ReEvaluatesTheReturnedControls) {
  const ExampleProblem ex = GenericExampleProblem("chain9_halfspaces");
  const SolveResult r = MakeSolver("alddp")->Solve(*ex.problem, ex.initial_guess, {});
  ASSERT_TRUE(r.solved()) << r.BriefReport();
  ProblemData d = CreateProblemData(*ex.problem);
  EXPECT_DOUBLE_EQ(r.cost, Evaluate(*ex.problem, r.us, &d, false));
  ASSERT_EQ(r.xs.size(), 10u);
  for (int k = 0; k <= 9; ++k) EXPECT_EQ(r.xs[k], d.xs[k]) << k;
  EXPECT_DOUBLE_EQ(r.max_violation, MaxConstraintViolation(d));
  EXPECT_GT(r.solve_time_s, 0.0);
  EXPECT_EQ(r.warm_start.us, r.us);
  EXPECT_NE(r.BriefReport().find("alddp: solved"), std::string::npos);
  EXPECT_NE(r.FullReport().find("outer_iterations"), std::string::npos);
}

TEST(Solve, IgnoresAWarmStartThatDoesNotFit) {
  const ExampleProblem ex = GenericExampleProblem("chain9_halfspaces");
  const auto s = MakeSolver("alddp");
  const SolveResult cold = s->Solve(*ex.problem, ex.initial_guess, {});
  WarmStart bad;
  bad.us = Eigen::VectorXd::Constant(3, 0.1);  // wrong size
  bad.constraint_multipliers = Eigen::VectorXd::Constant(2, 5.0);
  const SolveResult r = s->Solve(*ex.problem, ex.initial_guess, {}, &bad);
  EXPECT_EQ(r.status, cold.status);
  EXPECT_EQ(r.iterations, cold.iterations);
  EXPECT_EQ(r.us, cold.us);
}

// ----------------------------------------------------------------------------- options
TEST(SolverOptions, DefaultsAreValid) {
  std::string why = "untouched";
  EXPECT_TRUE(SolverOptions().IsValid(&why));
  EXPECT_TRUE(SolverOptions().IsValid(nullptr));
}

TEST(SolverOptions, EveryFieldIsChecked) {
  struct Case {
    void (*mutate)(SolverOptions*);
    const char* field;
  };
  const Case cases[] = {
      {[](SolverOptions* o) { o->constraint_tolerance = 0.0; }, "constraint_tolerance"},
      {[](SolverOptions* o) { o->constraint_tolerance = std::nan(""); }, "constraint_tolerance"},
      {[](SolverOptions* o) { o->stationarity_tolerance = 0.0; }, "stationarity_tolerance"},
      {[](SolverOptions* o) { o->cost_change_tolerance = -1e-3; }, "cost_change_tolerance"},
      {[](SolverOptions* o) { o->max_iterations = 0; }, "max_iterations"},
      {[](SolverOptions* o) { o->time_limit_s = -1.0; }, "time_limit_s"},
      {[](SolverOptions* o) { o->verbosity = 3; }, "verbosity"},
      {[](SolverOptions* o) { o->backend["nodot"] = "1"; }, "nodot"},
  };
  for (const Case& c : cases) {
    SolverOptions o;
    c.mutate(&o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << c.field;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
    EXPECT_FALSE(o.IsValid(nullptr));
  }
  SolverOptions ok;
  ok.cost_change_tolerance = 0.0;  // 0 is allowed: no cost-change test
  ok.time_limit_s = 0.0;           // 0 = no limit
  EXPECT_TRUE(ok.IsValid(nullptr));
}

TEST(SolverOptions, BackendOptionParsing) {
  SolverOptions o;
  o.backend["ipopt.hessian"] = "finite-difference";
  o.backend["alddp.mu_init"] = "1e-4";
  o.backend["alddp.bad"] = "1.5x";
  o.backend["alddp.word"] = "abc";
  EXPECT_EQ(o.BackendOption("ipopt", "hessian", std::string("gn")), "finite-difference");
  EXPECT_EQ(o.BackendOption("ipopt", "missing", std::string("gn")), "gn");
  EXPECT_EQ(o.BackendOption("alddp", "mu_init", 1.0), 1e-4);
  EXPECT_EQ(o.BackendOption("alddp", "missing", 2.5), 2.5);
  EXPECT_EQ(o.BackendOption("ceres", "mu_init", 7.0), 7.0);  // another backend's namespace
  for (const char* name : {"bad", "word"}) {
    try {
      o.BackendOption("alddp", name, 0.0);
      FAIL() << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("alddp.") + name), std::string::npos)
          << e.what();
    }
  }
}

TEST(SolveStatus, NamesAreDistinct) {
  std::set<std::string> names;
  for (SolveStatus s :
       {SolveStatus::kSolved, SolveStatus::kIterationLimit, SolveStatus::kTimeLimit,
        SolveStatus::kInfeasible, SolveStatus::kNumericalFailure, SolveStatus::kUnsupported,
        SolveStatus::kInvalidInput, SolveStatus::kUnavailable}) {
    EXPECT_TRUE(names.insert(ToString(s)).second) << ToString(s);
  }
  EXPECT_STREQ(ToString(SolveStatus::kSolved), "solved");
}

}  // namespace
}  // namespace spatialchain
