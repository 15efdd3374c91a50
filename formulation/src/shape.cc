#include "spatialchain/formulation/shape.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace spatialchain {
namespace {

void RequirePositive(double v, const std::string& what) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    std::ostringstream os;
    os << what << " must be finite and > 0, got " << v;
    throw std::invalid_argument(os.str());
  }
}

std::vector<double> ParseNumbers(const std::string& text, const std::string& spec) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw std::invalid_argument("shape '" + spec + "': '" + item + "' is not a number");
    }
  }
  return out;
}

void RequireCount(const std::vector<double>& v, std::size_t n, const std::string& spec,
                  const char* form) {
  if (v.size() != n) {
    std::ostringstream os;
    os << "shape '" << spec << "': expected " << n << " numbers (" << form << "), got " << v.size();
    throw std::invalid_argument(os.str());
  }
}

Monomial3 M(double c, int ex, int ey, int ez) { return Monomial3{c, ex, ey, ez}; }

bool Contains(const std::vector<int>& list, int x) {
  return std::find(list.begin(), list.end(), x) != list.end();
}

// Facets n·x ≤ d (unit n) of the hull of `v`, or none when the vertices are flat: a vertex triple
// spans a facet when no vertex lies beyond its plane. Cubic in the vertex count; two shortcuts
// keep it there on any input: a plane is dropped at the first vertices on both sides, and a triple
// on a facet already found is skipped (a facet through k vertices would otherwise be re-tested
// C(k, 3) times, each over every vertex).
std::vector<Eigen::Vector4d> PolytopeFacets(const Eigen::Matrix3Xd& v, double size) {
  const int n = static_cast<int>(v.cols());
  const double scale = std::max(1e-9, size);
  const double tol = 1e-9 * scale;
  std::vector<Eigen::Vector4d> facets;
  std::vector<std::vector<int>> facets_through(n);
  const auto on_one_facet = [&](int i, int j, int k) {
    for (int f : facets_through[i]) {
      if (Contains(facets_through[j], f) && Contains(facets_through[k], f)) return true;
    }
    return false;
  };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        if (on_one_facet(i, j, k)) continue;
        Eigen::Vector3d nrm = (v.col(j) - v.col(i)).cross(v.col(k) - v.col(i));
        if (nrm.norm() < 1e-12 * scale * scale) continue;  // collinear
        nrm.normalize();
        double d = nrm.dot(v.col(i));
        bool above = false, below = false;
        for (int m = 0; m < n && !(above && below); ++m) {
          const double dist = nrm.dot(v.col(m)) - d;
          above = above || dist > tol;
          below = below || dist < -tol;
        }
        if (above && below) continue;     // not a supporting plane
        if (!above && !below) return {};  // every vertex on one plane: flat
        if (above) {  // all on the positive side: flip so that the set is n·x ≤ d
          nrm = -nrm;
          d = -d;
        }
        const bool duplicate = std::any_of(facets.begin(), facets.end(), [&](const auto& f) {
          return (f.template head<3>() - nrm).norm() < 1e-9 && std::abs(f[3] - d) < tol;
        });
        if (duplicate) continue;
        const int index = static_cast<int>(facets.size());
        facets.emplace_back(nrm.x(), nrm.y(), nrm.z(), d);
        for (int m = 0; m < n; ++m) {
          if (std::abs(nrm.dot(v.col(m)) - d) <= tol) facets_through[m].push_back(index);
        }
      }
  return facets;
}

}  // namespace

const char* ShapeKindName(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kCapsule:
      return "capsule";
    case ShapeKind::kEllipsoid:
      return "ellipsoid";
    case ShapeKind::kSuperellipsoid:
      return "superellipsoid";
    case ShapeKind::kPolytope:
      return "polytope";
    case ShapeKind::kPolynomialSet:
      return "polynomial";
  }
  return "?";
}

