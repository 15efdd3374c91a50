// Bounded convex polytopes from half-spaces: V-representation, irredundant H-representation,
// facets, volume and centroid. Computed with CGAL in the .cc (GPL-3.0-or-later, see README).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace spatialchain {

struct Polytope {
  Eigen::MatrixX3d A;  // {x : A x ≤ b}, unit rows, no redundant row
  Eigen::VectorXd b;
  std::vector<int> rows;                // rows[j]: index of row j in the input
  Eigen::Matrix3Xd vertices;            // one vertex per column, no duplicates
  std::vector<std::vector<int>> faces;  // faces[j]: vertices of the facet of row j,
                                        // counter-clockwise seen from outside
  double volume = 0.0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // centroid (strictly inside)
};

// Intersects {x : A x ≤ b} given a point with A·interior < b (strictly). Rows need not be
// unit; zero rows are dropped when 0 ≤ b. Redundant rows (also duplicates and rows that only
// touch the polytope in an edge or a vertex) are removed. Returns false, with the reason in
// `why`, when `interior` is not strictly inside, the intersection is unbounded, or the input is
// not finite. Vertices closer than `merge_tolerance` are merged.
bool IntersectHalfspaces(const Eigen::MatrixX3d& A, const Eigen::VectorXd& b,
                         const Eigen::Vector3d& interior, Polytope* out, std::string* why,
                         double merge_tolerance = 1e-9);

// The box {origin + axes·y : lo ≤ y ≤ hi} (axes: right-handed orthonormal columns, lo < hi) in
// the same form, without CGAL: rows +axis_0, −axis_0, +axis_1, … (rows = 0…5), vertices
// origin + axes·(y_0, y_1, y_2) with y_i = hi_i when bit i of the vertex index is set.
Polytope BoxPolytope(const Eigen::Vector3d& origin, const Eigen::Matrix3d& axes,
                     const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
// The same into `out`, reusing its storage (no allocation once it held a box).
void BoxPolytope(const Eigen::Vector3d& origin, const Eigen::Matrix3d& axes,
                 const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Polytope* out);

}  // namespace spatialchain
