#include "spatialchain/formulation/time_domain_dynamics.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace spatialchain {
namespace {

Eigen::Matrix2d Rot(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}
// d R(a) / da.
Eigen::Matrix2d RotPrime(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix2d r;
  r << -s, -c, c, -s;
  return r;
}

// sinc(φ) = sin φ / φ, cosc(φ) = (1 − cos φ)/φ and their derivatives.
void SincCosc(double phi, double* sc, double* cc, double* dsc, double* dcc) {
  if (std::abs(phi) < 1e-3) {
    const double p2 = phi * phi;
    *sc = 1.0 - p2 / 6.0 + p2 * p2 / 120.0;
    *cc = phi / 2.0 - phi * p2 / 24.0 + phi * p2 * p2 / 720.0;
    *dsc = -phi / 3.0 + phi * p2 / 30.0;
    *dcc = 0.5 - p2 / 8.0 + p2 * p2 / 144.0;
    return;
  }
  const double s = std::sin(phi), c = std::cos(phi);
  *sc = s / phi;
  *cc = (1.0 - c) / phi;
  *dsc = (phi * c - s) / (phi * phi);
  *dcc = (phi * s - (1.0 - c)) / (phi * phi);
}

}  // namespace

const char* TimeIntegratorName(TimeIntegrator integrator) {
  return integrator == TimeIntegrator::kExact ? "exact" : "rk4";
}

BaseArmPropagation::BaseArmPropagation(int num_joints, double dt, TimeIntegrator integrator,
                                       int num_extra)
    : DynamicsModel(std::make_shared<EuclideanSpace>(3 + num_joints),
                    std::make_shared<EuclideanSpace>(3 + num_joints), 3 + num_joints + num_extra),
      nj_(num_joints),
      dt_(dt),
      integrator_(integrator) {
  if (num_joints < 0 || num_extra < 0) {
    throw std::invalid_argument("BaseArmPropagation: num_joints and num_extra must be >= 0, got " +
                                std::to_string(num_joints) + ", " + std::to_string(num_extra));
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("BaseArmPropagation: dt must be finite and > 0, got " +
                                std::to_string(dt));
  }
}

void BaseArmPropagation::BaseStep(double yaw, double w, const Eigen::Vector2d& v,
                                  Eigen::Vector2d* dp, Eigen::Vector2d* dp_dyaw,
                                  Eigen::Vector2d* dp_dw, Eigen::Matrix2d* dp_dv) const {
  const double h = dt_;
  if (integrator_ == TimeIntegrator::kExact) {
    double sc, cc, dsc, dcc;
    SincCosc(w * h, &sc, &cc, &dsc, &dcc);
    Eigen::Matrix2d m, dm;
    m << sc, -cc, cc, sc;
    dm << dsc, -dcc, dcc, dsc;
    const Eigen::Matrix2d r = Rot(yaw);
    *dp_dv = h * r * m;
    *dp = *dp_dv * v;
    if (dp_dyaw) *dp_dyaw = h * RotPrime(yaw) * m * v;
    if (dp_dw) *dp_dw = h * h * r * dm * v;
    return;
  }
  const double a1 = yaw + 0.5 * w * h, a2 = yaw + w * h;
  *dp_dv = h / 6.0 * (Rot(yaw) + 4.0 * Rot(a1) + Rot(a2));
  *dp = *dp_dv * v;
  if (dp_dyaw) *dp_dyaw = h / 6.0 * (RotPrime(yaw) + 4.0 * RotPrime(a1) + RotPrime(a2)) * v;
  if (dp_dw) *dp_dw = h / 6.0 * (2.0 * h * RotPrime(a1) + h * RotPrime(a2)) * v;
}

void BaseArmPropagation::Calc(DynamicsData* data, const ConstVectorRef& x,
                              const ConstVectorRef& u) const {
  Eigen::Vector2d dp;
  Eigen::Matrix2d dp_dv;
  BaseStep(x[2], u[2], u.head<2>(), &dp, nullptr, nullptr, &dp_dv);
  data->xnext.head<2>() = x.head<2>() + dp;
  data->xnext[2] = x[2] + u[2] * dt_;
  data->xnext.tail(nj_) = x.tail(nj_) + dt_ * u.segment(3, nj_);
}

void BaseArmPropagation::CalcDiff(DynamicsData* data, const ConstVectorRef& x,
                                  const ConstVectorRef& u) const {
  Eigen::Vector2d dp, dp_dyaw, dp_dw;
  Eigen::Matrix2d dp_dv;
  BaseStep(x[2], u[2], u.head<2>(), &dp, &dp_dyaw, &dp_dw, &dp_dv);
  data->Fx.setIdentity();
  data->Fx.block<2, 1>(0, 2) = dp_dyaw;
  data->Fu.setZero();
  data->Fu.block<2, 2>(0, 0) = dp_dv;
  data->Fu.block<2, 1>(0, 2) = dp_dw;
  data->Fu(2, 2) = dt_;
  for (int i = 0; i < nj_; ++i) data->Fu(3 + i, 3 + i) = dt_;
}

}  // namespace spatialchain