Shape Shape::Box(const Eigen::Vector3d& h) {
  for (int i = 0; i < 3; ++i) RequirePositive(h[i], "box half-extent " + std::to_string(i));
  Shape s;
  s.kind_ = ShapeKind::kBox;
  s.size_ = h;
  s.BuildPolynomials();
  return s;
}

Shape Shape::Sphere(double r) {
  RequirePositive(r, "sphere radius");
  Shape s;
  s.kind_ = ShapeKind::kSphere;
  s.radius_ = r;
  s.size_ = Eigen::Vector3d::Constant(r);
  s.BuildPolynomials();
  return s;
}

Shape Shape::Cylinder(double r, double length) {
  RequirePositive(r, "cylinder radius");
  RequirePositive(length, "cylinder length");
  Shape s;
  s.kind_ = ShapeKind::kCylinder;
  s.radius_ = r;
  s.length_ = length;
  s.size_ = Eigen::Vector3d(r, r, 0.5 * length);
  s.BuildPolynomials();
  return s;
}

Shape Shape::Capsule(double r, double length) {
  RequirePositive(r, "capsule radius");
  if (!(length >= 0.0) || !std::isfinite(length)) {
    throw std::invalid_argument("capsule length must be finite and >= 0");
  }
  Shape s;
  s.kind_ = ShapeKind::kCapsule;
  s.radius_ = r;
  s.length_ = length;
  s.size_ = Eigen::Vector3d(r, r, 0.5 * length + r);
  s.BuildPolynomials();
  return s;
}

Shape Shape::Ellipsoid(const Eigen::Vector3d& a) {
  for (int i = 0; i < 3; ++i) RequirePositive(a[i], "ellipsoid semi-axis " + std::to_string(i));
  Shape s;
  s.kind_ = ShapeKind::kEllipsoid;
  s.size_ = a;
  s.exponent_ = 2;
  s.BuildPolynomials();
  return s;
}

Shape Shape::Superellipsoid(const Eigen::Vector3d& a, int p) {
  for (int i = 0; i < 3; ++i) {
    RequirePositive(a[i], "superellipsoid semi-axis " + std::to_string(i));
  }
  if (p < 2 || p % 2 != 0 || p > kMaxSuperellipsoidExponent) {
    throw std::invalid_argument("superellipsoid exponent must be even and in [2, " +
                                std::to_string(kMaxSuperellipsoidExponent) + "], got " +
                                std::to_string(p));
  }
  Shape s;
  s.kind_ = ShapeKind::kSuperellipsoid;
  s.size_ = a;
  s.exponent_ = p;
  s.BuildPolynomials();
  return s;
}

Shape Shape::Polytope(const Eigen::Matrix3Xd& v) {
  if (v.cols() < 4) {
    throw std::invalid_argument("polytope needs at least 4 vertices, got " +
                                std::to_string(v.cols()));
  }
  if (v.cols() > kMaxPolytopeVertices) {
    throw std::invalid_argument("polytope has " + std::to_string(v.cols()) + " vertices, at most " +
                                std::to_string(kMaxPolytopeVertices) +
                                " are supported (give the hull's vertices only)");
  }
  if (!v.allFinite()) throw std::invalid_argument("polytope vertices must be finite");
  Shape s;
  s.kind_ = ShapeKind::kPolytope;
  s.vertices_ = v;
  s.size_ = (v.rowwise().maxCoeff() - v.rowwise().minCoeff()) * 0.5;
  s.BuildPolynomials();
  if (s.polys_.empty()) throw std::invalid_argument("polytope vertices are degenerate (flat)");
  return s;
}

Shape Shape::PolynomialSet(std::vector<Polynomial3Terms> inequalities,
                           const Eigen::Vector3d& bounds) {
  if (inequalities.empty()) throw std::invalid_argument("polynomial set needs >= 1 inequality");
  for (int i = 0; i < 3; ++i)
    RequirePositive(bounds[i], "polynomial set bound " + std::to_string(i));
  for (const auto& p : inequalities) {
    for (const auto& m : p) {
      if (!std::isfinite(m.coefficient) || m.ex < 0 || m.ey < 0 || m.ez < 0 ||
          std::max({m.ex, m.ey, m.ez}) > kMaxMonomialExponent) {
        throw std::invalid_argument(
            "polynomial set: bad monomial (non-finite coefficient or exponent outside [0, " +
            std::to_string(kMaxMonomialExponent) + "])");
      }
    }
  }
  Shape s;
  s.kind_ = ShapeKind::kPolynomialSet;
  s.size_ = bounds;
  s.polys_ = std::move(inequalities);
  return s;
}

