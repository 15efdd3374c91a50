#include "ipopt_transcription.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "eval_profile.h"

namespace spatialchain::internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using ConstMap = Eigen::Map<const Eigen::VectorXd>;

// Σ w r² and, from evaluated residuals, its gradient (level ≥ kGradient) and Gauss-Newton
// Hessian blocks (kGaussNewton); the same convention as the problem: no ½, Hessian 2 Σ w Rᵀ R.
void AccumulateCost(const std::vector<CostTerm>& terms, StageData* sd, CostLevel level) {
  const bool gradient = level != CostLevel::kValues;
  const bool gauss_newton = level == CostLevel::kGaussNewton;
  sd->cost = 0.0;
  if (gradient) {
    sd->Lx.setZero();
    sd->Lu.setZero();
  }
  if (gauss_newton) {
    sd->Lxx.setZero();
    sd->Luu.setZero();
    sd->Lux.setZero();
  }
  for (std::size_t t = 0; t < terms.size(); ++t) {
    const Eigen::VectorXd& w = terms[t].weights;
    const ResidualData& rd = *sd->residuals[t];
    sd->cost += (w.array() * rd.r.array().square()).sum();
    if (!gradient) continue;
    for (int i = 0; i < w.size(); ++i) {
      if (w[i] == 0.0) continue;
      const double wi = 2.0 * w[i];
      sd->Lx.noalias() += wi * rd.r[i] * rd.Rx.row(i).transpose();
      if (gauss_newton) sd->Lxx.noalias() += wi * rd.Rx.row(i).transpose() * rd.Rx.row(i);
      if (rd.Ru.cols() > 0) {
        sd->Lu.noalias() += wi * rd.r[i] * rd.Ru.row(i).transpose();
        if (gauss_newton) {
          sd->Luu.noalias() += wi * rd.Ru.row(i).transpose() * rd.Ru.row(i);
          sd->Lux.noalias() += wi * rd.Ru.row(i).transpose() * rd.Rx.row(i);
        }
      }
    }
  }
}

// Lower triangle of 0.5 (H + Hᵀ) added into triplet values through `index`.
void AddLowerTriangle(const Eigen::MatrixXd& h, const std::vector<int>& index, double* values) {
  int p = 0;
  for (int i = 0; i < h.rows(); ++i) {
    for (int j = 0; j <= i; ++j) values[index[p++]] += 0.5 * (h(i, j) + h(j, i));
  }
}

}  // namespace

const char* ToString(HessianMode mode) {
  switch (mode) {
    case HessianMode::kGaussNewton:
      return "gauss-newton";
    case HessianMode::kLimitedMemory:
      return "limited-memory";
    case HessianMode::kFiniteDifference:
      return "finite-difference";
  }
  return "?";
}

std::vector<int> NlpTranscription::AddHessianBlock(int first, int size) {
  std::vector<int> index;
  index.reserve(size * (size + 1) / 2);
  for (int i = 0; i < size; ++i) {
    for (int j = 0; j <= i; ++j) {
      const auto key = std::make_pair(first + i, first + j);
      auto it = hess_index_.find(key);
      if (it == hess_index_.end()) {
        it = hess_index_.emplace(key, static_cast<int>(hess_rows_.size())).first;
        hess_rows_.push_back(key.first);
        hess_cols_.push_back(key.second);
      }
      index.push_back(it->second);
    }
  }
  return index;
}

