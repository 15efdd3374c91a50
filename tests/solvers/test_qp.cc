// Goldfarb–Idnani QP solver: against Ipopt as the oracle on random feasible QPs, on constructed
// infeasible ones, warm starts, degenerate rows, KKT conditions and invalid input.
#include <gtest/gtest.h>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "spatialchain/solvers/goldfarb_idnani.h"

#include "common/allocation_counter.h"

namespace spatialchain {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Ipopt oracle: a batch of independent QPs as one block-diagonal TNLP (dense blocks). ----
// Ipopt's fixed cost per call dominates at these sizes; the blocks share no variable, so the
// batch's solution is the concatenation of the QPs' own (unique, Q ≻ 0) solutions.
class QpTnlp : public Ipopt::TNLP {
 public:
  explicit QpTnlp(std::vector<const QpProblem*> batch) : batch_(std::move(batch)) {
    int n = 0, m = 0;
    for (const QpProblem* p : batch_) {
      var_.push_back(n);
      row_.push_back(m);
      n += p->num_variables();
      m += p->num_equalities() + p->num_inequalities();
    }
    var_.push_back(n);
    row_.push_back(m);
  }
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;
  // Solution and objective of QP b of the batch.
  Eigen::VectorXd X(int b) const { return x_.segment(var_[b], var_[b + 1] - var_[b]); }
  double Objective(int b) const { return Value(*batch_[b], X(b)); }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = var_.back();
    m = row_.back();
    nnz_jac = nnz_h = 0;
    for (const QpProblem* p : batch_) {
      const int nb = p->num_variables();
      nnz_jac += nb * (p->num_equalities() + p->num_inequalities());
      nnz_h += nb * (nb + 1) / 2;
    }
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    for (size_t b = 0; b < batch_.size(); ++b) {
      const QpProblem& p = *batch_[b];
      for (int j = 0; j < p.num_variables(); ++j) {
        xl[var_[b] + j] = p.lower.size() ? std::max(p.lower[j], -1e20) : -1e20;
        xu[var_[b] + j] = p.upper.size() ? std::min(p.upper[j], 1e20) : 1e20;
      }
      const int me = p.num_equalities();
      for (int i = 0; i < me + p.num_inequalities(); ++i) {
        gl[row_[b] + i] = i < me ? p.b_eq[i] : -1e20;
        gu[row_[b] + i] = i < me ? p.b_eq[i] : p.b_in[i - me];
      }
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x0, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    std::fill(x0, x0 + n, 0.0);
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = 0.0;
    for (size_t b = 0; b < batch_.size(); ++b) f += Value(*batch_[b], Block(x, b));
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    for (size_t b = 0; b < batch_.size(); ++b) {
      const QpProblem& p = *batch_[b];
      Eigen::Map<Eigen::VectorXd>(g + var_[b], p.num_variables()) = p.Q * Block(x, b) + p.c;
    }
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    for (size_t b = 0; b < batch_.size(); ++b) {
      const QpProblem& p = *batch_[b];
      const Eigen::VectorXd v = Block(x, b);
      const int me = p.num_equalities();
      for (int i = 0; i < me + p.num_inequalities(); ++i) {
        g[row_[b] + i] = i < me ? p.A_eq.row(i).dot(v) : p.A_in.row(i - me).dot(v);
      }
    }
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    int k = 0;
    for (size_t b = 0; b < batch_.size(); ++b) {
      const QpProblem& p = *batch_[b];
      const int me = p.num_equalities();
      for (int i = 0; i < me + p.num_inequalities(); ++i) {
        for (int j = 0; j < p.num_variables(); ++j, ++k) {
          if (values == nullptr) {
            rows[k] = row_[b] + i;
            cols[k] = var_[b] + j;
          } else {
            values[k] = i < me ? p.A_eq(i, j) : p.A_in(i - me, j);
          }
        }
      }
    }
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols,
              Ipopt::Number* values) override {
    int k = 0;
    for (size_t b = 0; b < batch_.size(); ++b) {
      const QpProblem& p = *batch_[b];
      for (int i = 0; i < p.num_variables(); ++i) {
        for (int j = 0; j <= i; ++j, ++k) {
          if (values == nullptr) {
            rows[k] = var_[b] + i;
            cols[k] = var_[b] + j;
          } else {
            values[k] = obj_factor * p.Q(i, j);
          }
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn s, Ipopt::Index n, const Ipopt::Number* xs,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status = s;
    x_ = Eigen::Map<const Eigen::VectorXd>(xs, n);
  }

 private:
  static double Value(const QpProblem& p, const Eigen::VectorXd& v) {
    return 0.5 * v.dot(p.Q * v) + p.c.dot(v);
  }
  Eigen::VectorXd Block(const Ipopt::Number* x, size_t b) const {
    return Eigen::Map<const Eigen::VectorXd>(x + var_[b], var_[b + 1] - var_[b]);
  }

  std::vector<const QpProblem*> batch_;
  std::vector<int> var_, row_;  // offsets of each QP's variables and rows
  Eigen::VectorXd x_;
};

Ipopt::SmartPtr<Ipopt::IpoptApplication> MakeIpopt() {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-10);
  app->Options()->SetStringValue("mehrotra_algorithm", "yes");
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetIntegerValue("max_iter", 500);
  EXPECT_EQ(app->Initialize(), Ipopt::Solve_Succeeded);
  return app;
}

// Close enough for a 1e-6 comparison: the solution is unique (Q ≻ 0) and checked against x.
bool IpoptConverged(Ipopt::SolverReturn s) {
  return s == Ipopt::SUCCESS || s == Ipopt::STOP_AT_ACCEPTABLE_POINT;
}

// ---- Random problems. ----
Eigen::MatrixXd RandomSpd(std::mt19937& rng, int n) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < M.size(); ++i) M(i) = g(rng);
  return M.transpose() * M / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
}

Eigen::MatrixXd RandomMatrix(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < M.size(); ++i) M(i) = g(rng);
  return M;
}