void Shape::BuildPolynomials() {
  polys_.clear();
  const Eigen::Vector3d& a = size_;
  switch (kind_) {
    case ShapeKind::kBox:
      // a_i - x_i ≥ 0 and a_i + x_i ≥ 0.
      for (int i = 0; i < 3; ++i) {
        int e[3] = {0, 0, 0};
        e[i] = 1;
        polys_.push_back({M(a[i], 0, 0, 0), M(-1.0, e[0], e[1], e[2])});
        polys_.push_back({M(a[i], 0, 0, 0), M(1.0, e[0], e[1], e[2])});
      }
      break;
    case ShapeKind::kSphere:
      polys_.push_back(
          {M(radius_ * radius_, 0, 0, 0), M(-1, 2, 0, 0), M(-1, 0, 2, 0), M(-1, 0, 0, 2)});
      break;
    case ShapeKind::kCylinder: {
      const double h = 0.5 * length_;
      polys_.push_back({M(radius_ * radius_, 0, 0, 0), M(-1, 2, 0, 0), M(-1, 0, 2, 0)});
      polys_.push_back({M(h * h, 0, 0, 0), M(-1, 0, 0, 2)});
      break;
    }
    case ShapeKind::kCapsule: {
      // Exact semialgebraic form needs a max; the SOS route uses the bounding cylinder-sphere
      // pieces. Described here as: r² - x² - y² - max(0, |z| - l/2)² ≥ 0, which is not
      // polynomial; sos/ treats capsules through their support function only.
      break;
    }
    case ShapeKind::kEllipsoid:
    case ShapeKind::kSuperellipsoid: {
      const int p = exponent_;
      polys_.push_back({M(1.0, 0, 0, 0), M(-1.0 / std::pow(a[0], p), p, 0, 0),
                        M(-1.0 / std::pow(a[1], p), 0, p, 0),
                        M(-1.0 / std::pow(a[2], p), 0, 0, p)});
      break;
    }
    case ShapeKind::kPolytope: {
      for (const Eigen::Vector4d& f : PolytopeFacets(vertices_, size_.maxCoeff())) {
        polys_.push_back(
            {M(f[3], 0, 0, 0), M(-f[0], 1, 0, 0), M(-f[1], 0, 1, 0), M(-f[2], 0, 0, 1)});
      }
      break;
    }
    case ShapeKind::kPolynomialSet:
      break;
  }
}

bool Shape::Generators(Eigen::Matrix3Xd* points, double* radius) const {
  switch (kind_) {
    case ShapeKind::kBox:
      points->resize(3, 8);
      for (int c = 0; c < 8; ++c) {
        for (int i = 0; i < 3; ++i) (*points)(i, c) = (c >> i) & 1 ? size_[i] : -size_[i];
      }
      *radius = 0.0;
      return true;
    case ShapeKind::kPolytope:
      *points = vertices_;
      *radius = 0.0;
      return true;
    case ShapeKind::kSphere:
      *points = Eigen::Matrix3Xd::Zero(3, 1);
      *radius = radius_;
      return true;
    case ShapeKind::kCapsule:
      points->resize(3, 2);
      points->col(0) = Eigen::Vector3d(0, 0, -0.5 * length_);
      points->col(1) = Eigen::Vector3d(0, 0, 0.5 * length_);
      *radius = radius_;
      return true;
    default:
      return false;
  }
}

