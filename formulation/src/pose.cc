#include "spatialchain/formulation/pose.h"

namespace spatialchain {

PoseVector ToPoseVector(const Eigen::Isometry3d& T) {
  PoseVector x;
  x.head<3>() = T.translation();
  Eigen::Quaterniond q(T.rotation());
  q.normalize();
  x.tail<4>() = q.coeffs();  // Eigen stores (x, y, z, w)
  return x;
}

Eigen::Isometry3d ToIsometry(const ConstVectorRef& x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = PoseQuaternion(x).normalized().toRotationMatrix();
  T.translation() = x.head<3>();
  return T;
}

Eigen::Isometry3d IsometryFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = xyz;
  return T;
}

}  // namespace spatialchain
