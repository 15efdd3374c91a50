#include "spatialchain/formulation/closest_point.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace spatialchain {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Result in the shape frame: signed distance, surface point, unit normal.
struct Local {
  double d = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  bool converged = true;
  int iterations = 0;
};

double SignOf(double v) { return v < 0.0 ? -1.0 : 1.0; }

// Normal and distance from the point and its surface point (outside: d ≥ 0).
Local FromSurfacePoint(const Eigen::Vector3d& y, const Eigen::Vector3d& c,
                       const Eigen::Vector3d& fallback_normal) {
  Local out;
  out.c = c;
  const Eigen::Vector3d v = y - c;
  out.d = v.norm();
  out.n = out.d > 0.0 ? Eigen::Vector3d(v / out.d) : fallback_normal;
  return out;
}

Local Box(const Eigen::Vector3d& a, const Eigen::Vector3d& y) {
  const Eigen::Vector3d q = y.cwiseAbs() - a;
  Eigen::Index i = 0;
  const double qmax = q.maxCoeff(&i);
  if (qmax > 0.0) {
    const Eigen::Vector3d c = y.cwiseMax(-a).cwiseMin(a);
    return FromSurfacePoint(y, c, SignOf(y[i]) * Eigen::Vector3d::Unit(i));
  }
  Local out;  // inside: the nearest face
  out.d = qmax;
  out.n = SignOf(y[i]) * Eigen::Vector3d::Unit(i);
  out.c = y;
  out.c[i] = SignOf(y[i]) * a[i];
  return out;
}

// The cylinder is a 2D box in (ρ, z): ρ = ‖(y_x, y_y)‖.
Local Cylinder(double r, double hz, const Eigen::Vector3d& y) {
  const double rho = y.head<2>().norm();
  const Eigen::Vector3d er =
      rho > 0.0 ? Eigen::Vector3d(y.x() / rho, y.y() / rho, 0.0) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d ez = SignOf(y.z()) * Eigen::Vector3d::UnitZ();
  const double az = std::abs(y.z());
  const double qr = rho - r, qz = az - hz;
  double cr = rho, cz = az, nr = 0.0, nz = 0.0, d = 0.0;
  if (qr > 0.0 || qz > 0.0) {
    cr = std::min(rho, r);
    cz = std::min(az, hz);
    d = std::hypot(rho - cr, az - cz);
    nr = (rho - cr) / d;
    nz = (az - cz) / d;
  } else if (qr >= qz) {
    d = qr;
    cr = r;
    nr = 1.0;
  } else {
    d = qz;
    cz = hz;
    nz = 1.0;
  }
  Local out;
  out.d = d;
  out.c = cr * er + cz * ez;
  out.n = nr * er + nz * ez;
  return out;
}

// Points within r of the segment [s0, s1] of the z axis (sphere: s0 = s1 = 0).
Local RoundedSegment(double r, double hz, const Eigen::Vector3d& y) {
  const Eigen::Vector3d s(0.0, 0.0, std::clamp(y.z(), -hz, hz));
  const Eigen::Vector3d v = y - s;
  const double len = v.norm();
  Local out;
  out.n = len > 0.0 ? Eigen::Vector3d(v / len) : Eigen::Vector3d::UnitX();
  out.d = len - r;
  out.c = s + r * out.n;
  return out;
}

// ---- Superellipsoid g(x) = Σ |x_i/a_i|^p (p even ≥ 2; p = 2 is the ellipsoid). ----
struct Super {
  Eigen::Vector3d a;
  int p;
  double G(const Eigen::Vector3d& x) const {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) s += std::pow(std::abs(x[i]) / a[i], p);
    return s;
  }
  Eigen::Vector3d Grad(const Eigen::Vector3d& x) const {
    Eigen::Vector3d g;
    for (int i = 0; i < 3; ++i) g[i] = p * std::pow(x[i] / a[i], p - 1) / a[i];
    return g;
  }
  Eigen::Vector3d HessDiag(const Eigen::Vector3d& x) const {
    Eigen::Vector3d h;
    for (int i = 0; i < 3; ++i) h[i] = p * (p - 1) * std::pow(x[i] / a[i], p - 2) / (a[i] * a[i]);
    return h;
  }
  Eigen::Vector3d Normal(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d g = Grad(x);
    const double n = g.norm();
    return n > 0.0 ? Eigen::Vector3d(g / n) : Eigen::Vector3d::UnitZ();
  }
};