double Shape::Support(const Eigen::Vector3d& u, Eigen::Vector3d* argmax) const {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  double h = 0.0;
  switch (kind_) {
    case ShapeKind::kBox:
      for (int i = 0; i < 3; ++i) {
        x[i] = u[i] >= 0.0 ? size_[i] : -size_[i];
        h += size_[i] * std::abs(u[i]);
      }
      break;
    case ShapeKind::kSphere: {
      const double n = u.norm();
      h = radius_ * n;
      if (n > 0.0) x = radius_ * u / n;
      break;
    }
    case ShapeKind::kCylinder: {
      const double hz = 0.5 * length_;
      const Eigen::Vector2d uperp = u.head<2>();
      const double n = uperp.norm();
      h = hz * std::abs(u.z()) + radius_ * n;
      x.z() = u.z() >= 0.0 ? hz : -hz;
      if (n > 0.0) x.head<2>() = radius_ * uperp / n;
      break;
    }
    case ShapeKind::kCapsule: {
      const double hz = 0.5 * length_;
      const double n = u.norm();
      h = hz * std::abs(u.z()) + radius_ * n;
      x.z() = u.z() >= 0.0 ? hz : -hz;
      if (n > 0.0) x += radius_ * u / n;
      break;
    }
    case ShapeKind::kEllipsoid: {
      const Eigen::Vector3d au = size_.cwiseProduct(u);
      const double n = au.norm();
      h = n;
      if (n > 0.0) x = size_.cwiseProduct(au) / n;
      break;
    }
    case ShapeKind::kSuperellipsoid: {
      // h(u) = ‖a∘u‖_q with q = p/(p-1); maximiser from Hölder's equality case,
      // x_i = a_i sgn(v_i) (|v_i|/h)^(q-1), written as a_i sgn(v_i) (w_i/|v_i|)(h/s) with
      // w_i = |v_i|^q and s = Σ w_i = h^q: four powers instead of seven (std::pow was a third
      // of the solve time on the multifaceted task), and for the common p = 4 (q = 4/3) cube
      // and square roots.
      const bool quartic = exponent_ == 4.0;
      const double q = exponent_ / (exponent_ - 1.0);
      const Eigen::Vector3d v = size_.cwiseProduct(u);
      const Eigen::Vector3d a = v.cwiseAbs();
      Eigen::Vector3d w;
      for (int i = 0; i < 3; ++i) w[i] = quartic ? a[i] * std::cbrt(a[i]) : std::pow(a[i], q);
      const double s = w.sum();
      h = quartic ? std::sqrt(s) * std::sqrt(std::sqrt(s)) : std::pow(s, 1.0 / q);
      if (h > 0.0) {
        const double scale = h / s;
        for (int i = 0; i < 3; ++i) {
          const double yi = a[i] > 0.0 ? w[i] / a[i] * scale : 0.0;
          x[i] = size_[i] * (v[i] >= 0.0 ? yi : -yi);
        }
      }
      break;
    }
    case ShapeKind::kPolytope: {
      Eigen::Index best = 0;
      h = (u.transpose() * vertices_).maxCoeff(&best);
      x = vertices_.col(best);
      break;
    }
    case ShapeKind::kPolynomialSet:
      throw std::logic_error(
          "Support: a general polynomial set has no closed-form support function; use the SOS "
          "route");
  }
  if (argmax) *argmax = x;
  return h;
}

Eigen::AlignedBox3d Shape::BoundingBox() const {
  if (kind_ == ShapeKind::kPolytope) {
    return Eigen::AlignedBox3d(vertices_.rowwise().minCoeff(), vertices_.rowwise().maxCoeff());
  }
  return Eigen::AlignedBox3d(-size_, size_);
}

bool Shape::Contains(const Eigen::Vector3d& x, double tol) const {
  switch (kind_) {
    case ShapeKind::kCapsule: {
      const double hz = 0.5 * length_;
      const Eigen::Vector3d c(0, 0, std::clamp(x.z(), -hz, hz));
      return (x - c).norm() <= radius_ + tol;
    }
    default:
      break;
  }
  for (const auto& p : polys_) {
    double v = 0.0;
    for (const auto& m : p) {
      v += m.coefficient * std::pow(x.x(), m.ex) * std::pow(x.y(), m.ey) * std::pow(x.z(), m.ez);
    }
    if (v < -tol) return false;
  }
  return true;
}

