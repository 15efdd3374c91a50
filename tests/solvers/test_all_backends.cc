// Every backend id on every example problem: a backend either declines (unsupported /
// unavailable, with a reason) or reaches the same solution as the best backend.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "common/backend_test_support.h"
#include "common/example_problems.h"
#ifdef SC_WITH_CHAIN_EXAMPLES
#include "common/chain_examples.h"
#endif
#ifdef SC_WITH_MPC_EXAMPLES
#include "common/mpc_examples.h"
#endif
#include "common/solver_printers.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

using examples::ExampleProblem;

// The example lists every backend runs on. Adding a list is one line here (plus its library
// in tests/solvers/CMakeLists.txt).
using ExampleList = std::vector<ExampleProblem> (*)();
const ExampleList kExampleLists[] = {
    &examples::GenericExampleProblems,
#ifdef SC_WITH_CHAIN_EXAMPLES
    &examples::DefaultRobotExampleProblems,
#endif
#ifdef SC_WITH_MPC_EXAMPLES
    &examples::TimeDomainExampleProblems,
#endif
};

std::vector<ExampleProblem> AllExamples() {
  std::vector<ExampleProblem> all;
  for (ExampleList list : kExampleLists) {
    for (auto& ex : list()) all.push_back(std::move(ex));
  }
  return all;
}

// Agreement with the best backend (issue 3): cost within 1e-6 relative (plus an absolute floor
// for costs near zero), controls within 1e-4, violation at most 1e-6.
struct Tolerance {
  double cost_relative = 1e-6;
  double cost_absolute = 1e-9;
  double controls = 1e-4;
  double violation = 1e-6;
};

// Per-backend tolerances, each with its reason. None is needed so far.
Tolerance ToleranceFor(const std::string& /*id*/) { return Tolerance(); }

// Tight common options: every backend is asked for more than the agreement needs, so that its
// own stopping rule does not decide the comparison.
SolverOptions AgreementOptions() { return testing_util::TightOptions(1e-8, 1000); }

class AllBackends : public ::testing::TestWithParam<ExampleProblem> {};

TEST_P(AllBackends, AgreeOrDeclineWithAReason) {
  const ExampleProblem& ex = GetParam();
  const StagewiseProblem& p = *ex.problem;
  const SolverOptions options = AgreementOptions();

  struct Run {
    std::string id;
    SolveResult result;
    bool declined = false;
  };
  std::vector<Run> runs;
  for (const std::string& id : SolverIds()) {
    const auto solver = MakeSolver(id);
    ASSERT_EQ(solver->id(), id);
    Run run{id, solver->Solve(p, ex.initial_guess, options), false};
    const SolveStatus s = run.result.status;
    run.declined = s == SolveStatus::kUnsupported || s == SolveStatus::kUnavailable;
    if (run.declined) {
      EXPECT_FALSE(run.result.message.empty())
          << id << " declined " << ex.name << " without a reason";
      if (s == SolveStatus::kUnavailable) {
        EXPECT_FALSE(solver->available()) << id;
      }
      if (s == SolveStatus::kUnsupported) {
        std::string why;
        EXPECT_FALSE(solver->Supports(p, &why)) << id;
        EXPECT_FALSE(why.empty()) << id;
      }
    }
    runs.push_back(std::move(run));
  }
  // The all-backends test is only meaningful if our own backend takes part.
  ASSERT_FALSE(runs.empty());
  ASSERT_EQ(runs.front().id, "alddp");
  ASSERT_FALSE(runs.front().declined) << runs.front().result.message;

  std::cout << "  " << ex.name << ":\n";
  for (const Run& r : runs) {
    std::cout << "    " << std::left << std::setw(9) << r.id << std::setw(18)
              << ToString(r.result.status) << " cost " << std::setprecision(12) << r.result.cost
              << "  violation " << std::setprecision(3) << r.result.max_violation << "  iterations "
              << r.result.iterations << "  " << std::setprecision(4) << r.result.solve_time_s * 1e6
              << " us\n";
  }

  if (!ex.expect_feasible) {
    // No feasible point: nobody may claim success.
    for (const Run& r : runs) {
      if (r.declined) continue;
      EXPECT_NE(r.result.status, SolveStatus::kSolved) << r.id << " on " << ex.name;
      EXPECT_GT(r.result.max_violation, ToleranceFor(r.id).violation) << r.id;
    }
    return;
  }

  // Best backend: the lowest cost among the solved, feasible results.
  const Run* best = nullptr;
  for (const Run& r : runs) {
    if (r.declined || !r.result.solved()) continue;
    if (r.result.max_violation > ToleranceFor(r.id).violation) continue;
    if (!best || r.result.cost < best->result.cost) best = &r;
  }
  ASSERT_NE(best, nullptr) << "no backend solved " << ex.name;

  for (const Run& r : runs) {
    if (r.declined) continue;
    const Tolerance tol = ToleranceFor(r.id);
    const SolveResult& res = r.result;
    SCOPED_TRACE(r.id + " vs best " + best->id + " on " + ex.name);
    EXPECT_EQ(res.status, SolveStatus::kSolved) << res.BriefReport();
    EXPECT_LE(res.max_violation, tol.violation);
    EXPECT_LE(std::abs(res.cost - best->result.cost),
              tol.cost_relative * std::abs(best->result.cost) + tol.cost_absolute)
        << "cost " << std::setprecision(15) << res.cost << " vs " << best->result.cost;
    ASSERT_EQ(res.us.size(), p.nu_total());
    EXPECT_LE((res.us - best->result.us).lpNorm<Eigen::Infinity>(), tol.controls)
        << "controls\n " << res.us.transpose() << "\nvs\n " << best->result.us.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Examples, AllBackends, ::testing::ValuesIn(AllExamples()),
                         [](const auto& info) { return info.param.name; });

// Every known id can be made, and the list is the one the interface promises.
TEST(AllBackendsList, EveryIdIsConstructible) {
  const std::vector<std::string> ids = SolverIds();
  ASSERT_EQ(ids.size(), 5u);
  for (const auto& id : ids) {
    const auto solver = MakeSolver(id);
    ASSERT_TRUE(solver);
    EXPECT_EQ(solver->id(), id);
    if (!solver->available()) {
      std::string why;
      EXPECT_FALSE(solver->Supports(*AllExamples().front().problem, &why));
      EXPECT_FALSE(why.empty()) << id;
    }
  }
}

}  // namespace
}  // namespace spatialchain
