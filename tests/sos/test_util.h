// Helpers shared by the sos/ tests: random poses, random regions, test shapes.
#pragma once

#include <functional>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include "spatialchain/formulation/shape.h"
#include "spatialchain/ocp/numdiff_check.h"
#include "spatialchain/ocp/state_space.h"
#include "spatialchain/sos/polynomial.h"
#include "spatialchain/sos/region.h"

namespace spatialchain::test {

inline Eigen::Vector3d RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

inline Eigen::Quaterniond RandomQuat(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}

// Pose coordinates [p; qx qy qz qw].
inline Eigen::VectorXd PoseVector(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::VectorXd x(7);
  x << p, q.x(), q.y(), q.z(), q.w();
  return x;
}

// A bounded random polytope around `center`: the six faces of a box of half-size in
// [box_lo, box_hi] plus `extra` random faces at distance [d_lo, d_hi] from the centre.
inline ConvexRegion RandomRegion(std::mt19937& rng, const Eigen::Vector3d& center, int extra,
                                 double box_lo = 0.5, double box_hi = 0.8, double d_lo = 0.35,
                                 double d_hi = 0.7) {
  std::uniform_real_distribution<double> ub(box_lo, box_hi), ud(d_lo, d_hi), us(0.5, 2.0);
  const int m = 6 + extra;
  Eigen::MatrixX3d A(m, 3);
  Eigen::VectorXd b(m);
  for (int i = 0; i < 3; ++i) {
    for (int s = 0; s < 2; ++s) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[i] = s ? -1.0 : 1.0;
      const double scale = us(rng);  // rows of any scale
      A.row(2 * i + s) = scale * n.transpose();
      b[2 * i + s] = scale * (n.dot(center) + ub(rng));
    }
  }
  for (int k = 0; k < extra; ++k) {
    const Eigen::Vector3d n = RandomUnit(rng);
    const double scale = us(rng);
    A.row(6 + k) = scale * n.transpose();
    b[6 + k] = scale * (n.dot(center) + ud(rng));
  }
  return ConvexRegion{A, b, center};
}

// ∇f(x) of a scalar function on R³ against the library checker (numdiff_check.h): every entry
// within `tol` of max(1, |entry|), no kink.
inline ::testing::AssertionResult GradientMatches(
    const std::function<double(const Eigen::Vector3d&)>& f, const Eigen::Vector3d& x,
    const Eigen::Vector3d& gradient, double step, double tol) {
  NumDiffOptions o;
  o.step = step;
  o.tolerance = tol;
  o.entry_scale = true;
  const FiniteDifferences fd = NumDiff(
      EuclideanSpace(3), nullptr, x, 1,
      [&](const Eigen::VectorXd& y, Eigen::VectorXd* v) { (*v)[0] = f(Eigen::Vector3d(y)); },
      step);
  const JacobianCheck c = CompareJacobian(gradient.transpose(), fd, o, "grad");
  if (!c.pass || c.kinks > 0) {
    return ::testing::AssertionFailure() << c.worst << " relative error " << c.max_rel_error
                                         << ", kinks " << c.kinks;
  }
  return ::testing::AssertionSuccess();
}

// A non-convex quartic link set: X⁴ + Y⁴ + Z⁴ − 1.5 X²Y² ≤ 1 (X = x/a_x, …; bulges along the
// diagonals, dents at the axes) cut by the plane Z ≤ 0.6. Star-shaped about the origin.
inline Shape NonConvexQuartic() {
  const Eigen::Vector3d a(0.2, 0.15, 0.1);
  const Polynomial X = Polynomial::Monomial({1, 0, 0}, 1 / a[0]);
  const Polynomial Y = Polynomial::Monomial({0, 1, 0}, 1 / a[1]);
  const Polynomial Z = Polynomial::Monomial({0, 0, 1}, 1 / a[2]);
  const Polynomial f1 =
      Polynomial::Constant(1) - X.Pow(4) - Y.Pow(4) - Z.Pow(4) + 1.5 * X.Pow(2) * Y.Pow(2);
  const Polynomial f2 = Polynomial::Constant(0.6) - Z;
  // X⁴ + Y⁴ − 1.5X²Y² ≥ (X⁴ + Y⁴)/4, so |X|, |Y| ≤ √2 on the set.
  return Shape::PolynomialSet({f1.ToTerms(), f2.ToTerms()},
                              Eigen::Vector3d(1.5 * a[0], 1.5 * a[1], a[2]));
}

// n points of a set that is star-shaped about the origin (every convex shape here), on its boundary
// (inner side), along random rays (bisection). Their maximum of a linear function approaches the
// true maximum far faster than uniform samples do.
inline std::vector<Eigen::Vector3d> BoundaryPoints(const Shape& shape, int n, std::mt19937& rng) {
  std::vector<Polynomial> f;
  for (const auto& t : shape.polynomial_inequalities()) f.push_back(Polynomial::FromTerms(t));
  auto inside = [&f, &shape](const Eigen::Vector3d& x) {
    if (f.empty()) return shape.Contains(x);  // capsule
    for (const auto& p : f)
      if (p.Evaluate(x) < 0.0) return false;
    return true;
  };
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(n);
  const double reach = 2.0 * shape.BoundingBox().sizes().norm();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d d = RandomUnit(rng);
    double lo = 0.0, hi = reach;
    for (int it = 0; it < 48; ++it) {
      const double m = 0.5 * (lo + hi);
      (inside(m * d) ? lo : hi) = m;
    }
    pts.push_back(lo * d);
  }
  return pts;
}

}  // namespace spatialchain::test
