#include "spatialchain/control/reference_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace spatialchain {
namespace {

std::vector<double> ArcLengths(const std::vector<Eigen::Vector3d>& path) {
  std::vector<double> s(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i) s[i] = s[i - 1] + (path[i] - path[i - 1]).norm();
  return s;
}

Eigen::Vector3d PointOn(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& s,
                        double arc) {
  if (path.size() == 1 || arc <= 0.0) return path.front();
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (arc <= s[i] || i + 1 == path.size()) {
      const double len = s[i] - s[i - 1];
      const double f = len > 0 ? std::clamp((arc - s[i - 1]) / len, 0.0, 1.0) : 1.0;
      return path[i - 1] + f * (path[i] - path[i - 1]);
    }
  }
  return path.back();
}

// Arc length of the tool reference's vertex closest to each target (targets sit on vertices).
std::vector<double> TargetArcs(const std::vector<Eigen::Vector3d>& reference,
                               const std::vector<TaskTarget>& targets) {
  const auto s = ArcLengths(reference);
  std::vector<double> out;
  std::size_t from = 0;
  for (const auto& t : targets) {
    std::size_t best = from;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t i = from; i < reference.size(); ++i) {
      const double d = (reference[i] - t.tool_pose.translation()).norm();
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    out.push_back(s[best]);
    from = best;
  }
  return out;
}

}  // namespace

namespace {

// CarrotOnPolyline with the path's arc lengths s (ArcLengths) given.
Eigen::Vector3d CarrotOnArcs(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& s,
                             const Eigen::Vector3d& p, double lookahead, double max_arc,
                             double* progress) {
  double best_arc = *progress, best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (s[i] < *progress - 0.5) continue;
    const Eigen::Vector3d d = path[i] - path[i - 1];
    const double len2 = d.squaredNorm();
    const double f = len2 > 0 ? std::clamp((p - path[i - 1]).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double arc = s[i - 1] + f * std::sqrt(len2);
    if (arc < *progress - 0.5) continue;
    const double dist = (path[i - 1] + f * d - p).norm();
    if (dist < best_d) {
      best_d = dist;
      best_arc = arc;
    }
  }
  *progress = std::min(std::max(*progress, best_arc), max_arc);
  return PointOn(path, s, std::min(*progress + lookahead, max_arc));
}

}  // namespace

Eigen::Vector3d CarrotOnPolyline(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p,
                                 double lookahead, double max_arc, double* progress) {
  if (path.empty()) throw std::invalid_argument("CarrotOnPolyline: empty path");
  return CarrotOnArcs(path, ArcLengths(path), p, lookahead, max_arc, progress);
}

ReferenceTracker::ReferenceTracker(const Task& task, const Eigen::Vector3d& start_point)
    : task_(task), reference_(task.reference) {
  if (task.base_task() && reference_.empty()) {
    reference_ = {start_point, Eigen::Vector3d(task.goal.x(), task.goal.y(), 0.0)};
  }
  if (!task.base_task() && (reference_.empty() || task.targets.empty())) {
    throw std::invalid_argument("a tool_targets task needs a reference and targets");
  }
  arcs_ = ArcLengths(reference_);
  if (!task.base_task()) target_arcs_ = TargetArcs(reference_, task.targets);
}

double ReferenceTracker::StageEnd(int stage) const {
  if (target_arcs_.empty()) return arcs_.back();
  return target_arcs_[std::clamp(stage, 0, static_cast<int>(target_arcs_.size()) - 1)];
}

Eigen::Vector3d ReferenceTracker::PointAt(double s) const { return PointOn(reference_, arcs_, s); }

TrackingTarget ReferenceTracker::Next(const Eigen::Vector3d& p, int stage, double guide_ahead) {
  TrackingTarget target;
  const double end = StageEnd(stage);
  // The reference's arc lengths are kept (arcs_): a tick does not allocate them again.
  const Eigen::Vector3d c = CarrotOnArcs(reference_, arcs_, p, task_.lookahead, end, &progress_);
  const Eigen::Vector3d ahead = PointAt(std::min(progress_ + guide_ahead, end));
  if (task_.base_task()) {
    target.base_xy = c.head<2>();
    if (guide_ahead > 0.0) target.base_guide_goal = ahead.head<2>();
  } else {
    const int k = std::clamp(stage, 0, static_cast<int>(task_.targets.size()) - 1);
    Eigen::Isometry3d pose = task_.targets[k].tool_pose;
    pose.translation() = c;
    target.tool_pose = pose;
    if (guide_ahead > 0.0) target.tool_guide_goal = ahead;
  }
  return target;
}

}  // namespace spatialchain
