// Moving obstacles from the clouds alone: the points of each tick are clustered on a floor grid
// (8-connected occupied cells), clusters are matched to the previous tick's by centre and size,
// and each keeps a smoothed velocity. What a controller can know of a crowd without the world.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/regions/point_cloud.h"

namespace spatialchain {

struct ObstacleTrackerOptions {
  double cell = 0.1;          // floor grid of the clustering [m]
  double max_speed = 1.0;     // gate: a match moved at most max_speed · dt (+ one cell) [m/s]
  double size_change = 0.15;  // gate: footprint extents differ by at most this [m]
  double smoothing = 0.4;     // velocity ← velocity + smoothing · (measured − velocity)
  int min_age = 3;            // matched this many ticks before its velocity is trusted
  double min_speed = 0.05;    // slower clusters count as static [m/s]
  bool IsValid(std::string* why) const;
};

struct TrackedObstacle {
  Eigen::Vector2d lo, hi;  // footprint (axis-aligned box of its points in the floor plane)
  double z_lo = 0.0, z_hi = 0.0;
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  int age = 0;           // consecutive ticks matched
  bool clipped = false;  // touches the edge of perception: footprint and velocity unreliable
  Eigen::Vector2d centre() const { return 0.5 * (lo + hi); }
  // Trusted and faster than min_speed.
  bool moving(const ObstacleTrackerOptions& o) const;
};

class ObstacleTracker {
 public:
  explicit ObstacleTracker(ObstacleTrackerOptions options = {});
  void Reset();
  // One tick: the cloud, the sensor origins and the radius of perception about the first one
  // (points near that sphere mark their cluster clipped).
  void Update(double time, const PointCloud& cloud, const Eigen::Vector3d& origin, double radius);
  const std::vector<TrackedObstacle>& obstacles() const { return current_; }
  const ObstacleTrackerOptions& options() const { return options_; }

 private:
  void Cluster(const PointCloud& cloud, const Eigen::Vector3d& origin, double radius);
  void Match(double dt);

  ObstacleTrackerOptions options_;
  std::vector<TrackedObstacle> current_, previous_;
  double last_time_ = 0.0;
  bool has_previous_ = false;
  // Scratch of the clustering (kept across ticks).
  std::unordered_map<std::int64_t, int> cell_label_;
  std::vector<int> parent_;
  std::vector<std::int64_t> point_cell_;
  std::unordered_map<int, int> root_obstacle_;
};

}  // namespace spatialchain
