// Signed distance from a point to a convex link shape, with the closest surface point, the unit
// normal and the derivative with respect to the shape's pose — what NEO's velocity dampers need
// (ḋ = d_pose · [v world; ω body] of the link, i.e. −n̂ᵀ times the velocity of the closest point).
//
// Exact (closed form) for sphere, capsule, box and cylinder; exact by enumeration of facets,
// edges and vertices for polytopes (full-dimensional ones; facets as Shape computes them).
// Ellipsoids and superellipsoids are iterative:
//  - point outside: min ‖x − y‖ s.t. Σ|x_i/a_i|^p ≤ 1 is convex and separable for a fixed
//    multiplier μ, so x(μ) comes from three monotone scalar Newton solves and μ from a
//    bracketed Newton/bisection on the constraint; converged when the constraint residual
//    |Σ|x_i/a_i|^p − 1| ≤ tolerance (about tolerance · a / p in distance).
//  - point inside (non-convex): damped Newton on the Lagrange system from seven seeds (radial
//    projection and the six axis-ray hits), the nearest stationary point wins; converged when
//    the Lagrange residual ≤ tolerance · a. A local method: documented, and tested against
//    sampling in tests/formulation/test_closest_point.cc.
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/shape.h"

namespace spatialchain {

struct ClosestPointOptions {
  double tolerance = 1e-13;  // iterative kinds only (see above)
  int max_iterations = 100;  // per scalar / Newton solve

  bool IsValid(std::string* why) const;
};

struct ShapePointDistance {
  double distance = 0.0;                              // signed: > 0 outside the shape, < 0 inside
  Eigen::Vector3d closest = Eigen::Vector3d::Zero();  // nearest surface point, world frame
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, from the shape toward the point
  // ∂distance/∂[dp (world); dθ (body)] of the pose passed in (README "Conventions"); the
  // derivative with respect to the point is `normal`.
  Eigen::Matrix<double, 1, 6> d_pose = Eigen::Matrix<double, 1, 6>::Zero();
  bool converged = true;  // false when an iterative solve missed the tolerance
  int iterations = 0;     // Newton steps of the iterative kinds (0 for the exact ones)
};

// Distance from world `point` to `shape` placed at world `pose` (world ← shape frame).
// Throws std::invalid_argument for kPolynomialSet, a polytope without facets, or bad options.
ShapePointDistance DistanceToShape(const Shape& shape, const Eigen::Isometry3d& pose,
                                   const Eigen::Vector3d& point,
                                   const ClosestPointOptions& options = ClosestPointOptions());

// Same for a link shape: `link_pose` is world ← link, the shape sits at link_pose · origin, and
// d_pose is with respect to the link's pose, ready for the link Jacobian.
ShapePointDistance DistanceToShape(const PlacedShape& placed, const Eigen::Isometry3d& link_pose,
                                   const Eigen::Vector3d& point,
                                   const ClosestPointOptions& options = ClosestPointOptions());

}  // namespace spatialchain
