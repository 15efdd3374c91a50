#include "spatialchain/solvers/goldfarb_idnani.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace spatialchain {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Givens rotation taking (a, b) to (h, 0): returns false when there is nothing to rotate.
bool Givens(double a, double b, double* c, double* s, double* h) {
  if (b == 0.0) return false;
  *h = std::hypot(a, b);
  *c = a / *h;
  *s = b / *h;
  return true;
}

// Applies the rotation to columns i and i + 1 of M: [m_i, m_j] ← [c m_i + s m_j, −s m_i + c m_j].
void RotateColumns(Eigen::MatrixXd& M, int i, double c, double s) {
  for (int k = 0; k < M.rows(); ++k) {
    const double a = M(k, i), b = M(k, i + 1);
    M(k, i) = c * a + s * b;
    M(k, i + 1) = -s * a + c * b;
  }
}

}  // namespace

void GoldfarbIdnaniSolver::Reserve(int n, int rows) {
  if (J_.rows() != n) {
    J_.resize(n, n);
    R_.resize(n, n);
    x_.resize(n);
    u_.resize(n);
    d_.resize(n);
    z_.resize(n);
    r_.resize(n);
    tmp_.resize(n);
    active_.assign(n, -1);
  }
  if (normals_.rows() != n || normals_.cols() < rows) {
    normals_.resize(n, rows);
    rhs_.resize(rows);
    norms_.resize(rows);
    slack_.resize(rows);
    source_.assign(rows, -1);
    active_flag_.assign(rows, 0);
  }
}

bool GoldfarbIdnaniSolver::Factor(const Eigen::MatrixXd& Q, double tolerance) {
  if (factored_q_.rows() == Q.rows() && factored_q_ == Q) return factor_ok_;
  factored_q_ = Q;
  n_ = static_cast<int>(Q.rows());
  factor_ok_ = false;
  llt_.compute(Q);
  if (llt_.info() != Eigen::Success) return false;
  double lo = kInf, hi = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double l2 = llt_.matrixLLT()(i, i) * llt_.matrixLLT()(i, i);
    lo = std::min(lo, l2);
    hi = std::max(hi, l2);
  }
  if (n_ > 0 && !(lo > tolerance * hi)) return false;
  l_inv_t_.setIdentity(n_, n_);
  llt_.matrixL().solveInPlace(l_inv_t_);
  l_inv_t_.transposeInPlace();
  factor_ok_ = l_inv_t_.allFinite();
  return factor_ok_;
}

GoldfarbIdnaniSolver::Outcome GoldfarbIdnaniSolver::BuildRows(const QpProblem& p) {
  const int n = p.num_variables(), me = p.num_equalities(), mi = p.num_inequalities();
  row_of_.assign(p.num_constraints(), -1);
  rows_ = 0;
  // Keeps the normal just written to column rows_ as row n_iᵀx ≥ b (or = b) unless it is zero.
  auto keep = [&](int index, double b, bool equality) {
    const double norm = normals_.col(rows_).norm();
    if (norm == 0.0) {  // 0 ≥ b or 0 = b: decided here, never factored
      return equality ? std::abs(b) <= feasibility_tolerance_ : b <= feasibility_tolerance_;
    }
    rhs_[rows_] = b;
    norms_[rows_] = norm;
    source_[rows_] = index;
    active_flag_[rows_] = 0;
    row_of_[index] = rows_++;
    return true;
  };
  bool feasible = true;
  for (int i = 0; i < me; ++i) {
    normals_.col(rows_) = p.A_eq.row(i).transpose();
    feasible &= keep(i, p.b_eq[i], true);
  }
  equalities_ = rows_;
  for (int i = 0; i < mi; ++i) {
    normals_.col(rows_) = -p.A_in.row(i).transpose();
    feasible &= keep(me + i, -p.b_in[i], false);
  }
  const int base = me + mi;
  for (int j = 0; j < n && p.lower.size() == n; ++j) {
    if (p.lower[j] == -kInf) continue;
    normals_.col(rows_).setZero();
    normals_(j, rows_) = 1.0;
    feasible &= keep(base + j, p.lower[j], false);
  }
  for (int j = 0; j < n && p.upper.size() == n; ++j) {
    if (p.upper[j] == kInf) continue;
    normals_.col(rows_).setZero();
    normals_(j, rows_) = -1.0;
    feasible &= keep(base + n + j, -p.upper[j], false);
  }
  return feasible ? Outcome::kOk : Outcome::kInfeasible;
}

void GoldfarbIdnaniSolver::ColdStart(const Eigen::VectorXd& c) {
  J_ = l_inv_t_;
  q_ = 0;
  for (int i = 0; i < rows_; ++i) active_flag_[i] = 0;
  tmp_.noalias() = J_.transpose() * c;
  x_.noalias() = -J_ * tmp_;
}

// d = Jᵀn_p, z = J₂d₂ (primal direction), r = R⁻¹d₁ (dual direction).
void GoldfarbIdnaniSolver::ComputeDirection(int p) {
  const int n = n_, q = q_;
  d_.noalias() = J_.transpose() * normals_.col(p);
  z_.noalias() = J_.rightCols(n - q) * d_.tail(n - q);
  r_.head(q) = d_.head(q);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
}

