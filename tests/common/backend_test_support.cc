#include "common/backend_test_support.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <map>

namespace spatialchain::testing_util {

SolverOptions TightOptions(double tolerance, int max_iterations) {
  SolverOptions o;
  o.constraint_tolerance = tolerance;
  o.stationarity_tolerance = tolerance;
  o.cost_change_tolerance = 1e-14;
  o.max_iterations = max_iterations;
  return o;
}

SolverOptions Accurate() { return TightOptions(1e-10, 3000); }

SolveResult SolveWith(const std::string& id, const examples::ExampleProblem& ex,
                      const SolverOptions& o, const WarmStart* warm) {
  return MakeSolver(id)->Solve(*ex.problem, ex.initial_guess, o, warm);
}

const SolveResult& Reference(const examples::ExampleProblem& ex,
                             const std::vector<std::string>& ids) {
  static std::map<std::string, SolveResult> cache;
  std::string key;
  for (const std::string& id : ids) key += id + ",";
  key += "/" + ex.name;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  SolveResult ref;
  for (const std::string& id : ids) {
    if (!MakeSolver(id)->available()) continue;
    ref = SolveWith(id, ex, Accurate());
    if (ref.solved()) break;
  }
  return cache.emplace(key, ref).first->second;
}

double KktResidual(const StagewiseProblem& p, const Eigen::VectorXd& us,
                   const Eigen::VectorXd& lambda) {
  ProblemData data = CreateProblemData(p);
  Evaluate(p, us, &data, true, true);
  Eigen::VectorXd g = data.gradient;
  if (p.nc_total() > 0) g += data.constraint_jacobian.transpose() * lambda;
  const Eigen::VectorXd proj =
      (us - g).cwiseMax(p.StackedLowerBounds()).cwiseMin(p.StackedUpperBounds());
  return (us - proj).cwiseAbs().maxCoeff();
}

void ExpectReportedInfeasible(const SolveResult& r) {
  EXPECT_EQ(r.status, SolveStatus::kInfeasible) << r.FullReport();
  EXPECT_GT(r.max_violation, 1e-3);
}

void ExpectAgrees(const SolveResult& r, const SolveResult& ref) {
  ASSERT_EQ(ref.status, SolveStatus::kSolved) << "reference: " << ref.FullReport();
  ASSERT_EQ(r.status, SolveStatus::kSolved) << r.FullReport();
  EXPECT_LE(r.max_violation, 1e-6);
  EXPECT_NEAR(r.cost, ref.cost, 1e-6 * std::abs(ref.cost)) << r.BriefReport();
  EXPECT_LE((r.us - ref.us).cwiseAbs().maxCoeff(), 1e-4)
      << "got " << r.us.transpose() << "\nref " << ref.us.transpose();
}

void ExpectRejectedOption(const std::string& id, const examples::ExampleProblem& ex,
                          const std::string& key, const std::string& value,
                          const std::vector<std::string>& also) {
  SCOPED_TRACE(id + ": " + key + " = " + value);
  SolverOptions o;
  o.backend[key] = value;
  const SolveResult r = SolveWith(id, ex, o);
  EXPECT_EQ(r.status, SolveStatus::kInvalidInput);
  EXPECT_NE(r.message.find(key), std::string::npos) << r.message;
  for (const std::string& s : also) EXPECT_NE(r.message.find(s), std::string::npos) << r.message;
}

std::string Name(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return out;
}

}  // namespace spatialchain::testing_util
