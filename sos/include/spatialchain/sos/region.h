// A convex free region {x : A x ≤ b} in world coordinates with its scaling centre c.
//
// In the paper's region frame s (origin at c, axes = world) the region is {x : g − F x ≥ 0} with
// F = A and g = b − A c > 0, and the region scaled by α about c is {x : α g − F x ≥ 0}.
#pragma once

#include <string>

#include <Eigen/Core>

namespace spatialchain {

struct ConvexRegion {
  Eigen::MatrixX3d A;  // one face normal per row (any scale)
  Eigen::VectorXd b;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();

  int num_faces() const { return static_cast<int>(A.rows()); }
  // g_j = b_j − A_j c (the paper's g), > 0 for a valid region.
  double g(int j) const { return b[j] - A.row(j).dot(center); }

  // True when A and b have matching sizes (≥ 4 faces), everything is finite, no row of A is
  // zero, the centre lies strictly inside (g > 0) and the region is bounded.
  bool IsValid(std::string* why) const;

  // Region with the given centre, or (centre absent) the polytope's centroid. Throws
  // std::invalid_argument with the reason when the result is not valid.
  static ConvexRegion FromHalfspaces(const Eigen::MatrixX3d& A, const Eigen::VectorXd& b);
  static ConvexRegion FromHalfspaces(const Eigen::MatrixX3d& A, const Eigen::VectorXd& b,
                                     const Eigen::Vector3d& center);
};

// True when {x : A x ≤ b} has no recession direction (A d ≤ 0 only for d = 0): rank A = 3 and
// no edge direction ±(A_i × A_j) of the recession cone satisfies A d ≤ 0.
// Does not allocate for up to 64 faces unless it fails (the reason is a string).
bool IsBoundedPolyhedron(const Eigen::Ref<const Eigen::MatrixX3d>& A, std::string* why = nullptr);

// ConvexRegion{A, b, center}.IsValid(why) without the copy (A, b may be blocks of larger
// buffers); allocation-free as IsBoundedPolyhedron.
bool IsValidRegion(const Eigen::Ref<const Eigen::MatrixX3d>& A,
                   const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::Vector3d& center,
                   std::string* why = nullptr);

// Vertices, volume and centroid of the bounded polytope {x : A x ≤ b}, by brute-force vertex
// enumeration over triples of planes (fine for the tens of faces of a free region) and a fan
// triangulation of each facet. Throws std::invalid_argument when the set is unbounded, empty or
// flat.
struct PolytopeGeometry {
  Eigen::Matrix3Xd vertices;
  double volume = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};
PolytopeGeometry ComputePolytopeGeometry(const Eigen::MatrixX3d& A, const Eigen::VectorXd& b);

}  // namespace spatialchain
