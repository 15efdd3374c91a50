// Obstacle point clouds: one world point per column.
#pragma once

#include <Eigen/Core>

namespace spatialchain {

// 3×N, one point per column (world frame, metres). Column-major, so points are contiguous.
using PointCloud = Eigen::Matrix3Xd;

// The points with ‖p − center‖ ≤ radius, in their original order. `out` may not alias `cloud`.
// Throws std::invalid_argument for a negative or non-finite radius.
void CropToSphere(const PointCloud& cloud, const Eigen::Vector3d& center, double radius,
                  PointCloud* out);
PointCloud CropToSphere(const PointCloud& cloud, const Eigen::Vector3d& center, double radius);

// Appends the columns of `more` to `cloud`.
void AppendCloud(const PointCloud& more, PointCloud* cloud);

// Drops columns with a non-finite coordinate (organised PCD clouds use NaN for "no return").
void RemoveNonFinite(PointCloud* cloud);

}  // namespace spatialchain
