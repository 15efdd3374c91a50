// Link shapes in their body frame: exact support functions for the convex ones, a polynomial
// description (consumed by sos/) for all, and a bounding box for sampling and ground truth.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spatialchain {

enum class ShapeKind {
  kBox,             // |x_i| ≤ a_i (half-extents)
  kSphere,          // ‖x‖ ≤ r
  kCylinder,        // axis = body z, x²+y² ≤ r², |z| ≤ length/2
  kCapsule,         // points within r of the segment z ∈ [-length/2, length/2]
  kEllipsoid,       // Σ (x_i/a_i)² ≤ 1 (semi-axes)
  kSuperellipsoid,  // Σ |x_i/a_i|^p ≤ 1, p even ≥ 2 (p = 2: ellipsoid)
  kPolytope,        // convex hull of vertices
  kPolynomialSet,   // {x : f_1(x) ≥ 0, …, f_m(x) ≥ 0}, not necessarily convex
};

const char* ShapeKindName(ShapeKind kind);

// One monomial c · x^ex y^ey z^ez; a polynomial is a list of them.
struct Monomial3 {
  double coefficient = 0.0;
  int ex = 0, ey = 0, ez = 0;
};
using Polynomial3Terms = std::vector<Monomial3>;

// Largest superellipsoid exponent: beyond it the shape is a box to the last digit and
// a^p overflows for semi-axes above ~1e4.
inline constexpr int kMaxSuperellipsoidExponent = 64;
// Largest exponent of one variable in a polynomial-set monomial (same reason).
inline constexpr int kMaxMonomialExponent = 64;
// Most vertices of a polytope link shape: the facet search runs over vertex triples (cubic), and
// the support function and closest-point code iterate over every vertex. Convex-decomposition
// tools give far fewer (V-HACD: 64 per hull by default).
inline constexpr int kMaxPolytopeVertices = 128;

class Shape {
 public:
  static Shape Box(const Eigen::Vector3d& half_extents);
  static Shape Sphere(double radius);
  static Shape Cylinder(double radius, double length);
  static Shape Capsule(double radius, double length);
  static Shape Ellipsoid(const Eigen::Vector3d& semi_axes);
  static Shape Superellipsoid(const Eigen::Vector3d& semi_axes, int exponent);
  static Shape Polytope(const Eigen::Matrix3Xd& vertices);
  // `bounds` is a box (half-extents) known to contain the set; it is used for sampling.
  static Shape PolynomialSet(std::vector<Polynomial3Terms> inequalities,
                             const Eigen::Vector3d& bounds);

  // Parses the command-line SPEC strings: "box:a,b,c" (half-extents), "sphere:r",
  // "cylinder:r,length", "capsule:r,length", "ellipsoid:a,b,c", "superellipsoid:a,b,c,p",
  // "polytope:x1,y1,z1;x2,y2,z2;…". Throws std::invalid_argument naming what is wrong.
  static Shape Parse(const std::string& spec);
  std::string Spec() const;  // inverse of Parse (for convex kinds)

  ShapeKind kind() const { return kind_; }
  bool IsConvex() const { return kind_ != ShapeKind::kPolynomialSet; }

  // h(u) = max_{x ∈ W} u·x and, when asked, a maximiser x*. Convex kinds only (throws for
  // kPolynomialSet). For polytopes the maximiser is the first maximising vertex.
  double Support(const Eigen::Vector3d& u, Eigen::Vector3d* argmax = nullptr) const;

  // The shape as conv(points) ⊕ ball(radius) when it has that form exactly: box (8 corners,
  // r = 0), polytope (its vertices, r = 0), sphere (centre, r), capsule (segment ends, r).
  // Then h(u) = max_i u·points_i + radius ‖u‖, a maximum of smooth functions — the split the
  // collision form "vertices" uses to avoid the kinks of h. False for the other kinds.
  bool Generators(Eigen::Matrix3Xd* points, double* radius) const;
  // Axis-aligned box (body frame) containing the shape.
  Eigen::AlignedBox3d BoundingBox() const;
  // True when the body-frame point lies in the shape.
  bool Contains(const Eigen::Vector3d& x, double tolerance = 0.0) const;
  // The inequalities f_i(x) ≥ 0 that describe the shape for the SOS route (box: 6 linear
  // ones, polytope: its facets when built from vertices via the supplied facets, etc.).
  const std::vector<Polynomial3Terms>& polynomial_inequalities() const { return polys_; }

  const Eigen::Vector3d& size() const { return size_; }  // half-extents / semi-axes / bounds
  double radius() const { return radius_; }
  double length() const { return length_; }
  int exponent() const { return exponent_; }
  const Eigen::Matrix3Xd& vertices() const { return vertices_; }

 private:
  Shape() = default;
  void BuildPolynomials();

  ShapeKind kind_ = ShapeKind::kSphere;
  Eigen::Vector3d size_ = Eigen::Vector3d::Zero();
  double radius_ = 0.0;
  double length_ = 0.0;
  int exponent_ = 2;
  Eigen::Matrix3Xd vertices_;
  std::vector<Polynomial3Terms> polys_;
};

// A shape placed in a body frame.
struct PlacedShape {
  std::string link;    // URDF link it came from
  std::string source;  // "urdf" or the sidecar file
  Shape shape;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // body frame ← shape frame
};

}  // namespace spatialchain
