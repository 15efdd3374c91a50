// The carrot on the task's rough reference (every controller that tracks a reference uses it):
// the point `lookahead` ahead of the projection of the tracked point (base in base tasks, tool
// otherwise), with a progress that never moves back, clamped at the present stage's target.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/control/task.h"

namespace spatialchain {

// What to track this tick.
struct TrackingTarget {
  std::optional<Eigen::Vector2d> base_xy;      // base carrot (base tasks)
  std::optional<Eigen::Isometry3d> tool_pose;  // end-effector carrot (tool tasks)
  Eigen::VectorXd posture;                     // joint posture to pull towards (may be empty)
  // Reference point further ahead that a local guide plans towards (optional).
  std::optional<Eigen::Vector2d> base_guide_goal;
  std::optional<Eigen::Vector3d> tool_guide_goal;
};

class ReferenceTracker {
 public:
  ReferenceTracker() = default;
  // Throws std::invalid_argument for a tool task without reference or targets. A base task
  // without reference tracks the straight segment start → goal.
  ReferenceTracker(const Task& task, const Eigen::Vector3d& start_point);

  // The carrot for the tracked point `p` (base xy with z = 0, or the tool position) in `stage`
  // (tool tasks), with guide goals `guide_ahead` beyond the progress (0: none).
  TrackingTarget Next(const Eigen::Vector3d& p, int stage, double guide_ahead);

  const std::vector<Eigen::Vector3d>& reference() const { return reference_; }
  double progress() const { return progress_; }
  // Arc length of the reference at stage target `stage` (the end for base tasks).
  double StageEnd(int stage) const;
  // The reference point at arc length s (clamped to the path).
  Eigen::Vector3d PointAt(double s) const;

 private:
  Task task_;
  std::vector<Eigen::Vector3d> reference_;
  std::vector<double> arcs_;         // arc length at each vertex
  std::vector<double> target_arcs_;  // arc length of each tool target's vertex
  double progress_ = 0.0;
};

// Carrot on a polyline: the point `lookahead` ahead of the projection of `p`, searching only
// from `*progress` − 0.5 m on (the progress never moves back past max_arc).
Eigen::Vector3d CarrotOnPolyline(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p,
                                 double lookahead, double max_arc, double* progress);

}  // namespace spatialchain