// Feasible by construction: every row holds at a random point x0 (some with equality), and the
// unconstrained minimum lies far out so that many rows end up active.
QpProblem RandomFeasibleQp(std::mt19937& rng, int n, int me, int mi, bool bounds) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  QpProblem p;
  p.Q = RandomSpd(rng, n);
  p.c = 3.0 * RandomMatrix(rng, n, 1);
  const Eigen::VectorXd x0 = RandomMatrix(rng, n, 1);
  p.A_eq = RandomMatrix(rng, me, n);
  p.b_eq = p.A_eq * x0;
  p.A_in = RandomMatrix(rng, mi, n);
  p.b_in = p.A_in * x0;
  for (int i = 0; i < mi; ++i) p.b_in[i] += u(rng) < 0.2 ? 0.0 : u(rng);
  if (bounds) {
    p.lower.resize(n);
    p.upper.resize(n);
    for (int j = 0; j < n; ++j) {
      p.lower[j] = u(rng) < 0.2 ? -kInf : x0[j] - 0.5 * u(rng);
      p.upper[j] = u(rng) < 0.2 ? kInf : x0[j] + 0.5 * u(rng);
    }
  }
  return p;
}

struct Sizes {
  int n, me, mi;
  bool bounds;
};

Sizes RandomSizes(std::mt19937& rng) {
  std::uniform_int_distribution<int> n_dist(3, 18);
  const int n = n_dist(rng);
  const int me = std::uniform_int_distribution<int>(0, n / 2)(rng);
  const int mi = std::uniform_int_distribution<int>(0, 3 * n)(rng);
  return {n, me, mi, std::uniform_int_distribution<int>(0, 1)(rng) == 1};
}

