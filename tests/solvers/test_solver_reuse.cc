// One solver object reused across solves (its kept set-up) against a fresh object per solve,
// and the evaluation counts and callback time every backend reports.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "common/example_problems.h"
#include "common/solver_printers.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

using examples::ExampleProblem;

class Reuse : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (!MakeSolver(GetParam())->available()) GTEST_SKIP() << GetParam() << " not built";
  }
};

// A sequence of problems of different structures, with repeats (same structure, new models:
// GenericExampleProblem builds the models anew) so that every kept set-up is both reused and
// rebuilt.
std::vector<ExampleProblem> Sequence() {
  std::vector<ExampleProblem> seq;
  for (const char* name :
       {"chain9_halfspaces", "double_integrator", "chain9_halfspaces", "mixed_spaces",
        "chain9_bounds", "double_integrator", "mixed_spaces", "chain9_reach"}) {
    seq.push_back(examples::GenericExampleProblem(name));
  }
  return seq;
}

TEST_P(Reuse, ReusedObjectGivesTheSolutionOfAFreshOne) {
  const auto reused = MakeSolver(GetParam());
  SolverOptions o;
  int i = 0;
  for (const ExampleProblem& ex : Sequence()) {
    SCOPED_TRACE(ex.name + " (#" + std::to_string(i++) + ")");
    if (!reused->Supports(*ex.problem, nullptr)) continue;
    const SolveResult fresh = MakeSolver(GetParam())->Solve(*ex.problem, ex.initial_guess, o);
    const SolveResult again = reused->Solve(*ex.problem, ex.initial_guess, o);
    EXPECT_EQ(again.status, fresh.status) << again.FullReport() << fresh.FullReport();
    ASSERT_EQ(again.us.size(), fresh.us.size());
    // Same algorithm from the same point; Ipopt's re-optimisation may round differently.
    EXPECT_LE((again.us - fresh.us).lpNorm<Eigen::Infinity>(), 1e-6) << again.us.transpose() << "\n"
                                                                     << fresh.us.transpose();
    EXPECT_NEAR(again.cost, fresh.cost, 1e-8 * (1.0 + std::abs(fresh.cost)));
    EXPECT_EQ(again.iterations, fresh.iterations);
  }
}

TEST_P(Reuse, WarmStartedReuseStillSolves) {
  // The closed-loop pattern: one object, each solve warm-started from the previous result.
  const auto solver = MakeSolver(GetParam());
  const ExampleProblem first = examples::GenericExampleProblem("chain9_halfspaces");
  const SolveResult a = solver->Solve(*first.problem, first.initial_guess, SolverOptions());
  ASSERT_TRUE(a.solved()) << a.FullReport();
  const ExampleProblem next = examples::GenericExampleProblem("chain9_halfspaces");
  const SolveResult b =
      solver->Solve(*next.problem, next.initial_guess, SolverOptions(), &a.warm_start);
  ASSERT_TRUE(b.solved()) << b.FullReport();
  EXPECT_NEAR(b.cost, a.cost, 1e-6 * (1.0 + std::abs(a.cost)));
  EXPECT_LE(b.iterations, a.iterations);
}

