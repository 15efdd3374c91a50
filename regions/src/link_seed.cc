#include "spatialchain/regions/link_seed.h"

#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace spatialchain {

bool LinkSeed::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (!p1.allFinite() || !p2.allFinite()) {
    msg << "expected finite segment ends, got (" << p1.transpose() << ") and (" << p2.transpose()
        << ")";
  } else if (!box.allFinite() || box.x() < 0.0 || box.y() <= 0.0 || box.z() <= 0.0) {
    msg << "expected box (a, b, c) with a >= 0, b > 0, c > 0, got (" << box.transpose() << ")";
  } else if ((p2 - p1).norm() < kPointSeedLength && box.x() <= 0.0) {
    msg << "expected a > 0 for a point seed (zero-length segment), got a = " << box.x();
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

Eigen::Matrix3d SegmentFrame(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  const Eigen::Vector3d delta = p2 - p1;
  const double length = delta.norm();
  const Eigen::Vector3d d =
      length < kPointSeedLength ? Eigen::Vector3d::UnitX().eval() : Eigen::Vector3d(delta / length);
  Eigen::Vector3d h(d.y(), -d.x(), 0.0);
  const double hn = h.norm();
  if (hn < 1e-9) {
    h = -Eigen::Vector3d::UnitX();
  } else {
    h /= hn;
  }
  Eigen::Matrix3d axes;
  axes.col(0) = d;
  axes.col(1) = h;
  axes.col(2) = d.cross(h).normalized();
  return axes;
}

LocalBox MakeLocalBox(const LinkSeed& seed) {
  std::string why;
  if (!seed.IsValid(&why)) throw std::invalid_argument("LinkSeed: " + why);
  LocalBox box;
  box.center = 0.5 * (seed.p1 + seed.p2);
  box.axes = SegmentFrame(seed.p1, seed.p2);
  box.seed_length = (seed.p2 - seed.p1).norm();
  box.half_extents =
      Eigen::Vector3d(0.5 * box.seed_length + seed.box.x(), seed.box.y(), seed.box.z());
  return box;
}

Eigen::Matrix<double, 3, 8> LocalBox::Corners(double grow) const {
  Eigen::Matrix<double, 3, 8> corners;
  const Eigen::Vector3d e = half_extents.array() + grow;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d s((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
    corners.col(k) = center + axes * s.cwiseProduct(e);
  }
  return corners;
}

}  // namespace spatialchain