// =============================================================================================
// Multiple shooting
MultipleShootingNlp::MultipleShootingNlp(const StagewiseProblem& problem,
                                         std::vector<Eigen::VectorXd> reference, HessianMode mode,
                                         double fd_step)
    : NlpTranscription(mode),
      problem_(problem),
      ref_(std::move(reference)),
      fd_step_(fd_step),
      num_stages_(problem.num_stages()) {
  const int n_st = num_stages_;
  if (static_cast<int>(ref_.size()) != n_st + 1) {
    throw std::invalid_argument("MultipleShootingNlp: expected " + std::to_string(n_st + 1) +
                                " reference knots, got " + std::to_string(ref_.size()));
  }
  for (int k = 1; k <= n_st; ++k) {
    std::string why;
    if (!problem.state_space(k).IsValidPoint(ref_[k], &why)) {
      throw std::invalid_argument("MultipleShootingNlp: reference knot " + std::to_string(k) +
                                  ": " + why);
    }
  }
  ref_[0] = problem.x0();

  // Variable and row layout.
  u_off_.assign(n_st, 0);
  dx_off_.assign(n_st + 1, -1);
  int nz = 0;
  for (int k = 0; k < n_st; ++k) {
    u_off_[k] = nz;
    nz += problem.nu(k);
    dx_off_[k + 1] = nz;
    nz += problem.state_space(k + 1).ndx();
  }
  z_lower_ = Eigen::VectorXd::Constant(nz, -kInf);
  z_upper_ = Eigen::VectorXd::Constant(nz, kInf);
  for (int k = 0; k < n_st; ++k) {
    z_lower_.segment(u_off_[k], problem.nu(k)) = problem.stage(k).u_lower;
    z_upper_.segment(u_off_[k], problem.nu(k)) = problem.stage(k).u_upper;
  }
  d_row_.assign(n_st, 0);
  c_row_.assign(n_st + 1, 0);
  int row = 0;
  for (int k = 0; k < n_st; ++k) {
    d_row_[k] = row;
    row += problem.state_space(k + 1).ndx();
    c_row_[k] = row;
    row += problem.nc(k);
  }
  c_row_[n_st] = row;
  row += problem.nc(n_st);
  g_lower_ = Eigen::VectorXd::Constant(row, -kInf);
  g_upper_ = Eigen::VectorXd::Zero(row);
  for (int k = 0; k < n_st; ++k) {
    g_lower_.segment(d_row_[k], problem.state_space(k + 1).ndx()).setZero();
  }

  // Jacobian blocks (dense within a block, fixed by the stage sizes).
  for (int k = 0; k <= n_st; ++k) {
    if (k < n_st) {
      if (k >= 1) jac_blocks_.push_back({d_row_[k], dx_off_[k], k, 'a'});
      if (problem.nu(k) > 0) jac_blocks_.push_back({d_row_[k], u_off_[k], k, 'b'});
      jac_blocks_.push_back({d_row_[k], dx_off_[k + 1], k, 'c'});
    }
    if (problem.nc(k) > 0) {
      if (k >= 1) jac_blocks_.push_back({c_row_[k], dx_off_[k], k, 'x'});
      if (k < n_st && problem.nu(k) > 0) jac_blocks_.push_back({c_row_[k], u_off_[k], k, 'u'});
    }
  }
  for (const JacBlock& b : jac_blocks_) {
    const int k = b.stage;
    const int rows =
        (b.which == 'x' || b.which == 'u') ? problem.nc(k) : problem.state_space(k + 1).ndx();
    const int cols = b.which == 'b' || b.which == 'u' ? problem.nu(k)
                     : b.which == 'c'                 ? problem.state_space(k + 1).ndx()
                                                      : problem.state_space(k).ndx();
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        jac_rows_.push_back(b.row + i);
        jac_cols_.push_back(b.col + j);
      }
    }
  }

  // Hessian blocks: Gauss-Newton couples (δ_k, u_k); the finite-difference Lagrangian Hessian
  // also couples them with δ_{k+1} through the defect.
  hess_block_index_.resize(n_st + 1);
  if (mode != HessianMode::kLimitedMemory) {
    for (int k = 0; k <= n_st; ++k) {
      if (LocalSize(k) > 0) hess_block_index_[k] = AddHessianBlock(LocalFirst(k), LocalSize(k));
    }
  }

  // Evaluation buffers.
  ProblemData pd = CreateProblemData(problem);
  ProblemData pd_fd = CreateProblemData(problem);
  main_.resize(n_st + 1);
  fd_.resize(n_st + 1);
  for (int k = 0; k <= n_st; ++k) {
    for (StageEval* e : {&main_[k], &fd_[k]}) {
      e->sd = std::move(e == &main_[k] ? pd.stages[k] : pd_fd.stages[k]);
      const StateSpace& s = problem.state_space(k);
      const int ndx = s.ndx();
      const int nu = k < n_st ? problem.nu(k) : 0;
      const int nc = problem.nc(k);
      e->x = k == 0 ? problem.x0() : s.Neutral();
      e->jint = Eigen::MatrixXd::Identity(ndx, ndx);
      e->jx_scratch = Eigen::MatrixXd::Zero(ndx, ndx);
      e->cd = Eigen::MatrixXd::Zero(nc, ndx);
      e->gd = Eigen::VectorXd::Zero(ndx);
      e->hdd = Eigen::MatrixXd::Zero(ndx, ndx);
      e->hud = Eigen::MatrixXd::Zero(nu, ndx);
      e->lj = Eigen::MatrixXd::Zero(ndx, ndx);
      e->w = Eigen::VectorXd::Zero(ndx);
      e->wx = Eigen::VectorXd::Zero(ndx);
      e->wu = Eigen::VectorXd::Zero(nu);
      if (k < n_st) {
        const StateSpace& sn = problem.state_space(k + 1);
        const int ndn = sn.ndx();
        e->x_next = sn.Neutral();
        e->jint_next = Eigen::MatrixXd::Identity(ndn, ndn);
        e->jx_scratch_next = Eigen::MatrixXd::Zero(ndn, ndn);
        e->defect = Eigen::VectorXd::Zero(ndn);
        e->jd0 = Eigen::MatrixXd::Zero(ndn, ndn);
        e->jd1 = Eigen::MatrixXd::Zero(ndn, ndn);
        e->a = Eigen::MatrixXd::Zero(ndn, ndx);
        e->b = Eigen::MatrixXd::Zero(ndn, nu);
        e->c = Eigen::MatrixXd::Zero(ndn, ndn);
        e->tmp = Eigen::MatrixXd::Zero(ndn, ndx);
        e->wn = Eigen::VectorXd::Zero(ndn);
        e->wn2 = Eigen::VectorXd::Zero(ndn);
      }
    }
  }
  z_cache_ = Eigen::VectorXd::Zero(nz);
  z_fd_ = Eigen::VectorXd::Zero(nz);
  g_plus_.resize(n_st + 1);
  g_minus_.resize(n_st + 1);
  h_local_.resize(n_st + 1);
  for (int k = 0; k <= n_st; ++k) {
    const int l = LocalSize(k);
    g_plus_[k] = Eigen::VectorXd::Zero(l);
    g_minus_[k] = Eigen::VectorXd::Zero(l);
    h_local_[k] = Eigen::MatrixXd::Zero(l, l);
  }
}