TEST_P(Reuse, ProfileFieldsAreConsistent) {
  const auto solver = MakeSolver(GetParam());
  for (const ExampleProblem& ex : Sequence()) {
    SCOPED_TRACE(ex.name);
    if (!solver->Supports(*ex.problem, nullptr)) continue;
    SolverOptions o;
    const SolveResult plain = solver->Solve(*ex.problem, ex.initial_guess, o);
    EXPECT_EQ(plain.callback_time_s, -1.0);  // not measured unless asked
    EXPECT_GE(plain.function_evaluations, 1);
    o.profile = true;
    const SolveResult r = solver->Solve(*ex.problem, ex.initial_guess, o);
    EXPECT_GE(r.function_evaluations, 1);
    EXPECT_GE(r.derivative_evaluations, 1);
    EXPECT_GT(r.callback_time_s, 0.0);
    EXPECT_LE(r.callback_time_s, r.solve_time_s);
    // The counts do not depend on the timing.
    EXPECT_EQ(r.function_evaluations, plain.function_evaluations);
    EXPECT_EQ(r.derivative_evaluations, plain.derivative_evaluations);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, Reuse, ::testing::ValuesIn(SolverIds()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param;
                           for (char& c : n) c = c == '-' ? '_' : c;
                           return n;
                         });

double Detail(const SolveResult& r, const std::string& key) {
  const auto it = r.details.find(key);
  return it == r.details.end() ? -1.0 : it->second;
}

TEST(IpoptReuse, InitializesOnceAndReoptimisesWhileTheStructureStays) {
  for (const std::string id : {"ipopt", "ipopt-ss"}) {
    SCOPED_TRACE(id);
    const auto solver = MakeSolver(id);
    if (!solver->available()) GTEST_SKIP() << "ipopt not built";
    const ExampleProblem a = examples::GenericExampleProblem("chain9_halfspaces");
    const ExampleProblem a2 = examples::GenericExampleProblem("chain9_halfspaces");
    const ExampleProblem b = examples::GenericExampleProblem("double_integrator");
    const SolveResult r1 = solver->Solve(*a.problem, a.initial_guess, SolverOptions());
    const SolveResult r2 = solver->Solve(*a2.problem, a2.initial_guess, SolverOptions());
    const SolveResult r3 = solver->Solve(*b.problem, b.initial_guess, SolverOptions());
    const SolveResult r4 = solver->Solve(*b.problem, b.initial_guess, SolverOptions());
    for (const SolveResult* r : {&r1, &r2, &r3, &r4}) {
      EXPECT_TRUE(r->solved()) << r->FullReport();
      EXPECT_EQ(Detail(*r, "ipopt_initializations"), 1.0);
    }
    EXPECT_EQ(Detail(r1, "ipopt_reoptimized"), 0.0);
    EXPECT_EQ(Detail(r2, "ipopt_reoptimized"), 1.0);  // same structure, new models
    EXPECT_EQ(Detail(r3, "ipopt_reoptimized"), 0.0);  // another structure: rebuilt
    EXPECT_EQ(Detail(r4, "ipopt_reoptimized"), 1.0);
    EXPECT_EQ(Detail(r4, "ipopt_structure_builds"), 2.0);
    EXPECT_EQ(Detail(r4, "ipopt_reoptimizations"), 2.0);
    // A different Hessian mode changes what Ipopt was set up with: rebuilt.
    SolverOptions lm;
    lm.backend[id + ".hessian"] = "limited-memory";
    const SolveResult r5 = solver->Solve(*b.problem, b.initial_guess, lm);
    EXPECT_TRUE(r5.solved()) << r5.FullReport();
    EXPECT_EQ(Detail(r5, "ipopt_reoptimized"), 0.0);
  }
}

TEST(IpoptReuse, HessianOptionNamesAreHonest) {
  const auto solver = MakeSolver("ipopt");
  if (!solver->available()) GTEST_SKIP() << "ipopt not built";
  const ExampleProblem ex = examples::GenericExampleProblem("chain9_reach");
  SolverOptions o;
  o.backend["ipopt.hessian"] = "exact";  // the old name of the finite-difference Hessian
  const SolveResult r = solver->Solve(*ex.problem, ex.initial_guess, o);
  EXPECT_EQ(r.status, SolveStatus::kInvalidInput);
  for (const char* known : {"gauss-newton", "limited-memory", "finite-difference"}) {
    EXPECT_NE(r.message.find(known), std::string::npos) << r.message;
  }
  o.backend["ipopt.hessian"] = "finite-difference";
  const SolveResult fd = solver->Solve(*ex.problem, ex.initial_guess, o);
  EXPECT_TRUE(fd.solved()) << fd.FullReport();
  EXPECT_NE(fd.message.find("finite-difference Hessian"), std::string::npos) << fd.message;
}

TEST(AlddpReuse, WorkspaceIsKeptByTheObjectAndRefreshedForNewModels) {
  const auto solver = MakeSolver("alddp");
  const ExampleProblem a = examples::GenericExampleProblem("chain9_halfspaces");
  const ExampleProblem a2 = examples::GenericExampleProblem("chain9_halfspaces");
  const SolveResult r1 = solver->Solve(*a.problem, a.initial_guess, SolverOptions());
  const SolveResult r2 = solver->Solve(*a.problem, a.initial_guess, SolverOptions());
  const SolveResult r3 = solver->Solve(*a2.problem, a2.initial_guess, SolverOptions());
  EXPECT_EQ(Detail(r3, "workspaces_created"), 1.0);
  EXPECT_EQ(Detail(r3, "workspace_hits"), 1.0);        // r2: the very same models
  EXPECT_EQ(Detail(r3, "workspaces_refreshed"), 1.0);  // r3: same structure, new models
  EXPECT_EQ(r2.us, r1.us);
  EXPECT_EQ(r3.us, r1.us);
  // A fresh object starts without a workspace (a cold solve).
  const SolveResult cold = MakeSolver("alddp")->Solve(*a.problem, a.initial_guess, SolverOptions());
  EXPECT_EQ(Detail(cold, "workspace_hits"), 0.0);
  EXPECT_EQ(Detail(cold, "workspaces_created"), 1.0);
}

TEST(CeresNloptReuse, KeptObjectsAreReusedForTheSameSizes) {
  const ExampleProblem a = examples::GenericExampleProblem("chain9_halfspaces");
  const ExampleProblem b = examples::GenericExampleProblem("double_integrator");
  for (const auto& [id, builds, reuses] :
       {std::tuple<std::string, std::string, std::string>{"ceres", "ceres_problem_builds",
                                                          "ceres_problem_reuses"},
        {"nlopt", "nlopt_opt_builds", "nlopt_opt_reuses"}}) {
    SCOPED_TRACE(id);
    const auto solver = MakeSolver(id);
    if (!solver->available()) continue;
    solver->Solve(*a.problem, a.initial_guess, SolverOptions());
    const SolveResult r2 = solver->Solve(*a.problem, a.initial_guess, SolverOptions());
    EXPECT_EQ(Detail(r2, builds), 1.0);
    EXPECT_EQ(Detail(r2, reuses), 1.0);
    const SolveResult r3 = solver->Solve(*b.problem, b.initial_guess, SolverOptions());
    EXPECT_EQ(Detail(r3, builds), 2.0);
  }
}

}  // namespace
}  // namespace spatialchain

namespace spatialchain {
namespace {

TEST(BackendOptions, UnknownBackendsAndNamesAreErrorsListingTheKnownOnes) {
  SolverOptions o;
  o.backend["ipopt.hessian"] = "gauss-newton";
  o.backend["alddp.mu_init"] = "1e-5";
  EXPECT_NO_THROW(CheckBackendOptions(o));
  o.backend["ipopt.hesian"] = "x";
  try {
    CheckBackendOptions(o);
    ADD_FAILURE() << "no throw for ipopt.hesian";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("ipopt.hesian"), std::string::npos) << m;
    EXPECT_NE(m.find("ipopt.hessian"), std::string::npos) << m;  // a known one listed
  }
  o.backend.erase("ipopt.hesian");
  o.backend["snopt.major_iterations"] = "3";
  try {
    CheckBackendOptions(o);
    ADD_FAILURE() << "no throw for snopt";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    for (const auto& id : SolverIds()) EXPECT_NE(m.find(id), std::string::npos) << m;
  }
  for (const auto& id : SolverIds()) {
    const auto s = MakeSolver(id);
    if (s->available()) {
      EXPECT_FALSE(s->OptionNames().empty()) << id;
    }
  }
}

}  // namespace
}  // namespace spatialchain