// w ≥ 0 with w + μ k w^{p−1} = Y (Y ≥ 0, μ ≥ 0): increasing and convex in w, so Newton from
// w = Y decreases monotonically to the root.
double CoordinateAt(double mu, double k, int p, double Y, int max_it, int* its) {
  double w = Y;
  for (int it = 0; it < max_it; ++it, ++*its) {
    const double f = w + mu * k * std::pow(w, p - 1) - Y;
    const double df = 1.0 + mu * k * (p - 1) * std::pow(w, p - 2);
    const double next = std::max(0.0, w - f / df);
    if (!(next < w)) break;
    w = next;
  }
  return w;
}

// Outside: x(μ) = argmin ½‖x − y‖² + μ g(x); G(μ) = g(x(μ)) − 1 decreases from > 0 to −1.
Local SuperOutside(const Super& s, const Eigen::Vector3d& y, const ClosestPointOptions& o) {
  Eigen::Vector3d k, Y = y.cwiseAbs(), w;
  for (int i = 0; i < 3; ++i) k[i] = s.p / std::pow(s.a[i], s.p);
  Local out;
  auto eval = [&](double mu, double* dG) {
    double G = -1.0, slope = 0.0;
    for (int i = 0; i < 3; ++i) {
      w[i] = CoordinateAt(mu, k[i], s.p, Y[i], o.max_iterations, &out.iterations);
      const double wp1 = std::pow(w[i], s.p - 1);
      const double dw = -k[i] * wp1 / (1.0 + mu * k[i] * (s.p - 1) * std::pow(w[i], s.p - 2));
      G += std::pow(w[i] / s.a[i], s.p);
      slope += s.p * wp1 / std::pow(s.a[i], s.p) * dw;
    }
    *dG = slope;
    return G;
  };
  double lo = 0.0, hi = s.a.minCoeff() * s.a.minCoeff(), dG = 0.0;
  for (int it = 0; it < 200 && eval(hi, &dG) > 0.0; ++it) hi *= 2.0;
  double mu = 0.5 * (lo + hi);
  out.converged = false;
  for (int it = 0; it < o.max_iterations; ++it, ++out.iterations) {
    const double G = eval(mu, &dG);
    if (std::abs(G) <= o.tolerance) {
      out.converged = true;
      break;
    }
    (G > 0.0 ? lo : hi) = mu;
    const double newton = dG < 0.0 ? mu - G / dG : -1.0;
    mu = newton > lo && newton < hi ? newton : 0.5 * (lo + hi);
    if (hi - lo <= 1e-16 * hi) {
      out.converged = true;
      eval(mu, &dG);
      break;
    }
  }
  Eigen::Vector3d c;
  for (int i = 0; i < 3; ++i) c[i] = SignOf(y[i]) * w[i];
  const Local r = FromSurfacePoint(y, c, s.Normal(c));
  out.d = r.d;
  out.c = r.c;
  out.n = r.n;
  return out;
}

// Inside: Newton on F(x, λ) = [x − y + λ∇g(x); g(x) − 1] = 0 from `x`; returns the residual.
double NewtonOnSurface(const Super& s, const Eigen::Vector3d& y, Eigen::Vector3d* x,
                       const ClosestPointOptions& o, int* its) {
  auto residual = [&](const Eigen::Vector3d& xx, double lam, Eigen::Vector4d* F) {
    F->head<3>() = xx - y + lam * s.Grad(xx);
    (*F)[3] = s.G(xx) - 1.0;
    return F->norm();
  };
  Eigen::Vector3d g = s.Grad(*x);
  double lam = -(*x - y).dot(g) / std::max(g.squaredNorm(), 1e-300);
  Eigen::Vector4d F;
  double norm = residual(*x, lam, &F);
  const double target = o.tolerance * s.a.maxCoeff();
  for (int it = 0; it < o.max_iterations && norm > target; ++it, ++*its) {
    g = s.Grad(*x);
    Eigen::Matrix4d K = Eigen::Matrix4d::Zero();
    K.topLeftCorner<3, 3>().diagonal() = Eigen::Vector3d::Ones() + lam * s.HessDiag(*x);
    K.block<3, 1>(0, 3) = g;
    K.block<1, 3>(3, 0) = g.transpose();
    const Eigen::Vector4d step = K.fullPivLu().solve(-F);
    if (!step.allFinite()) break;
    double t = 1.0, next = kInf;
    Eigen::Vector4d Fn;
    for (int ls = 0; ls < 30; ++ls, t *= 0.5) {  // backtracking on ‖F‖
      next = residual(*x + t * step.head<3>(), lam + t * step[3], &Fn);
      if (next < norm) break;
    }
    if (!(next < norm)) break;
    *x += t * step.head<3>();
    lam += t * step[3];
    F = Fn;
    norm = next;
  }
  return norm;
}