int MultipleShootingNlp::LocalFirst(int k) const { return k >= 1 ? dx_off_[k] : 0; }

int MultipleShootingNlp::LocalSize(int k) const {
  int size = k >= 1 ? problem_.state_space(k).ndx() : 0;
  if (k < num_stages_) {
    size += problem_.nu(k);
    if (mode_ == HessianMode::kFiniteDifference) size += problem_.state_space(k + 1).ndx();
  }
  return size;
}

Eigen::VectorXd MultipleShootingNlp::Pack(const Eigen::VectorXd& us,
                                          const std::vector<Eigen::VectorXd>& xs) const {
  Eigen::VectorXd z(n());
  for (int k = 0; k < num_stages_; ++k) {
    z.segment(u_off_[k], problem_.nu(k)) = us.segment(problem_.control_offset(k), problem_.nu(k));
    const StateSpace& s = problem_.state_space(k + 1);
    Eigen::VectorXd d(s.ndx());
    s.Difference(ref_[k + 1], xs[k + 1], d);
    z.segment(dx_off_[k + 1], s.ndx()) = d;
  }
  return z;
}

bool MultipleShootingNlp::EvalKnotAndModels(int k, const double* z, CostLevel level,
                                            bool update_knot, StageEval* e) const {
  const int n_st = num_stages_;
  const StateSpace& s = problem_.state_space(k);
  const int ndx = s.ndx();
  const int nu = k < n_st ? problem_.nu(k) : 0;
  const bool derivatives = level != CostLevel::kValues;
  const double* u_ptr = k < n_st ? z + u_off_[k] : z;  // unused when nu == 0
  const ConstMap u(u_ptr, nu);
  if (k >= 1 && update_knot) s.Integrate(ref_[k], ConstMap(z + dx_off_[k], ndx), e->x);
  const auto& costs = k < n_st ? problem_.stage(k).costs : problem_.terminal().costs;
  const auto& cons = k < n_st ? problem_.stage(k).constraints : problem_.terminal().constraints;
  StageData& sd = e->sd;
  for (std::size_t t = 0; t < costs.size(); ++t) {
    costs[t].residual->Calc(sd.residuals[t].get(), e->x, u);
    if (derivatives) costs[t].residual->CalcDiff(sd.residuals[t].get(), e->x, u);
  }
  AccumulateCost(costs, &sd, level);
  AddScalarCosts(problem_, k, e->x, u, level != CostLevel::kValues, &sd,
                 level == CostLevel::kGaussNewton);
  int row = 0;
  for (std::size_t c = 0; c < cons.size(); ++c) {
    ConstraintData* cd = sd.constraints[c].get();
    const int nc = cons[c]->nc();
    cons[c]->Calc(cd, e->x, u);
    sd.c.segment(row, nc) = cd->c;
    if (derivatives) {
      cons[c]->CalcDiff(cd, e->x, u);
      sd.Cx.middleRows(row, nc) = cd->Cx;
      if (nu > 0) sd.Cu.middleRows(row, nc) = cd->Cu;
    }
    row += nc;
  }
  bool ok = std::isfinite(sd.cost) && sd.c.allFinite();
  if (k < n_st) {
    problem_.stage(k).dynamics->Calc(sd.dynamics.get(), e->x, u);
    if (derivatives) problem_.stage(k).dynamics->CalcDiff(sd.dynamics.get(), e->x, u);
  }
  if (derivatives && k >= 1 && update_knot) {
    s.JacobiansIntegrate(ref_[k], ConstMap(z + dx_off_[k], ndx), e->jx_scratch, e->jint);
  }
  return ok;
}

