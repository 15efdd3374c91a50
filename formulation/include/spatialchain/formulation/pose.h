// Conversions between Eigen isometries and the 7-number pose coordinates
// [px py pz qx qy qz qw] used by every knot of the spatial chain.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/ocp/state_space.h"

namespace spatialchain {

using PoseVector = Eigen::Matrix<double, 7, 1>;

PoseVector ToPoseVector(const Eigen::Isometry3d& T);
Eigen::Isometry3d ToIsometry(const ConstVectorRef& x);  // x has 7 coordinates
inline Eigen::Quaterniond PoseQuaternion(const ConstVectorRef& x) {
  return Eigen::Quaterniond(x[6], x[3], x[4], x[5]);
}
// Isometry from URDF-style xyz + roll/pitch/yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Isometry3d IsometryFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

}  // namespace spatialchain
