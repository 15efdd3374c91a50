// A point cloud with a k-d tree over it (nanoflann), built once per control tick and shared,
// read-only, by every link's region query. Queries are const and thread-safe.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/regions/point_cloud.h"

namespace spatialchain {

class KdTreeCloud {
 public:
  KdTreeCloud();  // empty cloud
  explicit KdTreeCloud(PointCloud cloud);
  ~KdTreeCloud();
  KdTreeCloud(KdTreeCloud&&) noexcept;
  KdTreeCloud& operator=(KdTreeCloud&&) noexcept;
  KdTreeCloud(const KdTreeCloud&) = delete;
  KdTreeCloud& operator=(const KdTreeCloud&) = delete;

  // Replaces the cloud and rebuilds the tree (once per tick). Throws std::invalid_argument for
  // a non-finite point.
  void Rebuild(PointCloud cloud);

  const PointCloud& cloud() const;
  int size() const;
  bool empty() const { return size() == 0; }
  Eigen::Vector3d point(int i) const;

  // The min(k, size) nearest points, by ascending distance (ties: lower index first).
  // Returns their number; `sq_dists` (optional) gets squared distances.
  int Nearest(const Eigen::Vector3d& query, int k, std::vector<int>* indices,
              std::vector<double>* sq_dists = nullptr) const;
  // Every point with ‖p − query‖ ≤ radius, by ascending distance (ties: lower index first).
  void RadiusSearch(const Eigen::Vector3d& query, double radius, std::vector<int>* indices,
                    std::vector<double>* sq_dists = nullptr) const;
  // Every point inside or on the axis-aligned box, by ascending index.
  void PointsInAlignedBox(const Eigen::AlignedBox3d& box, std::vector<int>* indices) const;
  // Every point inside or on the oriented box {center + axes·y : |y_i| ≤ half_extents_i}
  // (`axes`: orthonormal columns), by ascending index.
  void PointsInBox(const Eigen::Vector3d& center, const Eigen::Matrix3d& axes,
                   const Eigen::Vector3d& half_extents, std::vector<int>* indices) const;
  // The same points in the tree's storage order (not sorted: a dense crop reads contiguous
  // memory and skips the sort), each with its world coordinates and its box-frame coordinates
  // axesᵀ(p − center).
  void PointsInBox(const Eigen::Vector3d& center, const Eigen::Matrix3d& axes,
                   const Eigen::Vector3d& half_extents, std::vector<int>* indices,
                   std::vector<Eigen::Vector3d>* world, std::vector<Eigen::Vector3d>* local) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