bool MultipleShootingNlp::EvalDefect(int k, const double* z, const Eigen::VectorXd& f_next,
                                     bool derivatives, bool update_next, StageEval* e) const {
  const StateSpace& sn = problem_.state_space(k + 1);
  const ConstMap dnext(z + dx_off_[k + 1], sn.ndx());
  if (update_next) sn.Integrate(ref_[k + 1], dnext, e->x_next);
  sn.Difference(e->x_next, f_next, e->defect);
  if (derivatives) {
    if (update_next) sn.JacobiansIntegrate(ref_[k + 1], dnext, e->jx_scratch_next, e->jint_next);
    sn.JacobiansDifference(e->x_next, f_next, e->jd0, e->jd1);
  }
  return e->defect.allFinite();
}

bool MultipleShootingNlp::EvalStage(int k, const double* z, bool derivatives, StageEval* e) const {
  const int n_st = num_stages_;
  const CostLevel level = derivatives ? CostLevel::kGaussNewton : CostLevel::kValues;
  bool ok = EvalKnotAndModels(k, z, level, true, e);
  if (k < n_st) ok = EvalDefect(k, z, e->sd.dynamics->xnext, derivatives, true, e) && ok;
  if (!derivatives) return ok;
  const StageData& sd = e->sd;
  const int nu = k < n_st ? problem_.nu(k) : 0;
  if (k < n_st) {
    e->c.noalias() = e->jd0 * e->jint_next;
    if (nu > 0) e->b.noalias() = e->jd1 * sd.dynamics->Fu;
  }
  if (k >= 1) {
    e->gd.noalias() = e->jint.transpose() * sd.Lx;
    if (sd.Cx.rows() > 0) e->cd.noalias() = sd.Cx * e->jint;
    e->lj.noalias() = sd.Lxx * e->jint;
    e->hdd.noalias() = e->jint.transpose() * e->lj;
    if (nu > 0) e->hud.noalias() = sd.Lux * e->jint;
    if (k < n_st) {
      e->tmp.noalias() = sd.dynamics->Fx * e->jint;
      e->a.noalias() = e->jd1 * e->tmp;
    }
  }
  return ok && sd.Lx.allFinite() && sd.Lu.allFinite() && sd.Cx.allFinite() && sd.Cu.allFinite() &&
         e->jint.allFinite() && e->a.allFinite() && e->b.allFinite() && e->c.allFinite();
}

bool MultipleShootingNlp::Update(const double* z, bool derivatives) {
  const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(n());
  if (!cache_ok_ || std::memcmp(z, z_cache_.data(), bytes) != 0) {
    std::memcpy(z_cache_.data(), z, bytes);
    cache_ok_ = true;
    have_values_ = have_derivatives_ = false;
  }
  if (derivatives ? have_derivatives_ : have_values_) return last_ok_;
  EvalScope scope(!have_values_, derivatives);  // values at z are counted once
  bool ok = true;
  for (int k = 0; k <= num_stages_; ++k) ok = EvalStage(k, z, derivatives, &main_[k]) && ok;
  have_values_ = true;
  have_derivatives_ = derivatives;
  last_ok_ = ok;
  return ok;
}

bool MultipleShootingNlp::Objective(const double* z, double* f) {
  if (!Update(z, false)) return false;
  double total = 0.0;
  for (const StageEval& e : main_) total += e.sd.cost;
  *f = total;
  return true;
}

