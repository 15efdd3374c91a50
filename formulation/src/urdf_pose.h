// A urdfdom pose as an isometry (private to the formulation sources that read URDF).
#pragma once

#include <urdf_model/pose.h>
#include <Eigen/Geometry>

namespace spatialchain {
namespace internal {

inline Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

}  // namespace internal
}  // namespace spatialchain
