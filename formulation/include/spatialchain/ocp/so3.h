// SO(3) helpers shared by the pose manifold and every pose-valued model.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spatialchain::so3 {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v);
// Exp(φ) as a unit quaternion / rotation matrix.
Eigen::Quaterniond ExpQuat(const Eigen::Vector3d& phi);
// Log of a unit quaternion, angle in [0, π] (q and -q give the same result).
Eigen::Vector3d LogQuat(const Eigen::Quaterniond& q);
// Right Jacobian Jr(φ): Exp(φ + δ) ≈ Exp(φ) Exp(Jr(φ) δ), and its inverse.
Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& phi);
Eigen::Matrix3d RightJacobianInverse(const Eigen::Vector3d& phi);

}  // namespace spatialchain::so3
