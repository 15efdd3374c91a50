#include "spatialchain/sos/support.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace spatialchain {

double PlacedSupport(const PlacedShape& placed, const Eigen::Vector3d& u_body,
                     Eigen::Vector3d* argmax_body) {
  const Eigen::Matrix3d Ro = placed.origin.linear();
  const Eigen::Vector3d po = placed.origin.translation();
  Eigen::Vector3d xs;
  const double h = placed.shape.Support(Ro.transpose() * u_body, &xs) + u_body.dot(po);
  if (argmax_body) *argmax_body = Ro * xs + po;
  return h;
}

namespace {
// √(s² + e²) and its derivative in s.
inline double SoftAbs(double s, double e, double* ds) {
  const double r = std::sqrt(s * s + e * e);
  *ds = r > 0.0 ? s / r : 0.0;
  return r;
}
}  // namespace

double SmoothSupport(const Shape& shape, const Eigen::Vector3d& u, double delta,
                     Eigen::Vector3d* gradient) {
  if (!(delta >= 0.0) || !std::isfinite(delta)) {
    throw std::invalid_argument("SmoothSupport: expected delta >= 0, got " + std::to_string(delta));
  }
  const double n = u.norm();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  if (delta == 0.0 || n == 0.0) {
    const double h = shape.Support(u, &g);
    if (gradient) *gradient = g;
    return h;
  }
  const Eigen::Vector3d uhat = u / n;
  double h = 0.0;
  switch (shape.kind()) {
    case ShapeKind::kBox: {
      // Σ a_i √(u_i² + ε²n²), ε = δ / Σ a_i: over-estimate ≤ ε n Σ a_i = δ n.
      const Eigen::Vector3d& a = shape.size();
      const double eps = delta / a.sum();
      const double e = eps * n;
      double sum_a_over_r = 0.0;
      for (int i = 0; i < 3; ++i) {
        double ds = 0.0;
        const double r = SoftAbs(u[i], e, &ds);
        h += a[i] * r;
        g[i] += a[i] * ds;
        sum_a_over_r += a[i] / r;
      }
      // d(ε²n²)/du = 2ε² u, so each term adds a_i ε² u / r_i.
      g += eps * eps * sum_a_over_r * u;
      break;
    }
    case ShapeKind::kCylinder: {
      const double hz = 0.5 * shape.length();
      const double r = shape.radius();
      const double eps = delta / (hz + r);
      const double e = eps * n;
      double dz = 0.0;
      const double sz = SoftAbs(u.z(), e, &dz);
      const double rp = std::sqrt(u.x() * u.x() + u.y() * u.y() + e * e);
      h = hz * sz + r * rp;
      g.z() = hz * dz;
      g.x() += r * u.x() / rp;
      g.y() += r * u.y() / rp;
      g += eps * eps * (hz / sz + r / rp) * u;
      break;
    }
    case ShapeKind::kCapsule: {
      const double hz = 0.5 * shape.length();
      const double r = shape.radius();
      h = r * n;
      g = r * uhat;
      if (hz > 0.0) {
        const double eps = delta / hz;
        const double e = eps * n;
        double dz = 0.0;
        const double sz = SoftAbs(u.z(), e, &dz);
        h += hz * sz;
        g.z() += hz * dz;
        g += eps * eps * (hz / sz) * u;
      }
      break;
    }
    case ShapeKind::kPolytope: {
      // μ log Σ exp(u·v_k / μ) with μ = κ n, κ = δ / log N: over-estimate ≤ μ log N = δ n.
      const Eigen::Matrix3Xd& V = shape.vertices();
      const int N = static_cast<int>(V.cols());
      const double kappa = delta / std::log(static_cast<double>(N));
      const double mu = kappa * n;
      double smax = -std::numeric_limits<double>::infinity();
      for (int k = 0; k < N; ++k) smax = std::max(smax, u.dot(V.col(k)));
      double S = 0.0, ws = 0.0;  // Σ e_k, Σ e_k s_k
      Eigen::Vector3d wv = Eigen::Vector3d::Zero();
      for (int k = 0; k < N; ++k) {
        const double s = u.dot(V.col(k));
        const double e = std::exp((s - smax) / mu);
        S += e;
        ws += e * s;
        wv += e * V.col(k);
      }
      const double L = std::log(S) + smax / mu;  // log Σ exp(s_k/μ)
      h = mu * L;
      // ∇h = Σ π_k v_k + (L − Σ π_k s_k / μ) κ û.
      g = wv / S + (L - ws / (S * mu)) * kappa * uhat;
      break;
    }
    case ShapeKind::kSphere:
    case ShapeKind::kEllipsoid:
    case ShapeKind::kSuperellipsoid:
      h = shape.Support(u, &g);
      break;
    case ShapeKind::kPolynomialSet:
      throw std::invalid_argument(
          "SmoothSupport: expected a convex shape, got a general polynomial set");
  }
  if (gradient) *gradient = g;
  return h;
}

double PlacedSmoothSupport(const PlacedShape& placed, const Eigen::Vector3d& u_body, double delta,
                           Eigen::Vector3d* gradient_body) {
  const Eigen::Matrix3d Ro = placed.origin.linear();
  const Eigen::Vector3d po = placed.origin.translation();
  Eigen::Vector3d gs;
  const double h =
      SmoothSupport(placed.shape, Ro.transpose() * u_body, delta, &gs) + u_body.dot(po);
  if (gradient_body) *gradient_body = Ro * gs + po;
  return h;
}

}  // namespace spatialchain
