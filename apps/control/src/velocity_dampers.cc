#include "spatialchain/control/velocity_dampers.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "spatialchain/formulation/closest_point.h"
#include "spatialchain/formulation/stage_jacobian.h"

namespace spatialchain {

bool VelocityDamperOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(stop >= 0.0)) return fail("damper stop distance must be >= 0, got " + std::to_string(stop));
  if (!(influence > stop) || !std::isfinite(influence)) {
    return fail("damper influence distance must be finite and > the stop distance " +
                std::to_string(stop) + ", got " + std::to_string(influence));
  }
  if (!(gain > 0.0) || !std::isfinite(gain)) {
    return fail("damper gain must be finite and > 0, got " + std::to_string(gain));
  }
  return true;
}

VelocityDampers::VelocityDampers(const RobotModel& robot, const VelocityDamperOptions& options)
    : robot_(robot), options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("velocity dampers: " + why);
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    for (const PlacedShape& ps : robot.bodies[b].shapes) {
      const Eigen::AlignedBox3d box = ps.shape.BoundingBox();
      LinkShape s;
      s.body = static_cast<int>(b);
      s.placed = &ps;
      s.center = ps.origin * box.center();
      s.radius = 0.5 * box.diagonal().norm();
      shapes_.push_back(s);
    }
  }
  frame_jacobian_.resize(6, robot.num_stages());
}

void VelocityDampers::Grow(int rows) {
  if (rows <= A_.rows()) return;
  const int capacity = std::max(rows, 2 * static_cast<int>(A_.rows()));
  A_.conservativeResize(capacity, robot_.num_stages());
  b_.conservativeResize(capacity);
  info_.resize(capacity);
}

void VelocityDampers::Build(const std::vector<Eigen::Isometry3d>& poses, const KdTreeCloud& tree) {
  rows_ = 0;
  candidates_ = 0;
  const double di = options_.influence, ds = options_.stop;
  int jacobian_body = -1;
  for (int k = 0; k < num_shapes(); ++k) {
    const LinkShape& s = shapes_[k];
    const Eigen::Isometry3d& pose = poses[s.body];
    tree.RadiusSearch(pose * s.center, s.radius + di, &indices_);
    for (const int i : indices_) {
      const Eigen::Vector3d p = tree.point(i);
      ++candidates_;
      const ShapePointDistance d = DistanceToShape(*s.placed, pose, p);
      if (!(d.distance < di)) continue;
      if (jacobian_body != s.body) {
        StageFrameJacobian(robot_, poses, s.body, pose, frame_jacobian_);
        jacobian_body = s.body;
      }
      Grow(rows_ + 1);
      // n̂ᵀ J_p u = −ḋ = −d_pose · J_frame u.
      A_.row(rows_).noalias() = -d.d_pose * frame_jacobian_;
      b_[rows_] = options_.gain * (d.distance - ds) / (di - ds);
      DamperRow& r = info_[rows_];
      r.shape = k;
      r.point = i;
      r.distance = d.distance;
      r.point_xyz = p;
      r.closest = d.closest;
      r.normal = d.normal;
      ++rows_;
    }
  }
}

}  // namespace spatialchain
