#include "alddp_box_qp.h"

#include <algorithm>
#include <cmath>

namespace spatialchain::internal {

bool CholeskyInPlace(Eigen::Ref<Eigen::MatrixXd> a, int n) {
  for (int j = 0; j < n; ++j) {
    double d = a(j, j);
    for (int k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double ljj = std::sqrt(d);
    a(j, j) = ljj;
    for (int i = j + 1; i < n; ++i) {
      double s = a(i, j);
      for (int k = 0; k < j; ++k) s -= a(i, k) * a(j, k);
      a(i, j) = s / ljj;
    }
  }
  return true;
}

void CholeskySolveInPlace(const Eigen::Ref<const Eigen::MatrixXd>& l, int n,
                          Eigen::Ref<Eigen::VectorXd> b) {
  for (int i = 0; i < n; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= l(i, k) * b[k];
    b[i] = s / l(i, i);
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k < n; ++k) s -= l(k, i) * b[k];
    b[i] = s / l(i, i);
  }
}

BoxQpWorkspace::BoxQpWorkspace(int n)
    : n_max(n),
      chol(Eigen::MatrixXd::Zero(n, n)),
      grad(Eigen::VectorXd::Zero(n)),
      search(Eigen::VectorXd::Zero(n)),
      xc(Eigen::VectorXd::Zero(n)),
      rhs(Eigen::VectorXd::Zero(n)),
      free_index(Eigen::VectorXi::Zero(n)),
      clamped(Eigen::VectorXi::Zero(n)),
      old_clamped(Eigen::VectorXi::Zero(n)) {}

namespace {

// ½ xᵀHx + gᵀx without temporaries.
double Value(const Eigen::Ref<const Eigen::MatrixXd>& h, const Eigen::Ref<const Eigen::VectorXd>& g,
             const Eigen::Ref<const Eigen::VectorXd>& x) {
  const int n = static_cast<int>(x.size());
  double v = 0.0;
  for (int j = 0; j < n; ++j) {
    double hx = 0.0;
    for (int i = 0; i < n; ++i) hx += h(j, i) * x[i];
    v += x[j] * (g[j] + 0.5 * hx);
  }
  return v;
}

// Gathers H_ff into the factor storage and factorises it.
bool FactorFree(const Eigen::Ref<const Eigen::MatrixXd>& h, BoxQpWorkspace* ws) {
  const int nf = ws->num_free;
  for (int a = 0; a < nf; ++a) {
    for (int b = 0; b <= a; ++b) ws->chol(a, b) = h(ws->free_index[a], ws->free_index[b]);
  }
  return CholeskyInPlace(ws->chol, nf);
}

}  // namespace

BoxQpStatus SolveBoxQp(const Eigen::Ref<const Eigen::MatrixXd>& h,
                       const Eigen::Ref<const Eigen::VectorXd>& g,
                       const Eigen::Ref<const Eigen::VectorXd>& lo,
                       const Eigen::Ref<const Eigen::VectorXd>& hi, Eigen::Ref<Eigen::VectorXd> x,
                       BoxQpWorkspace* ws, int max_iterations) {
  constexpr double kMinGrad = 1e-13;
  constexpr double kMinRelImprove = 1e-15;
  constexpr double kArmijo = 0.1;
  constexpr double kStepDecrease = 0.6;
  constexpr double kMinStep = 1e-22;
  const int n = static_cast<int>(x.size());
  ws->iterations = 0;
  ws->num_free = 0;
  if (n == 0) return BoxQpStatus::kConverged;
  for (int i = 0; i < n; ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);

  // One variable (every spatial-chain stage): the exact clamped minimiser.
  if (n == 1) {
    if (!(h(0, 0) > 0.0)) return BoxQpStatus::kNotPositiveDefinite;
    const double xu = -g[0] / h(0, 0);
    x[0] = std::clamp(xu, lo[0], hi[0]);
    ws->chol(0, 0) = std::sqrt(h(0, 0));
    if (x[0] == xu || (lo[0] < xu && xu < hi[0])) {
      ws->num_free = 1;
      ws->free_index[0] = 0;
      return BoxQpStatus::kConverged;
    }
    return BoxQpStatus::kAllClamped;
  }

  auto grad = ws->grad.head(n);
  auto search = ws->search.head(n);
  auto xc = ws->xc.head(n);
  auto clamped = ws->clamped.head(n);
  auto old_clamped = ws->old_clamped.head(n);
  clamped.setZero();
  double value = Value(h, g, x);
  double old_value = 0.0;
  BoxQpStatus status = BoxQpStatus::kMaxIterations;
  for (int iter = 0; iter < max_iterations; ++iter) {
    ws->iterations = iter + 1;
    if (iter > 0 && (old_value - value) < kMinRelImprove * std::abs(old_value)) {
      status = BoxQpStatus::kSmallImprovement;
      break;
    }
    old_value = value;
    grad = g;
    grad.noalias() += h * x;
    old_clamped = clamped;
    int nf = 0;
    for (int i = 0; i < n; ++i) {
      clamped[i] = (x[i] == lo[i] && grad[i] > 0.0) || (x[i] == hi[i] && grad[i] < 0.0);
      if (!clamped[i]) ws->free_index[nf++] = i;
    }
    const bool changed = iter == 0 || ws->num_free != nf || clamped != old_clamped;
    ws->num_free = nf;
    if (nf == 0) {
      status = BoxQpStatus::kAllClamped;
      break;
    }
    if (changed && !FactorFree(h, ws)) {
      ws->num_free = 0;
      return BoxQpStatus::kNotPositiveDefinite;
    }
    double gnorm2 = 0.0;
    for (int a = 0; a < nf; ++a) gnorm2 += grad[ws->free_index[a]] * grad[ws->free_index[a]];
    if (std::sqrt(gnorm2) < kMinGrad * (1.0 + g.lpNorm<Eigen::Infinity>())) {
      status = BoxQpStatus::kConverged;
      break;
    }
    // Newton step on the free subspace with the clamped variables held: solve
    // H_ff (x_f + s_f) = -(g_f + H_fc x_c).
    auto rhs = ws->rhs.head(nf);
    for (int a = 0; a < nf; ++a) {
      const int i = ws->free_index[a];
      double r = g[i];
      for (int j = 0; j < n; ++j) {
        if (clamped[j]) r += h(i, j) * x[j];
      }
      rhs[a] = -r;
    }
    CholeskySolveInPlace(ws->chol, nf, ws->rhs);
    search.setZero();
    for (int a = 0; a < nf; ++a) search[ws->free_index[a]] = rhs[a] - x[ws->free_index[a]];
    const double sdotg = search.dot(grad);
    if (!(sdotg < 0.0)) {
      status = BoxQpStatus::kNoDescent;
      break;
    }
    // Projected Armijo line search.
    double step = 1.0;
    double vc = 0.0;
    bool ok = true;
    for (;;) {
      for (int i = 0; i < n; ++i) xc[i] = std::clamp(x[i] + step * search[i], lo[i], hi[i]);
      vc = Value(h, g, xc);
      if ((vc - old_value) / (step * sdotg) >= kArmijo) break;
      step *= kStepDecrease;
      if (step < kMinStep) {
        ok = false;
        break;
      }
    }
    if (!ok) {
      status = BoxQpStatus::kLineSearchFailed;
      break;
    }
    x = xc;
    value = vc;
  }
  return status;
}

}  // namespace spatialchain::internal
