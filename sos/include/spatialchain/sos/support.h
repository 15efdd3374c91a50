// Support functions of link shapes placed in a body frame, exact and smoothed.
#pragma once

#include <Eigen/Core>

#include "spatialchain/formulation/shape.h"

namespace spatialchain {

// h(u) = max_{x ∈ W} u·x over the shape placed in the body frame (x = R_o x_s + p_o) and the
// maximiser x* (body frame), which is also ∇h(u) wherever h is differentiable. Convex shapes.
double PlacedSupport(const PlacedShape& placed, const Eigen::Vector3d& u_body,
                     Eigen::Vector3d* argmax_body = nullptr);

// Smooth over-approximation h ≤ h_δ ≤ h + δ‖u‖ of the shape's own support function (shape
// frame), positively homogeneous, with its gradient. Kinks smoothed: box (Σ a_i|u_i|), cylinder
// and capsule (|u·axis|, ‖u_⊥‖) by √(·² + ε²‖u‖²); polytope by a log-sum-exp over the vertices.
// Sphere, ellipsoid and superellipsoid are already smooth (u ≠ 0) and returned exactly.
// δ = 0 gives the exact support function. Convex kinds only; δ ≥ 0.
double SmoothSupport(const Shape& shape, const Eigen::Vector3d& u, double delta,
                     Eigen::Vector3d* gradient);

// The same for a shape placed in the body frame.
double PlacedSmoothSupport(const PlacedShape& placed, const Eigen::Vector3d& u_body, double delta,
                           Eigen::Vector3d* gradient_body);

}  // namespace spatialchain