bool MultipleShootingNlp::Gradient(const double* z, double* grad) {
  if (!Update(z, true)) return false;
  Eigen::Map<Eigen::VectorXd> g(grad, n());
  g.setZero();
  for (int k = 0; k <= num_stages_; ++k) {
    const StageEval& e = main_[k];
    if (k < num_stages_) g.segment(u_off_[k], problem_.nu(k)) += e.sd.Lu;
    if (k >= 1) g.segment(dx_off_[k], e.gd.size()) += e.gd;
  }
  return true;
}

bool MultipleShootingNlp::Constraints(const double* z, double* g) {
  if (!Update(z, false)) return false;
  Eigen::Map<Eigen::VectorXd> out(g, m());
  for (int k = 0; k <= num_stages_; ++k) {
    const StageEval& e = main_[k];
    if (k < num_stages_) out.segment(d_row_[k], e.defect.size()) = e.defect;
    out.segment(c_row_[k], e.sd.c.size()) = e.sd.c;
  }
  return true;
}

bool MultipleShootingNlp::JacobianValues(const double* z, double* values) {
  if (!Update(z, true)) return false;
  std::size_t p = 0;
  for (const JacBlock& b : jac_blocks_) {
    const StageEval& e = main_[b.stage];
    const Eigen::MatrixXd& mat = b.which == 'a'   ? e.a
                                 : b.which == 'b' ? e.b
                                 : b.which == 'c' ? e.c
                                 : b.which == 'x' ? e.cd
                                                  : e.sd.Cu;
    for (int i = 0; i < mat.rows(); ++i) {
      for (int j = 0; j < mat.cols(); ++j) values[p++] = mat(i, j);
    }
  }
  return true;
}

void MultipleShootingNlp::CostConstraintGradient(int k, const StageData& sd, double sigma,
                                                 const double* lambda, Eigen::VectorXd* wx,
                                                 Eigen::VectorXd* wu) const {
  const int nc = problem_.nc(k);
  const ConstMap lc(lambda + c_row_[k], nc);
  if (k >= 1) {
    *wx = sigma * sd.Lx;
    if (nc > 0) wx->noalias() += sd.Cx.transpose() * lc;
  }
  if (k < num_stages_ && problem_.nu(k) > 0) {
    *wu = sigma * sd.Lu;
    if (nc > 0) wu->noalias() += sd.Cu.transpose() * lc;
  }
}

void MultipleShootingNlp::AddDefectGradient(int k, const StageEval& base, const Eigen::VectorXd& wx,
                                            const Eigen::VectorXd& wu, StageEval* ep,
                                            const double* lambda, Eigen::VectorXd* out) const {
  StageEval& e = *ep;
  const StageData& sd = base.sd;
  int pos = 0;
  if (k < num_stages_) {
    const ConstMap ld(lambda + d_row_[k], e.defect.size());
    e.wn.noalias() = e.jd1.transpose() * ld;   // defect sensitivity to f(x_k, u_k)
    e.wn2.noalias() = e.jd0.transpose() * ld;  // … and to x_{k+1}
  }
  if (k >= 1) {
    const int ndx = problem_.state_space(k).ndx();
    e.w = wx;
    if (k < num_stages_) e.w.noalias() += sd.dynamics->Fx.transpose() * e.wn;
    out->segment(pos, ndx).noalias() = base.jint.transpose() * e.w;
    pos += ndx;
  }
  if (k < num_stages_) {
    const int nu = problem_.nu(k);
    if (nu > 0) {
      auto gu = out->segment(pos, nu);
      gu = wu;
      gu.noalias() += sd.dynamics->Fu.transpose() * e.wn;
      pos += nu;
    }
    const int ndn = static_cast<int>(e.defect.size());
    out->segment(pos, ndn).noalias() = e.jint_next.transpose() * e.wn2;
  }
}

bool MultipleShootingNlp::PerturbedLagrangianGradient(int k, const double* z, Perturbed which,
                                                      double sigma, const double* lambda,
                                                      Eigen::VectorXd* out) {
  StageEval& e = fd_[k];
  if (which == Perturbed::kNextKnot) {
    // Only the defect term depends on δ_{k+1}: the stage's models at (x_k, u_k) are main_[k]'s.
    // main_[k].wx, wu hold its cost and constraint terms (see HessianValues).
    if (!EvalDefect(k, z, main_[k].sd.dynamics->xnext, true, true, &e)) return false;
    AddDefectGradient(k, main_[k], main_[k].wx, main_[k].wu, &e, lambda, out);
    return out->allFinite();
  }
  // x_{k+1} (and x_k for a control) are z's: e holds them from ResetPerturbation().
  bool ok = EvalKnotAndModels(k, z, CostLevel::kGradient, which == Perturbed::kKnot, &e);
  if (k < num_stages_) ok = EvalDefect(k, z, e.sd.dynamics->xnext, true, false, &e) && ok;
  if (!ok) return false;
  CostConstraintGradient(k, e.sd, sigma, lambda, &e.wx, &e.wu);
  AddDefectGradient(k, e, e.wx, e.wu, &e, lambda, out);
  return out->allFinite();
}

