// Knows when a controller makes no progress: progress along the reference below a threshold
// over a time window while its commands are not stops (a robot that stands still with every
// solve "solved"). Also keeps the base's own path, so a recovery can back off along it.
#pragma once

#include <deque>
#include <vector>

#include <Eigen/Core>

namespace spatialchain {

struct StuckMonitorOptions {
  double window = 4.0;     // [s]
  double progress = 0.1;   // [m] needed within the window
  // ... unless the tracked point moved this far from where the window began (a detour that
  // makes no progress along the reference yet is not stuck).
  double displacement = 0.3;
  double path_step = 0.05;  // spacing of the remembered own path [m]
};

class StuckMonitor {
 public:
  explicit StuckMonitor(StuckMonitorOptions options = {}) : options_(options) {}
  void Reset();
  // One tick: time, progress along the reference, the tracked point, whether the command of
  // the previous tick moved. Returns true once per stuck event (then the window restarts).
  bool Update(double time, double progress, const Eigen::Vector2d& point, bool moving);
  // The point `distance` back along the remembered own path (the oldest one when shorter).
  Eigen::Vector2d BackAlongPath(double distance) const;

 private:
  struct Sample {
    double time, progress;
    Eigen::Vector2d point;
  };
  StuckMonitorOptions options_;
  std::deque<Sample> window_;
  std::vector<Eigen::Vector2d> path_;
};

}  // namespace spatialchain