double RelativeDiff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// Largest KKT residual of (x, λ): stationarity, primal and dual feasibility, complementarity.
double KktResidual(const QpProblem& p, const QpResult& r) {
  const int n = p.num_variables(), me = p.num_equalities(), mi = p.num_inequalities();
  const Eigen::VectorXd& lam = r.multipliers;
  Eigen::VectorXd grad = p.Q * r.x + p.c;
  if (me > 0) grad += p.A_eq.transpose() * lam.head(me);
  if (mi > 0) grad += p.A_in.transpose() * lam.segment(me, mi);
  grad -= lam.segment(me + mi, n);
  grad += lam.segment(me + mi + n, n);
  double worst = grad.cwiseAbs().maxCoeff();
  auto row = [&](int index, double g) {  // g = g_i(x), the row is g ≤ 0 (= 0 for equalities)
    const double l = lam[index];
    worst = std::max(worst, index < me ? std::abs(g) : std::max(0.0, g));
    if (index >= me) worst = std::max({worst, -l, std::abs(l * g)});
  };
  for (int i = 0; i < me; ++i) row(i, p.A_eq.row(i).dot(r.x) - p.b_eq[i]);
  for (int i = 0; i < mi; ++i) row(me + i, p.A_in.row(i).dot(r.x) - p.b_in[i]);
  for (int j = 0; j < n; ++j) {
    const double lo = p.lower.size() ? p.lower[j] : -kInf;
    const double hi = p.upper.size() ? p.upper[j] : kInf;
    row(me + mi + j, std::isfinite(lo) ? lo - r.x[j] : 0.0);
    row(me + mi + n + j, std::isfinite(hi) ? r.x[j] - hi : 0.0);
  }
  return worst;
}

#ifdef SC_SANITIZE
constexpr int kRandomQps = 200;  // the release run (CI) checks all 1000
#else
constexpr int kRandomQps = 1000;
#endif

TEST(GoldfarbIdnani, MatchesIpoptOnRandomFeasibleQps) {
  std::mt19937 rng(20261216);
  auto ipopt = MakeIpopt();
  GoldfarbIdnaniSolver solver;
  constexpr int kBatch = 20;  // QPs per Ipopt call
  int with_active_rows = 0;
  for (int start = 0; start < kRandomQps; start += kBatch) {
    std::vector<QpProblem> problems;
    std::vector<QpResult> results(kBatch);
    std::vector<const QpProblem*> batch;
    for (int b = 0; b < kBatch; ++b) {
      const Sizes s = RandomSizes(rng);
      problems.push_back(RandomFeasibleQp(rng, s.n, s.me, s.mi, s.bounds));
    }
    for (int b = 0; b < kBatch; ++b) {
      const QpProblem& p = problems[b];
      solver.Solve(p, QpOptions(), {}, &results[b]);
      ASSERT_EQ(results[b].status, QpStatus::kSolved)
          << "problem " << start + b << ": " << results[b].message;
      EXPECT_LT(KktResidual(p, results[b]), 1e-8) << "problem " << start + b;
      with_active_rows += static_cast<int>(results[b].active_set.size()) > p.num_equalities();
      batch.push_back(&p);
    }
    Ipopt::SmartPtr<QpTnlp> nlp = new QpTnlp(batch);
    ipopt->OptimizeTNLP(nlp);
    ASSERT_TRUE(IpoptConverged(nlp->status)) << "batch at " << start << ": " << nlp->status;
    for (int b = 0; b < kBatch; ++b) {
      const double f = nlp->Objective(b);
      EXPECT_LT(RelativeDiff(results[b].x, nlp->X(b)), 1e-6) << "problem " << start + b;
      EXPECT_LT(std::abs(results[b].objective - f) / std::max(1.0, std::abs(f)), 1e-6)
          << "problem " << start + b;
    }
  }
  // The problems must exercise the inequality machinery, not just the unconstrained minimum.
  EXPECT_GT(with_active_rows, kRandomQps * 8 / 10);
}

// NEO's sizes: 18 variables, thousands of rows (the KKT test below covers more of them).
TEST(GoldfarbIdnani, LargeRowCountsMatchIpopt) {
  std::mt19937 rng(7);
  auto ipopt = MakeIpopt();
  GoldfarbIdnaniSolver solver;
  for (int k = 0; k < 2; ++k) {
    const QpProblem p = RandomFeasibleQp(rng, 18, 6, k == 0 ? 500 : 3000, true);
    const QpResult result = solver.Solve(p);
    ASSERT_EQ(result.status, QpStatus::kSolved) << result.message;
    Ipopt::SmartPtr<QpTnlp> nlp = new QpTnlp({&p});
    ipopt->OptimizeTNLP(nlp);
    ASSERT_TRUE(IpoptConverged(nlp->status)) << nlp->status;
    EXPECT_LT(RelativeDiff(result.x, nlp->X(0)), 1e-6);
    EXPECT_LT(KktResidual(p, result), 1e-8);
  }
}