bool GoldfarbIdnaniSolver::Dependent() const {
  const double outside = d_.tail(n_ - q_).norm();
  return !(outside > dependency_tolerance_ * d_.norm());
}

// Appends row `row` (d = Jᵀn_row already computed): rotations zero d below position q, which
// keeps d = Jᵀn; R gains the column d₁..d_q.
void GoldfarbIdnaniSolver::AddRow(int row) {
  double c, s, h;
  for (int j = n_ - 1; j > q_; --j) {
    if (!Givens(d_[j - 1], d_[j], &c, &s, &h)) continue;
    d_[j - 1] = h;
    d_[j] = 0.0;
    RotateColumns(J_, j - 1, c, s);
  }
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  active_[q_] = row;
  active_flag_[row] = 1;
  ++q_;
}

// Removes the active row at `position`; rotations restore R to upper triangular form.
void GoldfarbIdnaniSolver::DropActive(int position) {
  active_flag_[active_[position]] = 0;
  for (int j = position; j + 1 < q_; ++j) {
    R_.col(j).head(j + 2) = R_.col(j + 1).head(j + 2);
    u_[j] = u_[j + 1];
    active_[j] = active_[j + 1];
  }
  --q_;
  double c, s, h;
  for (int j = position; j < q_; ++j) {
    if (!Givens(R_(j, j), R_(j + 1, j), &c, &s, &h)) continue;
    R_(j, j) = h;
    R_(j + 1, j) = 0.0;
    for (int k = j + 1; k < q_; ++k) {
      const double a = R_(j, k), b = R_(j + 1, k);
      R_(j, k) = c * a + s * b;
      R_(j + 1, k) = -s * a + c * b;
    }
    RotateColumns(J_, j, c, s);
  }
}

// Equalities enter first, by full steps (their multipliers are free, so no partial steps); a
// dependent one is redundant when already satisfied and contradicts the others otherwise.
GoldfarbIdnaniSolver::Outcome GoldfarbIdnaniSolver::AddEqualities() {
  for (int i = 0; i < equalities_; ++i) {
    const double s = normals_.col(i).dot(x_) - rhs_[i];
    ComputeDirection(i);
    if (Dependent()) {
      const double scale = std::max(1.0, std::abs(rhs_[i]) / norms_[i]);
      if (std::abs(s) / norms_[i] <= feasibility_tolerance_ * scale) continue;
      return Outcome::kInfeasible;
    }
    const double t = -s / d_.tail(n_ - q_).squaredNorm();
    x_ += t * z_;
    u_.head(q_) -= t * r_.head(q_);
    u_[q_] = t;
    AddRow(i);
    ++iterations_;
  }
  return Outcome::kOk;
}

// x and u for the current active set taken as equalities: with a = R⁻ᵀb_A,
// x = J₁a − J₂J₂ᵀc and u = R⁻¹(a + J₁ᵀc).
bool GoldfarbIdnaniSolver::SolveActiveSystem(const Eigen::VectorXd& c) {
  const int n = n_, q = q_;
  for (int j = 0; j < q; ++j) tmp_[j] = rhs_[active_[j]];
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(tmp_.head(q));
  d_.tail(n - q).noalias() = J_.rightCols(n - q).transpose() * c;
  x_.noalias() = -J_.rightCols(n - q) * d_.tail(n - q);
  x_.noalias() += J_.leftCols(q) * tmp_.head(q);
  u_.head(q) = tmp_.head(q);
  u_.head(q).noalias() += J_.leftCols(q).transpose() * c;
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
  return x_.allFinite() && u_.head(q).allFinite();
}

bool GoldfarbIdnaniSolver::WarmStart(const std::vector<int>& warm, const Eigen::VectorXd& c) {
  int added = 0;
  for (int index : warm) {
    if (index < 0 || index >= static_cast<int>(row_of_.size())) continue;
    const int row = row_of_[index];
    if (row < equalities_ || active_flag_[row] || q_ == n_) continue;
    ComputeDirection(row);
    if (Dependent()) continue;
    AddRow(row);
    ++added;
  }
  if (added == 0) return false;
  // Drop the most negative inequality multiplier until the dual iterate is feasible.
  for (;;) {
    if (!SolveActiveSystem(c)) return false;
    int worst = -1;
    double most = 0.0;
    for (int j = 0; j < q_; ++j) {
      if (active_[j] >= equalities_ && u_[j] < most) {
        most = u_[j];
        worst = j;
      }
    }
    if (worst < 0) return true;
    DropActive(worst);
    if (--added == 0) return false;
  }
}

