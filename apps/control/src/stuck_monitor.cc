#include "spatialchain/control/stuck_monitor.h"

namespace spatialchain {

void StuckMonitor::Reset() {
  window_.clear();
  path_.clear();
}

bool StuckMonitor::Update(double time, double progress, const Eigen::Vector2d& point,
                          bool moving) {
  if (path_.empty() || (point - path_.back()).norm() >= options_.path_step) path_.push_back(point);
  if (!moving) {
    // A stopped robot is held by its safety fallback, not stuck in a pocket of the task.
    window_.clear();
    return false;
  }
  window_.push_back({time, progress, point});
  while (window_.size() > 1 && time - window_[1].time >= options_.window) window_.pop_front();
  if (time - window_.front().time < options_.window) return false;
  if (progress - window_.front().progress >= options_.progress) return false;
  for (const Sample& s : window_) {
    if ((s.point - window_.front().point).norm() >= options_.displacement) return false;
  }
  window_.clear();
  return true;
}

Eigen::Vector2d StuckMonitor::BackAlongPath(double distance) const {
  if (path_.empty()) return Eigen::Vector2d::Zero();
  double walked = 0.0;
  for (std::size_t i = path_.size() - 1; i > 0; --i) {
    walked += (path_[i] - path_[i - 1]).norm();
    if (walked >= distance) return path_[i - 1];
  }
  return path_.front();
}

}  // namespace spatialchain
