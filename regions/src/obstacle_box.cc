#include "spatialchain/regions/obstacle_box.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace spatialchain {

bool ObstacleBox::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (!center.allFinite()) {
    msg << "expected a finite center, got " << center.transpose();
  } else if (!half_extents.allFinite() || (half_extents.array() < 0.0).any()) {
    msg << "expected finite half_extents >= 0, got " << half_extents.transpose();
  } else if (!std::isfinite(yaw)) {
    msg << "expected a finite yaw, got " << yaw;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

Eigen::Matrix3d ObstacleBox::Rotation() const {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

bool ObstacleBox::Contains(const Eigen::Vector3d& x, double tolerance) const {
  const Eigen::Vector3d local = Rotation().transpose() * (x - center);
  return (local.cwiseAbs().array() <= half_extents.array() + tolerance).all();
}

Eigen::Matrix<double, 3, 8> ObstacleBox::Corners() const {
  const Eigen::Matrix3d R = Rotation();
  Eigen::Matrix<double, 3, 8> corners;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d s((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
    corners.col(k) = center + R * s.cwiseProduct(half_extents);
  }
  return corners;
}

void SampleBoxSurface(const ObstacleBox& box, double resolution, PointCloud* out) {
  std::string why;
  if (!box.IsValid(&why)) throw std::invalid_argument("SampleBoxSurface: " + why);
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("SampleBoxSurface: expected resolution > 0, got " +
                                std::to_string(resolution));
  }
  // Grid of n_i equal intervals per axis; the surface samples are the grid nodes with at least
  // one index on its boundary (0 or n_i), i.e. the union of the six face grids, each node once.
  int n[3];
  for (int i = 0; i < 3; ++i) {
    // Fewest intervals whose computed spacing is ≤ resolution (exactly, no rounding slack).
    const double length = 2.0 * box.half_extents[i];
    n[i] = static_cast<int>(std::ceil(length / resolution));
    while (n[i] > 0 && length / n[i] > resolution) ++n[i];
    while (n[i] > 1 && length / (n[i] - 1) <= resolution) --n[i];
  }
  auto coord = [&](int axis, int k) {
    return n[axis] == 0 ? 0.0
                        : -box.half_extents[axis] + 2.0 * box.half_extents[axis] * k / n[axis];
  };
  auto boundary = [&](int axis, int k) { return k == 0 || k == n[axis]; };
  long count = 0;
  for (int ix = 0; ix <= n[0]; ++ix) {
    for (int iy = 0; iy <= n[1]; ++iy) {
      const bool on = boundary(0, ix) || boundary(1, iy);
      count += on ? n[2] + 1 : (n[2] == 0 ? 1 : 2);
    }
  }
  const Eigen::Matrix3d R = box.Rotation();
  const Eigen::Index start = out->cols();
  out->conservativeResize(3, start + count);
  Eigen::Index col = start;
  for (int ix = 0; ix <= n[0]; ++ix) {
    for (int iy = 0; iy <= n[1]; ++iy) {
      const bool on = boundary(0, ix) || boundary(1, iy);
      const int step = on || n[2] == 0 ? 1 : n[2];
      for (int iz = 0; iz <= n[2]; iz += step) {
        out->col(col++) =
            box.center + R * Eigen::Vector3d(coord(0, ix), coord(1, iy), coord(2, iz));
      }
    }
  }
}

PointCloud SampleBoxSurfaces(const std::vector<ObstacleBox>& boxes, double resolution) {
  PointCloud cloud(3, 0);
  for (const ObstacleBox& box : boxes) SampleBoxSurface(box, resolution, &cloud);
  return cloud;
}

double SurfaceCoveringRadius(double resolution) { return resolution * std::sqrt(0.5); }

}  // namespace spatialchain