Local SuperInside(const Super& s, const Eigen::Vector3d& y, const ClosestPointOptions& o) {
  std::array<Eigen::Vector3d, 7> seeds;
  int count = 0;
  const double gy = s.G(y);
  if (gy > 0.0) seeds[count++] = y / std::pow(gy, 1.0 / s.p);
  for (int i = 0; i < 3; ++i) {
    const double rest = 1.0 - gy + std::pow(std::abs(y[i]) / s.a[i], s.p);
    for (double sign : {-1.0, 1.0}) {
      Eigen::Vector3d x = y;
      x[i] = sign * s.a[i] * std::pow(std::max(rest, 0.0), 1.0 / s.p);
      seeds[count++] = x;
    }
  }
  Local out;
  out.converged = false;
  double best = kInf, best_unconverged = kInf;
  Eigen::Vector3d fallback = seeds[0];
  const double target = o.tolerance * s.a.maxCoeff();
  for (int k = 0; k < count; ++k) {
    Eigen::Vector3d x = seeds[k];
    const double res = NewtonOnSurface(s, y, &x, o, &out.iterations);
    const double dist = (x - y).norm();
    if (res <= target && dist < best) {
      best = dist;
      out.c = x;
      out.converged = true;
    } else if (dist < best_unconverged) {
      best_unconverged = dist;
      fallback = x;
    }
  }
  if (!out.converged) out.c = fallback;
  out.n = s.Normal(out.c);
  out.d = -(out.c - y).norm();
  return out;
}

// ---- Polytope: facets n·x ≤ b (unit n) read back from the shape's linear inequalities. ----
struct Facet {
  Eigen::Vector3d n;
  double b;
};

std::vector<Facet> Facets(const Shape& shape) {
  std::vector<Facet> facets;
  for (const auto& poly : shape.polynomial_inequalities()) {
    Facet f{Eigen::Vector3d::Zero(), 0.0};  // poly = b − n·x ≥ 0
    for (const auto& m : poly) {
      const int degree = m.ex + m.ey + m.ez;
      if (degree == 0) f.b += m.coefficient;
      if (degree == 1) f.n[m.ex ? 0 : m.ey ? 1 : 2] -= m.coefficient;
    }
    facets.push_back(f);
  }
  return facets;
}

Local Polytope(const Shape& shape, const Eigen::Vector3d& y) {
  const std::vector<Facet> facets = Facets(shape);
  if (facets.empty()) throw std::invalid_argument("DistanceToShape: polytope has no facets");
  int worst = 0;
  for (int f = 1; f < static_cast<int>(facets.size()); ++f) {
    if (facets[f].n.dot(y) - facets[f].b > facets[worst].n.dot(y) - facets[worst].b) worst = f;
  }
  const double smax = facets[worst].n.dot(y) - facets[worst].b;
  if (smax <= 0.0) {  // inside: the nearest facet plane
    Local out;
    out.d = smax;
    out.n = facets[worst].n;
    out.c = y - smax * out.n;
    return out;
  }
  // Outside: the nearest point lies in a facet's interior, on an edge or at a vertex. Facet
  // projections that stay in the polytope and all vertex-pair segments are points of it, so the
  // nearest candidate is exact.
  const Eigen::Matrix3Xd& V = shape.vertices();
  const double tol = 1e-12 * std::max(1.0, V.cwiseAbs().maxCoeff());
  double best = kInf;
  Eigen::Vector3d c = V.col(0);
  for (const Facet& f : facets) {
    const double s = f.n.dot(y) - f.b;
    if (s <= 0.0 || s >= best) continue;
    const Eigen::Vector3d proj = y - s * f.n;
    bool inside = true;
    for (const Facet& g : facets) inside = inside && g.n.dot(proj) - g.b <= tol;
    if (inside) {
      best = s;
      c = proj;
    }
  }
  for (int i = 0; i < V.cols(); ++i) {
    for (int j = i; j < V.cols(); ++j) {
      const Eigen::Vector3d e = V.col(j) - V.col(i);
      const double e2 = e.squaredNorm();
      const double t = e2 > 0.0 ? std::clamp((y - V.col(i)).dot(e) / e2, 0.0, 1.0) : 0.0;
      const Eigen::Vector3d x = V.col(i) + t * e;
      const double dist = (y - x).norm();
      if (dist < best) {
        best = dist;
        c = x;
      }
    }
  }
  return FromSurfacePoint(y, c, facets[worst].n);
}

