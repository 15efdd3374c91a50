#include "alddp_polish.h"

#include <algorithm>
#include <cmath>

#include "alddp_box_qp.h"

namespace spatialchain::internal {

PolishWorkspace::PolishWorkspace(const StagewiseProblem& p) : nt_(p.nu_total()), nc_(p.nc_total()) {
  const int n = p.num_stages();
  int ndx_max = 0;
  for (int k = 0; k <= n; ++k) {
    const int ndx = p.state_space(k).ndx();
    ndx_max = std::max(ndx_max, ndx);
    sens_.push_back(Eigen::MatrixXd::Zero(ndx, nt_));
  }
  tmp_ = Eigen::MatrixXd::Zero(ndx_max, nt_);
  H_ = Eigen::MatrixXd::Zero(nt_, nt_);
  J_ = Eigen::MatrixXd::Zero(nc_, nt_);
  B_ = Eigen::MatrixXd::Zero(nt_, nt_);
  gl_old_ = Eigen::VectorXd::Zero(nt_);
  step_ = Eigen::VectorXd::Zero(nt_);
  y_sharp_ = Eigen::VectorXd::Zero(nt_);
  g_ = Eigen::VectorXd::Zero(nt_);
  hff_ = Eigen::MatrixXd::Zero(nt_, nt_);
  // At most nt rows of a working set are independent: the kept rows' buffers are nt wide,
  // whatever the number of rows (thousands in a closed loop's padded problem).
  y_ = Eigen::MatrixXd::Zero(nt_, nt_);
  s_ = Eigen::MatrixXd::Zero(nt_, nt_);
  ls_ = Eigen::MatrixXd::Zero(nt_, nt_);
  kept_ = Eigen::VectorXi::Zero(nt_);
  vf_ = Eigen::VectorXd::Zero(nt_);
  vm_ = Eigen::VectorXd::Zero(nt_);
  free_ = Eigen::VectorXi::Zero(nt_);
  rows_ = Eigen::VectorXi::Zero(nc_);
  fixed = Eigen::VectorXi::Zero(nt_);
  active_row = Eigen::VectorXi::Zero(nc_);
  delta = Eigen::VectorXd::Zero(nt_);
  row_multiplier = Eigen::VectorXd::Zero(nc_);
  lagrangian_gradient = Eigen::VectorXd::Zero(nt_);
  backup_us = Eigen::VectorXd::Zero(nt_);
}

namespace {

// One knot's share of the condensed derivatives, with the tangent size ND fixed where known
// (pose knots): the inner dimension of every product below is ND, so fixed-size maps give
// unrolled coefficient loops instead of Eigen's general (packing) matrix product.
template <int ND>
void CondenseKnot(const StageData& sd, int ndx, int m, int nu, int nck, int r0, bool has_control,
                  const Eigen::MatrixXd& sens, Eigen::MatrixXd* tmp, Eigen::MatrixXd* H,
                  Eigen::VectorXd* g, Eigen::MatrixXd* J) {
  using Eigen::Map;
  using Mat = Eigen::Matrix<double, ND, Eigen::Dynamic>;
  Map<const Mat> s(sens.data(), ndx, m);  // leftCols(m) of a column-major ndx x nt matrix
  Map<Mat> t(tmp->data(), ndx, m);
  Map<const Eigen::Matrix<double, ND, ND>> lxx(sd.Lxx.data(), ndx, ndx);
  Map<const Eigen::Matrix<double, ND, 1>> lx(sd.Lx.data(), ndx);
  if (m > 0) {
    g->head(m).noalias() += s.transpose() * lx;
    t.noalias() = lxx.lazyProduct(s);
    // H is symmetric: the lower triangle only, mirrored by the caller.
    for (int j = 0; j < m; ++j) {
      for (int i = j; i < m; ++i) (*H)(i, j) += s.col(i).dot(t.col(j));
    }
    if (nck > 0) {
      for (int r = 0; r < nck; ++r) {
        for (int j = 0; j < m; ++j) {
          double v = 0.0;
          for (int a = 0; a < ndx; ++a) v += sd.Cx(r, a) * s(a, j);
          (*J)(r0 + r, j) = v;
        }
      }
    }
  }
  if (has_control) {
    g->segment(m, nu) += sd.Lu;
    for (int j = 0; j < nu; ++j) {
      for (int i = j; i < nu; ++i) (*H)(m + i, m + j) += sd.Luu(i, j);
    }
    for (int i = 0; i < nu; ++i) {
      for (int j = 0; j < m; ++j) {
        double v = 0.0;
        for (int a = 0; a < ndx; ++a) v += sd.Lux(i, a) * s(a, j);
        (*H)(m + i, j) += v;
      }
    }
    if (nck > 0) J->block(r0, m, nck, nu) = sd.Cu;
  }
}

}  // namespace

void PolishWorkspace::Condense(const StagewiseProblem& p, const ProblemData& d) {
  const int n = p.num_stages();
  // dx_{k+1}/dU = Fx dx_k/dU + Fu e_k; x_k depends on the first off_k controls only, the other
  // columns stay zero from construction.
  for (int k = 0; k < n; ++k) {
    const DynamicsData& dd = *d.stages[k].dynamics;
    const int off = p.control_offset(k), nu = p.nu(k);
    if (off > 0) {
      if (dd.Fx.rows() == 6 && dd.Fx.cols() == 6) {
        Eigen::Map<const Eigen::Matrix<double, 6, 6>> fx(dd.Fx.data());
        Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic>> a(sens_[k].data(), 6, off);
        Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic>> b(sens_[k + 1].data(), 6, off);
        b.noalias() = fx.lazyProduct(a);
      } else {
        sens_[k + 1].leftCols(off) = dd.Fx.lazyProduct(sens_[k].leftCols(off));
      }
    }
    sens_[k + 1].middleCols(off, nu) = dd.Fu;
  }
  g_.setZero();
  H_.setZero();
  for (int k = 0; k <= n; ++k) {
    const StageData& sd = d.stages[k];
    const int m = k < n ? p.control_offset(k) : nt_;
    const int ndx = p.state_space(k).ndx();
    const int nu = k < n ? p.nu(k) : 0;
    if (ndx == 6) {
      CondenseKnot<6>(sd, ndx, m, nu, p.nc(k), p.constraint_offset(k), k < n, sens_[k], &tmp_, &H_,
                      &g_, &J_);
    } else {
      CondenseKnot<Eigen::Dynamic>(sd, ndx, m, nu, p.nc(k), p.constraint_offset(k), k < n, sens_[k],
                                   &tmp_, &H_, &g_, &J_);
    }
  }
  for (int j = 0; j < nt_; ++j) {
    for (int i = j + 1; i < nt_; ++i) H_(j, i) = H_(i, j);
  }
}

bool PolishWorkspace::SolveStep(const Eigen::VectorXd& c, double shift) {
  int nf = 0, m = 0;
  for (int j = 0; j < nt_; ++j) {
    if (!fixed[j]) free_[nf++] = j;
  }
  for (int i = 0; i < nc_; ++i) {
    if (active_row[i]) rows_[m++] = i;
  }
  // The most violated rows first: they are the ones kept when the working set is degenerate.
  std::sort(rows_.data(), rows_.data() + m, [&](int a, int b) { return c[a] > c[b]; });
  delta.setZero();
  row_multiplier.setZero();
  for (int a = 0; a < nf; ++a) {
    for (int b = 0; b <= a; ++b) hff_(a, b) = H_(free_[a], free_[b]) + B_(free_[a], free_[b]);
    hff_(a, a) += shift;
  }
  if (!CholeskyInPlace(hff_, nf)) return false;
  // vf = H_ff⁻¹ g_f, Y = H_ff⁻¹ J_Afᵀ, S = J_Af Y.
  for (int a = 0; a < nf; ++a) vf_[a] = g_[free_[a]];
  CholeskySolveInPlace(hff_, nf, vf_);
  const int kept = KeepIndependentRows(c, nf, m);
  if (kept < m) return SolveStep(c, shift);  // afresh on the independent rows
  // Y = H_ff⁻¹ J_Afᵀ, S = J_Af Y (lower triangle in s_) and vm = c_A − J_Af vf are in place.
  if (!CholeskyInPlace(s_, m)) return false;
  CholeskySolveInPlace(s_, m, vm_);
  for (int r = 0; r < m; ++r) row_multiplier[kept_[r]] = vm_[r];
  for (int a = 0; a < nf; ++a) {
    double v = vf_[a];
    for (int r = 0; r < m; ++r) v += y_(a, r) * vm_[r];
    delta[free_[a]] = -v;
  }
  return true;
}

int PolishWorkspace::KeepIndependentRows(const Eigen::VectorXd& c, int nf, int m) {
  // Row by row (most violated first), a row-wise Cholesky of S = J_Af H_ff⁻¹ J_Afᵀ: a row whose
  // pivot vanishes depends on the rows kept before it (e.g. more collision rows at a board than
  // free controls) and leaves the working set. Kept row q has y_.col(q), s_.row(q), ls_.row(q).
  int kept = 0;
  for (int r = 0; r < m; ++r) {
    const int row = rows_[r];
    if (kept == nf) {  // nf rows span every direction already
      active_row[row] = 0;
      continue;
    }
    auto y = y_.col(kept);
    for (int a = 0; a < nf; ++a) y[a] = J_(row, free_[a]);
    CholeskySolveInPlace(hff_, nf, y);
    for (int q = 0; q <= kept; ++q) {
      double v = 0.0;
      for (int a = 0; a < nf; ++a) v += J_(row, free_[a]) * y_(a, q);
      s_(kept, q) = v;
    }
    for (int q = 0; q < kept; ++q) {
      double v = s_(kept, q);
      for (int t = 0; t < q; ++t) v -= ls_(kept, t) * ls_(q, t);
      ls_(kept, q) = v / ls_(q, q);
    }
    double d = s_(kept, kept);
    for (int t = 0; t < kept; ++t) d -= ls_(kept, t) * ls_(kept, t);
    if (!(d > 1e-9 * s_(kept, kept) && std::isfinite(d))) {
      active_row[row] = 0;
      continue;
    }
    ls_(kept, kept) = std::sqrt(d);
    double jv = 0.0;
    for (int a = 0; a < nf; ++a) jv += J_(row, free_[a]) * vf_[a];
    vm_[kept] = c[row] - jv;
    kept_[kept++] = row;
  }
  return kept;
}

void PolishWorkspace::RememberPoint(const Eigen::VectorXd& step) {
  gl_old_ = g_;
  gl_old_.noalias() += J_.transpose() * row_multiplier;
  step_ = step;
}

void PolishWorkspace::UpdateCurvature() {
  const double ss = step_.squaredNorm();
  if (!(ss > 0.0)) return;
  // y# = ∇L(U⁺, λ⁺) − ∇L(U, λ⁺) − H_GN(U⁺) s, r = y# − B s.
  y_sharp_ = g_;
  y_sharp_.noalias() += J_.transpose() * row_multiplier;
  y_sharp_ -= gl_old_;
  y_sharp_.noalias() -= H_ * step_;
  y_sharp_.noalias() -= B_ * step_;
  // PSB: B += (r sᵀ + s rᵀ)/sᵀs − (rᵀs) s sᵀ/(sᵀs)², written out (no temporaries).
  const double rs = y_sharp_.dot(step_);
  const double c = rs / (ss * ss);
  for (int j = 0; j < nt_; ++j) {
    for (int i = 0; i < nt_; ++i) {
      B_(i, j) += (y_sharp_[i] * step_[j] + step_[i] * y_sharp_[j]) / ss - c * step_[i] * step_[j];
    }
  }
}

void PolishWorkspace::LagrangianGradient() {
  lagrangian_gradient = g_;
  lagrangian_gradient.noalias() += J_.transpose() * row_multiplier;
}

}  // namespace spatialchain::internal