// One added row: partial steps drop active rows until the row enters (full step), or no step
// exists (infeasible).
GoldfarbIdnaniSolver::Outcome GoldfarbIdnaniSolver::StepTowards(int p) {
  u_new_ = 0.0;
  for (;;) {
    if (iterations_ >= max_iterations_) return Outcome::kMaxIterations;
    ComputeDirection(p);
    const bool dependent = Dependent();
    // Partial step: the largest dual step keeping the active inequality multipliers ≥ 0.
    double t1 = kInf;
    int k = -1;
    const double r_floor = 1e-14 * (q_ > 0 ? r_.head(q_).cwiseAbs().maxCoeff() : 0.0);
    for (int j = 0; j < q_; ++j) {
      if (active_[j] < equalities_ || !(r_[j] > r_floor)) continue;
      const double t = u_[j] / r_[j];
      if (t < t1) {
        t1 = t;
        k = j;
      }
    }
    const double s = normals_.col(p).dot(x_) - rhs_[p];
    const double t2 = dependent ? kInf : std::max(0.0, -s) / d_.tail(n_ - q_).squaredNorm();
    if (k < 0 && dependent) return Outcome::kInfeasible;
    const double t = std::min(t1, t2);
    if (!dependent) x_ += t * z_;
    u_.head(q_) -= t * r_.head(q_);
    u_new_ += t;
    ++iterations_;
    if (t2 <= t1) {
      AddRow(p);
      u_[q_ - 1] = u_new_;
      return x_.allFinite() ? Outcome::kOk : Outcome::kNumerical;
    }
    u_[k] = 0.0;  // exactly zero: it leaves
    DropActive(k);
  }
}

GoldfarbIdnaniSolver::Outcome GoldfarbIdnaniSolver::Iterate() {
  for (;;) {
    slack_.head(rows_).noalias() = normals_.leftCols(rows_).transpose() * x_;
    int p = -1;
    double worst = 0.0;
    for (int i = equalities_; i < rows_; ++i) {
      if (active_flag_[i]) continue;
      const double scale = std::max(1.0, std::abs(rhs_[i]) / norms_[i]);
      const double v = (slack_[i] - rhs_[i]) / (norms_[i] * scale);
      if (v < -feasibility_tolerance_ && v < worst) {
        worst = v;
        p = i;
      }
    }
    if (p < 0) return Outcome::kOk;
    const Outcome outcome = StepTowards(p);
    if (outcome != Outcome::kOk) return outcome;
  }
}

void GoldfarbIdnaniSolver::WriteResult(const QpProblem& p, QpResult* result) {
  const int me = p.num_equalities();
  result->x = x_;
  tmp_.noalias() = p.Q * x_;
  result->objective = 0.5 * x_.dot(tmp_) + p.c.dot(x_);
  result->multipliers.setZero(p.num_constraints());
  result->active_set.clear();
  result->active_set.reserve(n_);
  for (int j = 0; j < q_; ++j) {
    const int index = source_[active_[j]];
    // Rows are n_iᵀx ≥ b_i with Qx + c = Σ u_i n_i; only the equalities keep n_i = +a_i.
    result->multipliers[index] = index < me ? -u_[j] : u_[j];
    result->active_set.push_back(index);
  }
  result->iterations = iterations_;
}

void GoldfarbIdnaniSolver::Solve(const QpProblem& problem, const QpOptions& options,
                                 const std::vector<int>& warm_active_set, QpResult* result) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("QpOptions: " + why);
  if (result == nullptr) throw std::invalid_argument("QpSolver::Solve: result is null");
  result->message.clear();
  result->iterations = 0;
  result->warm_started = false;
  result->active_set.clear();
  if (!problem.IsValid(&why)) {
    result->status = QpStatus::kInvalidInput;
    result->message = why;
    return;
  }
  feasibility_tolerance_ = options.feasibility_tolerance;
  dependency_tolerance_ = options.dependency_tolerance;
  max_iterations_ = options.max_iterations;
  iterations_ = 0;
  const int n = problem.num_variables();
  Reserve(n, problem.num_constraints());
  if (!Factor(problem.Q, options.definiteness_tolerance)) {
    result->status = QpStatus::kNonConvex;
    result->message = "Q is not positive definite";
    return;
  }
  Outcome outcome = BuildRows(problem);
  ColdStart(problem.c);
  if (outcome == Outcome::kOk) outcome = AddEqualities();
  if (outcome == Outcome::kOk && options.warm_start && !warm_active_set.empty()) {
    result->warm_started = WarmStart(warm_active_set, problem.c);
    if (!result->warm_started) {  // unusable: redo the cold start
      iterations_ = 0;
      ColdStart(problem.c);
      outcome = AddEqualities();
    }
  }
  if (outcome == Outcome::kOk) outcome = Iterate();
  WriteResult(problem, result);
  switch (outcome) {
    case Outcome::kOk:
      result->status = QpStatus::kSolved;
      break;
    case Outcome::kInfeasible:
      result->status = QpStatus::kInfeasible;
      result->message = "the constraints are inconsistent";
      break;
    case Outcome::kMaxIterations:
      result->status = QpStatus::kMaxIterations;
      result->message = "stopped after " + std::to_string(iterations_) + " iterations";
      break;
    case Outcome::kNumerical:
      result->status = QpStatus::kNonConvex;
      result->message = "non-finite iterate (Q numerically singular?)";
      break;
  }
}

}  // namespace spatialchain