Local InShapeFrame(const Shape& shape, const Eigen::Vector3d& y, const ClosestPointOptions& o) {
  switch (shape.kind()) {
    case ShapeKind::kBox:
      return Box(shape.size(), y);
    case ShapeKind::kSphere:
      return RoundedSegment(shape.radius(), 0.0, y);
    case ShapeKind::kCapsule:
      return RoundedSegment(shape.radius(), 0.5 * shape.length(), y);
    case ShapeKind::kCylinder:
      return Cylinder(shape.radius(), 0.5 * shape.length(), y);
    case ShapeKind::kEllipsoid:
    case ShapeKind::kSuperellipsoid: {
      const Super s{shape.size(), shape.kind() == ShapeKind::kEllipsoid ? 2 : shape.exponent()};
      return s.G(y) > 1.0 ? SuperOutside(s, y, o) : SuperInside(s, y, o);
    }
    case ShapeKind::kPolytope:
      return Polytope(shape, y);
    case ShapeKind::kPolynomialSet:
      break;
  }
  throw std::invalid_argument(std::string("DistanceToShape: expected a convex shape, got ") +
                              ShapeKindName(shape.kind()));
}

}  // namespace

bool ClosestPointOptions::IsValid(std::string* why) const {
  if (!(tolerance > 0.0 && tolerance < 1e-3)) {
    if (why) *why = "tolerance: expected in (0, 1e-3), got " + std::to_string(tolerance);
    return false;
  }
  if (max_iterations < 1) {
    if (why) *why = "max_iterations: expected >= 1, got " + std::to_string(max_iterations);
    return false;
  }
  return true;
}

ShapePointDistance DistanceToShape(const Shape& shape, const Eigen::Isometry3d& pose,
                                   const Eigen::Vector3d& point,
                                   const ClosestPointOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ClosestPointOptions: " + why);
  const Eigen::Matrix3d R = pose.linear();
  const Eigen::Vector3d y = R.transpose() * (point - pose.translation());
  const Local local = InShapeFrame(shape, y, options);
  ShapePointDistance out;
  out.distance = local.d;
  out.closest = pose * local.c;
  out.normal = R * local.n;
  out.converged = local.converged;
  out.iterations = local.iterations;
  // y = Exp(−dθ) Rᵀ(point − t − dp): ∂y/∂dp = −Rᵀ, ∂y/∂dθ = [y]×, and ∇_y d = n.
  out.d_pose.head<3>() = -out.normal.transpose();
  out.d_pose.tail<3>() = local.n.cross(y).transpose();
  return out;
}

ShapePointDistance DistanceToShape(const PlacedShape& placed, const Eigen::Isometry3d& link_pose,
                                   const Eigen::Vector3d& point,
                                   const ClosestPointOptions& options) {
  ShapePointDistance out = DistanceToShape(placed.shape, link_pose * placed.origin, point, options);
  // The same formula in the link frame: dθ_link acts on y_link = R_linkᵀ(point − t_link).
  const Eigen::Matrix3d Rt = link_pose.linear().transpose();
  const Eigen::Vector3d y_link = Rt * (point - link_pose.translation());
  out.d_pose.tail<3>() = (Rt * out.normal).cross(y_link).transpose();
  return out;
}

}  // namespace spatialchain
