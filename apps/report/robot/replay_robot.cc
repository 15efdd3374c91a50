#include "spatialchain/report/replay_robot.h"

#include "spatialchain/formulation/kinematics.h"

namespace spatialchain::report {

ReplayPose ToReplayPose(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.rotation());
  const Eigen::Vector3d p = T.translation();
  return {{p.x(), p.y(), p.z()}, {q.x(), q.y(), q.z(), q.w()}};
}

ReplayShape ToReplayShape(const PlacedShape& placed) {
  const Shape& s = placed.shape;
  ReplayShape r;
  r.origin = ToReplayPose(placed.origin);
  r.radius = s.radius();
  r.length = s.length();
  r.size = {s.size().x(), s.size().y(), s.size().z()};
  switch (s.kind()) {
    case ShapeKind::kBox:
      r.kind = "box";
      break;
    case ShapeKind::kSphere:
      r.kind = "sphere";
      break;
    case ShapeKind::kCylinder:
      r.kind = "cylinder";
      break;
    case ShapeKind::kCapsule:
      r.kind = "capsule";
      break;
    case ShapeKind::kEllipsoid:
      r.kind = "ellipsoid";
      break;
    case ShapeKind::kPolytope:
      r.kind = "polytope";
      for (int i = 0; i < s.vertices().cols(); ++i) {
        r.vertices.push_back({s.vertices()(0, i), s.vertices()(1, i), s.vertices()(2, i)});
      }
      break;
    default: {
      // Drawn as the box that contains the shape, centred where the shape's box is.
      const Eigen::AlignedBox3d box = s.BoundingBox();
      const Eigen::Vector3d h = 0.5 * box.sizes();
      r.kind = "bounds";
      r.size = {h.x(), h.y(), h.z()};
      r.origin = ToReplayPose(placed.origin * Eigen::Translation3d(box.center()));
    }
  }
  return r;
}

std::vector<ReplayLink> ReplayLinks(const RobotModel& robot) {
  std::vector<ReplayLink> links;
  for (const Body& b : robot.bodies) {
    ReplayLink l;
    l.name = b.name;
    for (const PlacedShape& s : b.shapes) l.shapes.push_back(ToReplayShape(s));
    links.push_back(std::move(l));
  }
  return links;
}

std::vector<ReplayPose> ReplayLinkPoses(const RobotModel& robot, const ChainConfiguration& config) {
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, config, &bodies, &tool);
  std::vector<ReplayPose> out;
  for (const auto& T : bodies) out.push_back(ToReplayPose(T));
  return out;
}

}  // namespace spatialchain::report