void MultipleShootingNlp::ResetPerturbation(int k) {
  fd_[k].x = main_[k].x;
  fd_[k].jint = main_[k].jint;
  if (k < num_stages_) {
    fd_[k].x_next = main_[k].x_next;
    fd_[k].jint_next = main_[k].jint_next;
  }
}

void MultipleShootingNlp::GaussNewtonBlocks(double sigma, double* values) {
  for (int k = 0; k <= num_stages_; ++k) {
    if (hess_block_index_[k].empty()) continue;
    const StageEval& e = main_[k];
    Eigen::MatrixXd& h = h_local_[k];
    const int ndx = k >= 1 ? problem_.state_space(k).ndx() : 0;
    const int nu = k < num_stages_ ? problem_.nu(k) : 0;
    if (ndx > 0) h.topLeftCorner(ndx, ndx) = sigma * e.hdd;
    if (nu > 0) {
      h.bottomRightCorner(nu, nu) = sigma * e.sd.Luu;
      if (ndx > 0) {
        h.block(ndx, 0, nu, ndx) = sigma * e.hud;
        h.block(0, ndx, ndx, nu) = sigma * e.hud.transpose();
      }
    }
    AddLowerTriangle(h, hess_block_index_[k], values);
  }
}

bool MultipleShootingNlp::HessianValues(const double* z, double sigma, const double* lambda,
                                        double* values) {
  if (mode_ == HessianMode::kLimitedMemory) {
    throw std::logic_error("MultipleShootingNlp: no Hessian in limited-memory mode");
  }
  EvalScope scope(false, false);  // times the finite differences (counted by Ipopt)
  std::fill(values, values + hess_rows_.size(), 0.0);
  // Both modes read the stage evaluations at z (usually cached from the gradient call).
  if (!Update(z, true)) return false;
  if (mode_ == HessianMode::kGaussNewton) {
    GaussNewtonBlocks(sigma, values);
    return true;
  }
  // Central differences of the analytic gradient of each stage's Lagrangian term, with the lean
  // evaluation of only what that gradient reads.
  z_fd_ = ConstMap(z, n());
  for (int k = 0; k <= num_stages_; ++k) {
    const int first = LocalFirst(k), size = LocalSize(k);
    if (size == 0) continue;
    const int ndx = k >= 1 ? problem_.state_space(k).ndx() : 0;
    const int next_first = k < num_stages_ ? ndx + problem_.nu(k) : size;
    Eigen::MatrixXd& h = h_local_[k];
    for (int j = 0; j < size; ++j) {
      // Columns in order δ_k, u_k, δ_{k+1}: the control columns need x_k back at z.
      if (j == 0 || j == ndx) ResetPerturbation(k);
      if (j == next_first)
        CostConstraintGradient(k, main_[k].sd, sigma, lambda, &main_[k].wx, &main_[k].wu);
      const Perturbed which = j < ndx          ? Perturbed::kKnot
                              : j < next_first ? Perturbed::kControl
                                               : Perturbed::kNextKnot;
      const int idx = first + j;
      const double step = fd_step_ * std::max(1.0, std::abs(z[idx]));
      z_fd_[idx] = z[idx] + step;
      if (!PerturbedLagrangianGradient(k, z_fd_.data(), which, sigma, lambda, &g_plus_[k]))
        return false;
      z_fd_[idx] = z[idx] - step;
      if (!PerturbedLagrangianGradient(k, z_fd_.data(), which, sigma, lambda, &g_minus_[k]))
        return false;
      z_fd_[idx] = z[idx];
      h.col(j) = (g_plus_[k] - g_minus_[k]) / (2.0 * step);
    }
    AddLowerTriangle(h, hess_block_index_[k], values);
  }
  return true;
}

void MultipleShootingNlp::Controls(const double* z, Eigen::VectorXd* us) const {
  us->resize(problem_.nu_total());
  for (int k = 0; k < num_stages_; ++k) {
    us->segment(problem_.control_offset(k), problem_.nu(k)) =
        ConstMap(z + u_off_[k], problem_.nu(k));
  }
}