Shape Shape::Parse(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) {
    throw std::invalid_argument("shape '" + spec +
                                "': expected KIND:NUMBERS, e.g. box:0.1,0.2,0.3 or sphere:0.1");
  }
  const std::string kind = spec.substr(0, colon);
  const std::string rest = spec.substr(colon + 1);
  if (kind == "polytope") {
    std::vector<double> all;
    std::stringstream ss(rest);
    std::string vert;
    int count = 0;
    while (std::getline(ss, vert, ';')) {
      auto v = ParseNumbers(vert, spec);
      RequireCount(v, 3, spec, "x,y,z per vertex, vertices separated by ';'");
      all.insert(all.end(), v.begin(), v.end());
      ++count;
    }
    return Polytope(Eigen::Map<Eigen::Matrix3Xd>(all.data(), 3, count));
  }
  const auto v = ParseNumbers(rest, spec);
  if (kind == "box") {
    RequireCount(v, 3, spec, "half-extents a,b,c");
    return Box({v[0], v[1], v[2]});
  }
  if (kind == "sphere") {
    RequireCount(v, 1, spec, "radius");
    return Sphere(v[0]);
  }
  if (kind == "cylinder") {
    RequireCount(v, 2, spec, "radius,length");
    return Cylinder(v[0], v[1]);
  }
  if (kind == "capsule") {
    RequireCount(v, 2, spec, "radius,length");
    return Capsule(v[0], v[1]);
  }
  if (kind == "ellipsoid") {
    RequireCount(v, 3, spec, "semi-axes a,b,c");
    return Ellipsoid({v[0], v[1], v[2]});
  }
  if (kind == "superellipsoid") {
    RequireCount(v, 4, spec, "semi-axes a,b,c and even exponent p");
    if (v[3] != std::floor(v[3]))
      throw std::invalid_argument("shape '" + spec + "': p must be an integer");
    // Range check before the cast: a double beyond int's range makes the cast undefined.
    if (v[3] < 2.0 || v[3] > kMaxSuperellipsoidExponent) {
      throw std::invalid_argument("shape '" + spec + "': p must be even and in [2, " +
                                  std::to_string(kMaxSuperellipsoidExponent) + "]");
    }
    return Superellipsoid({v[0], v[1], v[2]}, static_cast<int>(v[3]));
  }
  throw std::invalid_argument("shape '" + spec + "': unknown kind '" + kind +
                              "' (box, sphere, cylinder, capsule, ellipsoid, superellipsoid, "
                              "polytope)");
}

namespace {
// Shortest text that reads back as the same double.
std::string Num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}
}  // namespace

std::string Shape::Spec() const {
  std::ostringstream os;
  os << ShapeKindName(kind_) << ":";
  switch (kind_) {
    case ShapeKind::kBox:
    case ShapeKind::kEllipsoid:
      os << Num(size_[0]) << "," << Num(size_[1]) << "," << Num(size_[2]);
      break;
    case ShapeKind::kSuperellipsoid:
      os << Num(size_[0]) << "," << Num(size_[1]) << "," << Num(size_[2]) << "," << exponent_;
      break;
    case ShapeKind::kSphere:
      os << Num(radius_);
      break;
    case ShapeKind::kCylinder:
    case ShapeKind::kCapsule:
      os << Num(radius_) << "," << Num(length_);
      break;
    case ShapeKind::kPolytope:
      for (int i = 0; i < vertices_.cols(); ++i) {
        os << (i ? ";" : "") << Num(vertices_(0, i)) << "," << Num(vertices_(1, i)) << ","
           << Num(vertices_(2, i));
      }
      break;
    case ShapeKind::kPolynomialSet:
      os << polys_.size() << " inequalities";
      break;
  }
  return os.str();
}

}  // namespace spatialchain