// Infeasible by construction (Farkas): a positive combination of rows gives 0 ≤ −δ.
QpProblem RandomInfeasibleQp(std::mt19937& rng, int kind) {
  std::uniform_real_distribution<double> u(0.1, 1.0);
  const int n = std::uniform_int_distribution<int>(3, 18)(rng);
  QpProblem p = RandomFeasibleQp(rng, n, kind == 1 ? 1 : 0, 2 * n, kind == 3);
  const int mi = p.num_inequalities();
  const double gap = u(rng);
  Eigen::VectorXd a = RandomMatrix(rng, n, 1);
  double b = 0.0;
  switch (kind) {
    case 0: {  // a·x ≤ b(row 0 + row 1 combination) contradicted by a third row
      const double w0 = u(rng), w1 = u(rng);
      a = w0 * p.A_in.row(0).transpose() + w1 * p.A_in.row(1).transpose();
      b = w0 * p.b_in[0] + w1 * p.b_in[1];
      break;
    }
    case 1:  // against an equality row
      a = p.A_eq.row(0).transpose();
      b = p.b_eq[0];
      break;
    case 2:  // against a single inequality row
      a = p.A_in.row(0).transpose();
      b = p.b_in[0];
      break;
    default: {  // against the bounds: Σ x_j ≥ Σ upper_j + gap with every x_j ≤ upper_j
      a.setZero();
      for (int j = 0; j < n; ++j) {
        if (!std::isfinite(p.upper[j])) p.upper[j] = p.lower[j] == -kInf ? 0.0 : p.lower[j] + 1.0;
        a[j] = 1.0;
        b += p.upper[j];
      }
    }
  }
  p.A_in.conservativeResize(mi + 1, n);
  p.b_in.conservativeResize(mi + 1);
  p.A_in.row(mi) = -a.transpose();  // −a·x ≤ −b − gap, i.e. a·x ≥ b + gap
  p.b_in[mi] = -b - gap;
  return p;
}

TEST(GoldfarbIdnani, RecognisesInfeasibleQps) {
  std::mt19937 rng(99);
  GoldfarbIdnaniSolver solver;
  QpResult result;
  for (int k = 0; k < 100; ++k) {
    const QpProblem p = RandomInfeasibleQp(rng, k % 4);
    solver.Solve(p, QpOptions(), {}, &result);
    EXPECT_EQ(result.status, QpStatus::kInfeasible) << "problem " << k << " kind " << k % 4;
  }
  // Contradictory equalities and crossed bounds too.
  QpProblem p = RandomFeasibleQp(rng, 5, 2, 0, false);
  p.A_eq.row(1) = 2.0 * p.A_eq.row(0);
  p.b_eq[1] = 2.0 * p.b_eq[0] + 1e-3;
  EXPECT_EQ(solver.Solve(p).status, QpStatus::kInfeasible);
  p = RandomFeasibleQp(rng, 4, 0, 0, true);
  p.upper[2] = p.lower[2] - 1e-4;
  EXPECT_EQ(solver.Solve(p).status, QpStatus::kInfeasible);
}

TEST(GoldfarbIdnani, WarmStartSameSolutionFewerIterations) {
  std::mt19937 rng(5);
  GoldfarbIdnaniSolver cold_solver, warm_solver;
  QpResult cold, warm, previous;
  int strictly_fewer = 0;
  for (int k = 0; k < 200; ++k) {
    const Sizes s = RandomSizes(rng);
    QpProblem p = RandomFeasibleQp(rng, s.n, s.me, s.mi + 5, s.bounds);
    cold_solver.Solve(p, QpOptions(), {}, &previous);
    ASSERT_EQ(previous.status, QpStatus::kSolved);
    // A nearby problem, as from one control tick to the next.
    p.c += 0.01 * RandomMatrix(rng, s.n, 1);
    cold_solver.Solve(p, QpOptions(), {}, &cold);
    warm_solver.Solve(p, QpOptions(), previous.active_set, &warm);
    ASSERT_EQ(cold.status, QpStatus::kSolved);
    ASSERT_EQ(warm.status, QpStatus::kSolved);
    EXPECT_LT(RelativeDiff(warm.x, cold.x), 1e-9) << "problem " << k;
    EXPECT_LE(warm.iterations, cold.iterations) << "problem " << k;
    strictly_fewer += warm.iterations < cold.iterations;
    if (previous.active_set.size() > static_cast<size_t>(s.me)) {
      EXPECT_TRUE(warm.warm_started) << "problem " << k;
    }
  }
  EXPECT_GT(strictly_fewer, 100);
}