void MultipleShootingNlp::ScatterControls(const Eigen::VectorXd& us, double* z) const {
  for (int k = 0; k < num_stages_; ++k) {
    Eigen::Map<Eigen::VectorXd>(z + u_off_[k], problem_.nu(k)) =
        us.segment(problem_.control_offset(k), problem_.nu(k));
  }
}

void MultipleShootingNlp::Knots(const double* z, std::vector<Eigen::VectorXd>* xs) {
  xs->resize(num_stages_ + 1);
  (*xs)[0] = problem_.x0();
  for (int k = 1; k <= num_stages_; ++k) {
    const StateSpace& s = problem_.state_space(k);
    (*xs)[k].resize(s.nx());
    s.Integrate(ref_[k], ConstMap(z + dx_off_[k], s.ndx()), (*xs)[k]);
  }
}

void MultipleShootingNlp::SplitMultipliers(const Eigen::VectorXd& lambda,
                                           Eigen::VectorXd* constraint,
                                           Eigen::VectorXd* dynamics) const {
  constraint->resize(problem_.nc_total());
  int nd = 0;
  for (int k = 1; k <= num_stages_; ++k) nd += problem_.state_space(k).ndx();
  dynamics->resize(nd);
  int pos = 0;
  for (int k = 0; k <= num_stages_; ++k) {
    if (k < num_stages_) {
      const int ndn = problem_.state_space(k + 1).ndx();
      dynamics->segment(pos, ndn) = lambda.segment(d_row_[k], ndn);
      pos += ndn;
    }
    constraint->segment(problem_.constraint_offset(k), problem_.nc(k)) =
        lambda.segment(c_row_[k], problem_.nc(k));
  }
}

bool MultipleShootingNlp::JoinMultipliers(const Eigen::VectorXd& constraint,
                                          const Eigen::VectorXd& dynamics,
                                          Eigen::VectorXd* lambda) const {
  int nd = 0;
  for (int k = 1; k <= num_stages_; ++k) nd += problem_.state_space(k).ndx();
  if (constraint.size() != problem_.nc_total() || dynamics.size() != nd) return false;
  lambda->resize(m());
  int pos = 0;
  for (int k = 0; k <= num_stages_; ++k) {
    if (k < num_stages_) {
      const int ndn = problem_.state_space(k + 1).ndx();
      lambda->segment(d_row_[k], ndn) = dynamics.segment(pos, ndn);
      pos += ndn;
    }
    lambda->segment(c_row_[k], problem_.nc(k)) =
        constraint.segment(problem_.constraint_offset(k), problem_.nc(k));
  }
  return true;
}

// =============================================================================================
// Single shooting
SingleShootingNlp::SingleShootingNlp(const StagewiseProblem& problem, HessianMode mode,
                                     double fd_step)
    : NlpTranscription(mode),
      problem_(problem),
      fd_step_(fd_step),
      data_(CreateProblemData(problem)),
      fd_data_(CreateProblemData(problem)) {
  const int nu = problem.nu_total(), nc = problem.nc_total();
  z_lower_ = problem.StackedLowerBounds();
  z_upper_ = problem.StackedUpperBounds();
  g_lower_ = Eigen::VectorXd::Constant(nc, -kInf);
  g_upper_ = Eigen::VectorXd::Zero(nc);
  row_cols_.assign(nc, nu);
  for (int k = 0; k < problem.num_stages(); ++k) {
    for (int i = 0; i < problem.nc(k); ++i) {
      row_cols_[problem.constraint_offset(k) + i] = problem.control_offset(k) + problem.nu(k);
    }
  }
  for (int i = 0; i < nc; ++i) {
    for (int j = 0; j < row_cols_[i]; ++j) {
      jac_rows_.push_back(i);
      jac_cols_.push_back(j);
    }
  }
  if (mode != HessianMode::kLimitedMemory) AddHessianBlock(0, nu);
  u_cache_ = Eigen::VectorXd::Zero(nu);
  u_fd_ = Eigen::VectorXd::Zero(nu);
  g_plus_ = Eigen::VectorXd::Zero(nu);
  g_minus_ = Eigen::VectorXd::Zero(nu);
  lambda_ = Eigen::VectorXd::Zero(nc);
  h_ = Eigen::MatrixXd::Zero(nu, nu);
}

