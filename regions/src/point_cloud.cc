#include "spatialchain/regions/point_cloud.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace spatialchain {

void CropToSphere(const PointCloud& cloud, const Eigen::Vector3d& center, double radius,
                  PointCloud* out) {
  if (!(radius >= 0.0) || !std::isfinite(radius)) {
    throw std::invalid_argument("CropToSphere: expected a finite radius >= 0, got " +
                                std::to_string(radius));
  }
  if (out == &cloud) throw std::invalid_argument("CropToSphere: expected out != &cloud");
  const double r2 = radius * radius;
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    if ((cloud.col(i) - center).squaredNorm() <= r2) ++n;
  }
  out->resize(3, n);
  n = 0;
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    if ((cloud.col(i) - center).squaredNorm() <= r2) out->col(n++) = cloud.col(i);
  }
}

PointCloud CropToSphere(const PointCloud& cloud, const Eigen::Vector3d& center, double radius) {
  PointCloud out;
  CropToSphere(cloud, center, radius, &out);
  return out;
}

void AppendCloud(const PointCloud& more, PointCloud* cloud) {
  const Eigen::Index n = cloud->cols();
  cloud->conservativeResize(3, n + more.cols());
  cloud->rightCols(more.cols()) = more;
}

void RemoveNonFinite(PointCloud* cloud) {
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < cloud->cols(); ++i) {
    if (cloud->col(i).allFinite()) {
      if (n != i) cloud->col(n) = cloud->col(i);
      ++n;
    }
  }
  cloud->conservativeResize(3, n);
}

}  // namespace spatialchain
