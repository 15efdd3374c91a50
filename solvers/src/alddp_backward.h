// One stage of the iLQR backward pass, with compile-time sizes where they are known.
//
// Private to solvers/. All operands are mapped onto preallocated storage, so neither the
// fixed-size instances (pose chains: ndx 6, nu 1..3) nor the dynamic fallback touch the heap.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "alddp_box_qp.h"

namespace spatialchain::internal {

// Buffers of one stage of the backward pass (sizes fixed at workspace creation).
struct BackwardStageData {
  Eigen::VectorXd Qx, Qu;
  Eigen::MatrixXd Qxx, Quu, Qux, Quu_reg;
  Eigen::MatrixXd VxxFx, VxxFu;  // ndx_next x ndx / ndx_next x nu
  Eigen::MatrixXd QuuK;          // nu x ndx
  Eigen::VectorXd tmp_u;         // nu
  Eigen::VectorXd dlo, dhi;      // box of δu
  Eigen::VectorXd kff;           // feedforward δu (nu); input: warm start of the box-QP
  Eigen::MatrixXd K;             // feedback gain (nu x ndx)
  Eigen::VectorXd Vx;            // value gradient at the stage's knot
  Eigen::MatrixXd Vxx;           // value Hessian at the stage's knot
};

enum class BackwardStatus { kOk, kNotPositiveDefinite, kNonFinite };

// Inputs of one stage: cost derivatives (tangent space, AL terms included), propagation
// Jacobians, the next knot's value function, the δu box, the regularisation.
struct BackwardStageInput {
  const Eigen::VectorXd* Lx;
  const Eigen::VectorXd* Lu;
  const Eigen::MatrixXd* Lxx;
  const Eigen::MatrixXd* Luu;
  const Eigen::MatrixXd* Lux;
  const Eigen::MatrixXd* Fx;
  const Eigen::MatrixXd* Fu;
  const Eigen::VectorXd* Vx_next;
  const Eigen::MatrixXd* Vxx_next;
  double mu;
};

template <int ND, int NDN, int NU>
BackwardStatus BackwardStage(const BackwardStageInput& in, BackwardStageData* s, BoxQpWorkspace* qp,
                             Eigen::VectorXd* col, double* dv1, double* dv2) {
  using Eigen::Map;
  using Eigen::Matrix;
  const int nd = static_cast<int>(in.Fx->cols());
  const int ndn = static_cast<int>(in.Fx->rows());
  const int nu = static_cast<int>(in.Fu->cols());
  Map<const Matrix<double, NDN, ND>> fx(in.Fx->data(), ndn, nd);
  Map<const Matrix<double, NDN, NU>> fu(in.Fu->data(), ndn, nu);
  Map<const Matrix<double, NDN, 1>> vx1(in.Vx_next->data(), ndn);
  Map<const Matrix<double, NDN, NDN>> vxx1(in.Vxx_next->data(), ndn, ndn);
  Map<const Matrix<double, ND, 1>> lx(in.Lx->data(), nd);
  Map<const Matrix<double, NU, 1>> lu(in.Lu->data(), nu);
  Map<const Matrix<double, ND, ND>> lxx(in.Lxx->data(), nd, nd);
  Map<const Matrix<double, NU, NU>> luu(in.Luu->data(), nu, nu);
  Map<const Matrix<double, NU, ND>> lux(in.Lux->data(), nu, nd);

  Map<Matrix<double, ND, 1>> qx(s->Qx.data(), nd);
  Map<Matrix<double, NU, 1>> qu(s->Qu.data(), nu);
  Map<Matrix<double, ND, ND>> qxx(s->Qxx.data(), nd, nd);
  Map<Matrix<double, NU, NU>> quu(s->Quu.data(), nu, nu);
  Map<Matrix<double, NU, ND>> qux(s->Qux.data(), nu, nd);
  Map<Matrix<double, NDN, ND>> vf(s->VxxFx.data(), ndn, nd);
  Map<Matrix<double, NDN, NU>> vfu(s->VxxFu.data(), ndn, nu);
  Map<Matrix<double, NU, 1>> kff(s->kff.data(), nu);
  Map<Matrix<double, NU, ND>> gain(s->K.data(), nu, nd);
  Map<Matrix<double, NU, 1>> tmp(s->tmp_u.data(), nu);
  Map<Matrix<double, NU, ND>> quuk(s->QuuK.data(), nu, nd);
  Map<Matrix<double, ND, 1>> vx(s->Vx.data(), nd);
  Map<Matrix<double, ND, ND>> vxx(s->Vxx.data(), nd, nd);

  qx.noalias() = lx + fx.transpose() * vx1;
  vf.noalias() = vxx1 * fx;
  qxx.noalias() = lxx + fx.transpose() * vf;
  if (nu == 0) {
    vx = qx;
    vxx = qxx;
  } else {
    qu.noalias() = lu + fu.transpose() * vx1;
    vfu.noalias() = vxx1 * fu;
    quu.noalias() = luu + fu.transpose() * vfu;
    qux.noalias() = lux + fu.transpose() * vf;
    if (!quu.allFinite() || !qux.allFinite() || !qu.allFinite()) return BackwardStatus::kNonFinite;

    if (NU == 1 || nu == 1) {
      // Scalar control: the exact clamped minimiser; a clamped control gets no feedback.
      const double h = quu(0, 0) + in.mu;
      if (!(h > 0.0)) return BackwardStatus::kNotPositiveDefinite;
      const double ku = -qu(0) / h;
      const double kc = std::clamp(ku, s->dlo[0], s->dhi[0]);
      kff(0) = kc;
      if (kc == ku) {
        gain = -qux / h;
      } else {
        gain.setZero();
      }
    } else {
      Map<Matrix<double, NU, NU>> quu_reg(s->Quu_reg.data(), nu, nu);
      quu_reg = quu;
      quu_reg.diagonal().array() += in.mu;
      const BoxQpStatus st = SolveBoxQp(s->Quu_reg, s->Qu, s->dlo, s->dhi, s->kff, qp);
      if (!BoxQpSucceeded(st)) return BackwardStatus::kNotPositiveDefinite;
      // K_f = −H_ff⁻¹ Qux_f on the free rows; clamped rows keep zero gain.
      gain.setZero();
      const int nf = qp->num_free;
      for (int j = 0; j < nd; ++j) {
        for (int a = 0; a < nf; ++a) (*col)[a] = -qux(qp->free_index[a], j);
        CholeskySolveInPlace(qp->chol, nf, *col);
        for (int a = 0; a < nf; ++a) gain(qp->free_index[a], j) = (*col)[a];
      }
    }
    // Value function for any k, K (Tassa, Erez & Todorov 2012, eq. 11).
    tmp.noalias() = quu * kff;
    *dv1 += kff.dot(qu);
    *dv2 += 0.5 * kff.dot(tmp);
    vx.noalias() = qx + gain.transpose() * tmp;
    vx.noalias() += gain.transpose() * qu;
    vx.noalias() += qux.transpose() * kff;
    quuk.noalias() = quu * gain;
    vxx.noalias() = qxx + gain.transpose() * quuk;
    vxx.noalias() += gain.transpose() * qux;
    vxx.noalias() += qux.transpose() * gain;
  }
  for (int i = 0; i < nd; ++i) {
    for (int j = 0; j < i; ++j) {
      const double v = 0.5 * (vxx(i, j) + vxx(j, i));
      vxx(i, j) = v;
      vxx(j, i) = v;
    }
  }
  return BackwardStatus::kOk;
}

// Picks a fixed-size instance for the shapes of pose chains, the dynamic one otherwise.
inline BackwardStatus BackwardStageDispatch(const BackwardStageInput& in, BackwardStageData* s,
                                            BoxQpWorkspace* qp, Eigen::VectorXd* col, double* dv1,
                                            double* dv2) {
  constexpr int D = Eigen::Dynamic;
  const auto nd = in.Fx->cols(), ndn = in.Fx->rows(), nu = in.Fu->cols();
  if (nd == 6 && ndn == 6) {
    if (nu == 1) return BackwardStage<6, 6, 1>(in, s, qp, col, dv1, dv2);
    if (nu == 2) return BackwardStage<6, 6, 2>(in, s, qp, col, dv1, dv2);
    if (nu == 3) return BackwardStage<6, 6, 3>(in, s, qp, col, dv1, dv2);
    return BackwardStage<6, 6, D>(in, s, qp, col, dv1, dv2);
  }
  return BackwardStage<D, D, D>(in, s, qp, col, dv1, dv2);
}

}  // namespace spatialchain::internal