TEST(GoldfarbIdnani, UnusableWarmSetsFallBackToCold) {
  std::mt19937 rng(6);
  GoldfarbIdnaniSolver solver;
  const QpProblem p = RandomFeasibleQp(rng, 8, 2, 20, true);
  const QpResult cold = solver.Solve(p);
  ASSERT_EQ(cold.status, QpStatus::kSolved);
  // Out-of-range, duplicate and equality indices are ignored; a wrong set still converges.
  const std::vector<std::vector<int>> sets = {
      {-3, 1000, 0, 1}, {5, 5, 5}, {2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}};
  for (const auto& set : sets) {
    QpResult warm;
    solver.Solve(p, QpOptions(), set, &warm);
    ASSERT_EQ(warm.status, QpStatus::kSolved);
    EXPECT_LT(RelativeDiff(warm.x, cold.x), 1e-9);
  }
}

TEST(GoldfarbIdnani, DegenerateRows) {
  std::mt19937 rng(8);
  GoldfarbIdnaniSolver solver;
  for (int k = 0; k < 50; ++k) {
    const int n = 6;
    QpProblem p = RandomFeasibleQp(rng, n, 2, 10, k % 2 == 0);
    const QpResult reference = solver.Solve(p);
    ASSERT_EQ(reference.status, QpStatus::kSolved);
    // Redundant equalities (a combination of the others), zero rows, duplicated inequalities.
    QpProblem q = p;
    q.A_eq.conservativeResize(4, n);
    q.b_eq.conservativeResize(4);
    q.A_eq.row(2) = 2.0 * p.A_eq.row(0) - p.A_eq.row(1);
    q.b_eq[2] = 2.0 * p.b_eq[0] - p.b_eq[1];
    q.A_eq.row(3).setZero();
    q.b_eq[3] = 0.0;
    q.A_in.conservativeResize(13, n);
    q.b_in.conservativeResize(13);
    q.A_in.row(10).setZero();
    q.b_in[10] = 1.0;
    q.A_in.row(11) = p.A_in.row(0);
    q.b_in[11] = p.b_in[0];
    q.A_in.row(12) = 3.0 * p.A_in.row(1);
    q.b_in[12] = 3.0 * p.b_in[1];
    const QpResult result = solver.Solve(q);
    ASSERT_EQ(result.status, QpStatus::kSolved) << result.message;
    EXPECT_LT(RelativeDiff(result.x, reference.x), 1e-8);
    EXPECT_NEAR(result.objective, reference.objective, 1e-8 * std::max(1.0, reference.objective));
    EXPECT_LT(KktResidual(q, result), 1e-8);
  }
}

TEST(GoldfarbIdnani, NoConstraintsGivesUnconstrainedMinimum) {
  std::mt19937 rng(9);
  QpProblem p;
  p.Q = RandomSpd(rng, 7);
  p.c = RandomMatrix(rng, 7, 1);
  GoldfarbIdnaniSolver solver;
  const QpResult r = solver.Solve(p);
  ASSERT_EQ(r.status, QpStatus::kSolved);
  EXPECT_LT(RelativeDiff(r.x, -p.Q.ldlt().solve(p.c)), 1e-12);
  EXPECT_TRUE(r.active_set.empty());
  EXPECT_EQ(r.iterations, 0);
}

