#include "spatialchain/control/base_clearance.h"

#include <algorithm>
#include <limits>

namespace spatialchain::internal {

BasePlane ClosestBasePlane(const Eigen::AlignedBox3d& base_box, const Eigen::Isometry3d& base_pose,
                           const Eigen::Matrix3Xd& points, const Eigen::VectorXd& radii,
                           double margin, Eigen::Matrix3Xd* scratch) {
  // Faces in the base frame: outward normal (axis, sign) and its offset along it.
  constexpr int kAxis[5] = {0, 0, 1, 1, 2};
  constexpr double kSign[5] = {1.0, -1.0, 1.0, -1.0, 1.0};
  // base_pose⁻¹ * points (base frame) as Eigen's Transform product computes it, in `scratch`.
  Eigen::Matrix3Xd own;
  Eigen::Matrix3Xd& local = scratch ? *scratch : own;
  const Eigen::Isometry3d inverse = base_pose.inverse();
  local = inverse.translation().replicate(1, points.cols());
  local.noalias() += inverse.linear() * points;
  BasePlane best;
  best.separation = -std::numeric_limits<double>::infinity();
  for (int f = 0; f < 5; ++f) {
    const int a = kAxis[f];
    const double face = kSign[f] > 0 ? base_box.max()[a] : -base_box.min()[a];
    double s = std::numeric_limits<double>::infinity();
    for (int i = 0; i < local.cols(); ++i)
      s = std::min(s, kSign[f] * local(a, i) - radii[i] - face);
    if (s <= best.separation) continue;
    best.separation = s;
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[a] = kSign[f];
    best.normal = base_pose.linear() * n;
    // n·(x − t) ≥ face + min(margin, s) in the base frame, written in the world.
    best.offset = best.normal.dot(base_pose.translation()) + face + std::min(margin, s);
  }
  return best;
}

}  // namespace spatialchain::internal
