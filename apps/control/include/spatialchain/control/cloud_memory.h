// A short memory of the perceived cloud for a static world: points seen within the last
// `duration` seconds are kept (one per voxel) and handed back with each new cloud, so that what
// a sensor with a limited field of view or occlusion no longer sees this tick still bounds the
// free regions. Without it a lidar that sees ±44° loses a cube from its cloud as the cube's
// elevation passes 45° (the arm rises above the scanner) and the regions let the arm into it.
// Not for moving obstacles: a moved obstacle's remembered points stay until they age out
// (points the caller flags as moving are never remembered).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>

#include <Eigen/Core>

#include "spatialchain/regions/point_cloud.h"

namespace spatialchain {

struct CloudMemoryOptions {
  double duration = 0.0;     // [s]; 0: no memory (this tick's cloud only)
  double resolution = 0.05;  // voxel edge [m]: one remembered point per voxel
  // Cap on remembered voxels (a bound on memory and on the regions' cloud); new voxels beyond
  // it are not remembered until old ones age out or leave the range.
  int max_voxels = 1000000;
  bool IsValid(std::string* why) const;
};

class CloudMemory {
 public:
  explicit CloudMemory(CloudMemoryOptions options = {});

  // Remembers `cloud` (world frame, seen at `time`) and writes to `out` the cloud followed by
  // the remembered points of every voxel that holds no point of this cloud, seen at most
  // `duration` ago and at most `range` (horizontal) from `centre`. Voxels older than that, or
  // farther than range + 1 m, are forgotten. Points for which `moving(p)` is true and
  // non-finite points are not remembered. Deterministic for a given sequence of calls.
  void Update(double time, const PointCloud& cloud, const Eigen::Vector2d& centre, double range,
              const std::function<bool(const Eigen::Vector3d&)>& moving, PointCloud* out);

  std::size_t size() const { return voxels_.size(); }
  void Clear() { voxels_.clear(); }

 private:
  struct Voxel {
    Eigen::Vector3d point;  // the latest point seen in the voxel
    double seen_at = 0.0;
    std::uint64_t tick = 0;  // the Update call that last saw it
  };
  bool Key(const Eigen::Vector3d& p, std::int64_t* key) const;

  CloudMemoryOptions options_;
  std::unordered_map<std::int64_t, Voxel> voxels_;
  std::uint64_t tick_ = 0;
};

}  // namespace spatialchain