TEST(GoldfarbIdnani, KktHoldsWithoutOracle) {
  std::mt19937 rng(10);
  GoldfarbIdnaniSolver solver;
  QpResult r;
  for (int k = 0; k < 300; ++k) {
    const Sizes s = RandomSizes(rng);
    const QpProblem p = RandomFeasibleQp(rng, s.n, s.me, 10 * s.mi, s.bounds);
    solver.Solve(p, QpOptions(), {}, &r);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_LT(KktResidual(p, r), 1e-8) << "problem " << k;
    // Active inequality rows hold with equality, inactive ones have zero multipliers.
    std::vector<char> active(p.num_constraints(), 0);
    for (int i : r.active_set) active[i] = 1;
    for (int i = 0; i < p.num_constraints(); ++i) {
      if (!active[i]) {
        EXPECT_EQ(r.multipliers[i], 0.0);
      }
    }
  }
}

// After one solve with NEO-like sizes, further solves of the same sizes (new Q, new rows, cold
// and warm) do not allocate.
TEST(GoldfarbIdnani, RepeatedSolvesDoNotAllocate) {
  std::mt19937 rng(12);
  std::vector<QpProblem> problems;
  for (int k = 0; k < 4; ++k) problems.push_back(RandomFeasibleQp(rng, 18, 6, 2000, true));
  GoldfarbIdnaniSolver solver;
  QpResult result;
  const QpOptions options;
  std::vector<int> warm;
  solver.Solve(problems[0], options, {}, &result);
  ASSERT_EQ(result.status, QpStatus::kSolved);
  warm = result.active_set;
  warm.reserve(64);
  int solved = 0;
  g_allocations = 0;
  g_counting = true;
  for (int k = 1; k < 4; ++k) {
    solver.Solve(problems[k], options, {}, &result);
    solved += result.solved();
    solver.Solve(problems[k], options, warm, &result);
    solved += result.solved() && result.warm_started;
    warm = result.active_set;
  }
  g_counting = false;
  EXPECT_EQ(solved, 6);
  EXPECT_EQ(g_allocations.load(), 0);
  // The counter sees Eigen's allocations (otherwise the check above would pass vacuously).
  g_counting = true;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(100);
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 1);
  EXPECT_EQ(v.sum(), 0.0);
}

TEST(GoldfarbIdnani, IterationLimitIsAStatus) {
  std::mt19937 rng(11);
  const QpProblem p = RandomFeasibleQp(rng, 12, 0, 60, true);
  GoldfarbIdnaniSolver solver;
  ASSERT_GT(solver.Solve(p).iterations, 2);
  QpOptions options;
  options.max_iterations = 2;
  EXPECT_EQ(solver.Solve(p, options).status, QpStatus::kMaxIterations);
}

TEST(GoldfarbIdnani, InvalidInputAndNonConvex) {
  GoldfarbIdnaniSolver solver;
  QpProblem p;
  p.Q = Eigen::MatrixXd::Identity(3, 3);
  p.c = Eigen::VectorXd::Zero(3);
  p.A_in = Eigen::MatrixXd::Ones(2, 4);
  p.b_in = Eigen::VectorXd::Ones(2);
  QpResult r = solver.Solve(p);
  EXPECT_EQ(r.status, QpStatus::kInvalidInput);
  EXPECT_NE(r.message.find("expected A 2x3, got 2x4"), std::string::npos) << r.message;
  p.A_in = Eigen::MatrixXd::Ones(2, 3);
  p.lower = Eigen::VectorXd::Constant(3, std::nan(""));
  EXPECT_EQ(solver.Solve(p).status, QpStatus::kInvalidInput);
  p.lower.resize(0);
  p.Q(0, 1) = 0.5;
  EXPECT_EQ(solver.Solve(p).status, QpStatus::kInvalidInput);  // not symmetric
  p.Q(1, 0) = 0.5;
  EXPECT_EQ(solver.Solve(p).status, QpStatus::kSolved);
  p.Q(2, 2) = -1.0;
  EXPECT_EQ(solver.Solve(p).status, QpStatus::kNonConvex);
  p.Q(2, 2) = 0.0;
  EXPECT_EQ(solver.Solve(p).status, QpStatus::kNonConvex);
  QpOptions bad;
  bad.feasibility_tolerance = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_THROW(solver.Solve(p, bad), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
