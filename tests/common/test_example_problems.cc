// The example problems are well formed and their models' Jacobians match finite differences.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "common/example_problems.h"
#include "spatialchain/ocp/numdiff_check.h"

namespace spatialchain::examples {
namespace {

constexpr double kStep = 1e-6;

// Random tangent perturbation of x (seeded), size `scale`.
Eigen::VectorXd Perturb(const StateSpace& s, const Eigen::VectorXd& x, double scale,
                        std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, scale);
  Eigen::VectorXd dx(s.ndx());
  for (int i = 0; i < dx.size(); ++i) dx[i] = n(*rng);
  Eigen::VectorXd out(s.nx());
  s.Integrate(x, dx, out);
  return out;
}

class ExampleModels : public ::testing::TestWithParam<ExampleProblem> {};

TEST_P(ExampleModels, ProblemIsWellFormed) {
  const ExampleProblem& ex = GetParam();
  ASSERT_TRUE(ex.problem);
  const StagewiseProblem& p = *ex.problem;
  EXPECT_FALSE(ex.description.empty());
  ASSERT_EQ(ex.initial_guess.size(), p.nu_total());
  const Eigen::VectorXd lo = p.StackedLowerBounds(), hi = p.StackedUpperBounds();
  EXPECT_TRUE((ex.initial_guess.array() >= lo.array()).all());
  EXPECT_TRUE((ex.initial_guess.array() <= hi.array()).all());
  ProblemData data = CreateProblemData(p);
  const double cost = Evaluate(p, ex.initial_guess, &data, true);
  EXPECT_TRUE(std::isfinite(cost));
  for (int k = 0; k <= p.num_stages(); ++k) {
    std::string why;
    EXPECT_TRUE(p.state_space(k).IsValidPoint(data.xs[k], &why)) << "knot " << k << ": " << why;
  }
}

// Fx, Fu, Rx, Ru, Cx, Cu against central differences through Integrate / Difference, at random
// points near the rollout of random controls.
TEST_P(ExampleModels, JacobiansMatchFiniteDifferences) {
  const ExampleProblem& ex = GetParam();
  const StagewiseProblem& p = *ex.problem;
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  ProblemData data = CreateProblemData(p);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd us(p.nu_total());
    for (int i = 0; i < us.size(); ++i) us[i] = uni(rng);
    Rollout(p, us, &data);
    for (int k = 0; k <= p.num_stages(); ++k) {
      const StateSpace& s = p.state_space(k);
      const Eigen::VectorXd x = Perturb(s, data.xs[k], 0.3, &rng);
      const int nu = k < p.num_stages() ? p.nu(k) : 0;
      const Eigen::VectorXd u = k < p.num_stages()
                                    ? Eigen::VectorXd(us.segment(p.control_offset(k), nu))
                                    : Eigen::VectorXd();
      // The library checker (numdiff_check.h); every entry within 1e-6 of max(1, |entry|).
      NumDiffOptions o;
      o.step = kStep;
      o.tolerance = 1e-6;
      o.entry_scale = true;
      auto expect = [&](const JacobianCheck& c, const std::string& what) {
        EXPECT_TRUE(c.pass) << ex.name << " knot " << k << " " << what << ": " << c.worst << " "
                            << c.max_rel_error;
        EXPECT_EQ(c.kinks, 0) << ex.name << " knot " << k << " " << what;
      };
      if (k < p.num_stages()) expect(CheckDynamics(*p.stage(k).dynamics, x, u, o), "dynamics");
      const auto& cons = k < p.num_stages() ? p.stage(k).constraints : p.terminal().constraints;
      for (const auto& c : cons) expect(CheckConstraint(*c, x, u, o), "constraint " + c->name());
      const auto& costs = k < p.num_stages() ? p.stage(k).costs : p.terminal().costs;
      for (const auto& t : costs) expect(CheckResidual(*t.residual, x, u, o), "residual " + t.name);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Generic, ExampleModels, ::testing::ValuesIn(GenericExampleProblems()),
                         [](const auto& info) { return info.param.name; });

TEST(ExampleProblems, NamesAreUniqueAndLookupWorks) {
  std::set<std::string> names;
  for (const auto& ex : GenericExampleProblems())
    EXPECT_TRUE(names.insert(ex.name).second) << ex.name;
  EXPECT_EQ(GenericExampleProblem("double_integrator").name, "double_integrator");
  EXPECT_THROW(GenericExampleProblem("nope"), std::invalid_argument);
}

TEST(ExampleProblems, CoverTheGeneralityTheBackendsMustHandle) {
  std::set<int> control_sizes, state_dims, horizons;
  bool terminal_constraints = false, mixed_constraints = false, infeasible = false;
  for (const auto& ex : GenericExampleProblems()) {
    const auto& p = *ex.problem;
    horizons.insert(p.num_stages());
    for (int k = 0; k <= p.num_stages(); ++k) state_dims.insert(p.state_space(k).ndx());
    for (int k = 0; k < p.num_stages(); ++k) {
      control_sizes.insert(p.nu(k));
      for (const auto& c : p.stage(k).constraints) mixed_constraints |= c->nu() > 0;
    }
    terminal_constraints |= !p.terminal().constraints.empty();
    infeasible |= !ex.expect_feasible;
  }
  EXPECT_EQ(control_sizes, (std::set<int>{0, 1, 2, 3}));
  EXPECT_EQ(state_dims, (std::set<int>{2, 4, 6}));
  EXPECT_GE(horizons.size(), 3u);
  EXPECT_TRUE(terminal_constraints);
  EXPECT_TRUE(mixed_constraints);
  EXPECT_TRUE(infeasible);
}

TEST(ExampleProblems, InfeasibleStartViolatesAndFeasibleStartDoesNot) {
  for (const char* name : {"chain9_halfspaces", "chain9_infeasible_start"}) {
    const ExampleProblem ex = GenericExampleProblem(name);
    ProblemData data = CreateProblemData(*ex.problem);
    Evaluate(*ex.problem, ex.initial_guess, &data, false);
    const double v = MaxConstraintViolation(data);
    if (std::string(name) == "chain9_halfspaces") {
      EXPECT_EQ(v, 0.0);
    } else {
      EXPECT_GT(v, 1e-2);
      // Every blocking row (one per blocked knot) is violated, not just one.
      int violated = 0;
      for (int i = 0; i < data.constraints.size(); ++i) violated += data.constraints[i] > 0;
      EXPECT_GE(violated, 3);
    }
  }
}

}  // namespace
}  // namespace spatialchain::examples