bool SingleShootingNlp::Update(const double* z, bool derivatives) {
  const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(n());
  if (!cache_ok_ || std::memcmp(z, u_cache_.data(), bytes) != 0) {
    std::memcpy(u_cache_.data(), z, bytes);
    cache_ok_ = true;
    have_values_ = have_derivatives_ = false;
  }
  if (derivatives ? have_derivatives_ : have_values_) return last_ok_;
  EvalScope scope(!have_values_, derivatives);  // values at z are counted once
  const double cost = Evaluate(problem_, u_cache_, &data_, derivatives, derivatives);
  bool ok = std::isfinite(cost) && data_.constraints.allFinite();
  if (derivatives) ok = ok && data_.gradient.allFinite() && data_.constraint_jacobian.allFinite();
  have_values_ = true;
  have_derivatives_ = derivatives;
  last_ok_ = ok;
  return ok;
}

bool SingleShootingNlp::Objective(const double* z, double* f) {
  if (!Update(z, false)) return false;
  *f = data_.cost;
  return true;
}

bool SingleShootingNlp::Gradient(const double* z, double* grad) {
  if (!Update(z, true)) return false;
  Eigen::Map<Eigen::VectorXd>(grad, n()) = data_.gradient;
  return true;
}

bool SingleShootingNlp::Constraints(const double* z, double* g) {
  if (!Update(z, false)) return false;
  Eigen::Map<Eigen::VectorXd>(g, m()) = data_.constraints;
  return true;
}

bool SingleShootingNlp::JacobianValues(const double* z, double* values) {
  if (!Update(z, true)) return false;
  std::size_t p = 0;
  for (int i = 0; i < m(); ++i) {
    for (int j = 0; j < row_cols_[i]; ++j) values[p++] = data_.constraint_jacobian(i, j);
  }
  return true;
}

bool SingleShootingNlp::LagrangianGradient(const Eigen::VectorXd& u, double sigma,
                                           const Eigen::VectorXd& lambda, Eigen::VectorXd* out) {
  const double cost = Evaluate(problem_, u, &fd_data_, true, true);
  if (!std::isfinite(cost)) return false;
  *out = sigma * fd_data_.gradient;
  if (m() > 0) out->noalias() += fd_data_.constraint_jacobian.transpose() * lambda;
  return out->allFinite();
}

bool SingleShootingNlp::HessianValues(const double* z, double sigma, const double* lambda,
                                      double* values) {
  if (mode_ == HessianMode::kLimitedMemory) {
    throw std::logic_error("SingleShootingNlp: no Hessian in limited-memory mode");
  }
  EvalScope scope(false, false);  // times the finite differences (counted by Ipopt)
  const int nu = n();
  if (mode_ == HessianMode::kGaussNewton) {
    if (!Update(z, true)) return false;
    h_ = sigma * data_.hessian_gn;
  } else {
    lambda_ = ConstMap(lambda, m());
    u_fd_ = ConstMap(z, nu);
    for (int j = 0; j < nu; ++j) {
      const double step = fd_step_ * std::max(1.0, std::abs(z[j]));
      u_fd_[j] = z[j] + step;
      if (!LagrangianGradient(u_fd_, sigma, lambda_, &g_plus_)) return false;
      u_fd_[j] = z[j] - step;
      if (!LagrangianGradient(u_fd_, sigma, lambda_, &g_minus_)) return false;
      u_fd_[j] = z[j];
      h_.col(j) = (g_plus_ - g_minus_) / (2.0 * step);
    }
  }
  int p = 0;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j <= i; ++j) values[p++] = 0.5 * (h_(i, j) + h_(j, i));
  }
  return true;
}

void SingleShootingNlp::Controls(const double* z, Eigen::VectorXd* us) const {
  *us = ConstMap(z, n());
}

void SingleShootingNlp::ScatterControls(const Eigen::VectorXd& us, double* z) const {
  Eigen::Map<Eigen::VectorXd>(z, n()) = us;
}

void SingleShootingNlp::Knots(const double* z, std::vector<Eigen::VectorXd>* xs) {
  Rollout(problem_, ConstMap(z, n()), &fd_data_);
  *xs = fd_data_.xs;
}

void SingleShootingNlp::SplitMultipliers(const Eigen::VectorXd& lambda, Eigen::VectorXd* constraint,
                                         Eigen::VectorXd* dynamics) const {
  *constraint = lambda;
  dynamics->resize(0);
}

bool SingleShootingNlp::JoinMultipliers(const Eigen::VectorXd& constraint, const Eigen::VectorXd&,
                                        Eigen::VectorXd* lambda) const {
  if (constraint.size() != m()) return false;
  *lambda = constraint;
  return true;
}

}  // namespace spatialchain::internal
