#include "spatialchain/sim/ground_truth.h"

#include <cmath>
#include <limits>

#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {

struct GroundTruth::Impl {
  const RobotModel* robot = nullptr;
  struct Piece {
    int body;
    Eigen::Isometry3d origin;  // body ← shape
    double radius;             // bounding sphere about the shape origin
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
  };
  std::vector<Piece> pieces;
};

namespace {

std::shared_ptr<fcl::CollisionGeometryd> MakeGeometry(const Shape& s, double* radius) {
  const Eigen::Vector3d h = s.BoundingBox().sizes() * 0.5;
  *radius = s.BoundingBox().center().norm() + h.norm();
  switch (s.kind()) {
    case ShapeKind::kBox:
      return std::make_shared<fcl::Boxd>(2 * s.size().x(), 2 * s.size().y(), 2 * s.size().z());
    case ShapeKind::kSphere:
      return std::make_shared<fcl::Sphered>(s.radius());
    case ShapeKind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(s.radius(), s.length());
    case ShapeKind::kCapsule:
      return std::make_shared<fcl::Capsuled>(s.radius(), s.length());
    case ShapeKind::kEllipsoid:
      return std::make_shared<fcl::Ellipsoidd>(s.size().x(), s.size().y(), s.size().z());
    default:
      break;
  }
  // Conservative: the shape's bounding box (superellipsoid, polytope, polynomial set).
  return std::make_shared<fcl::Boxd>(2 * h.x(), 2 * h.y(), 2 * h.z());
}

fcl::Transform3d ToFcl(const Eigen::Isometry3d& T) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = T.linear();
  out.translation() = T.translation();
  return out;
}

}  // namespace

GroundTruth::GroundTruth(const RobotModel& robot) : impl_(std::make_unique<Impl>()) {
  impl_->robot = &robot;
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    for (const auto& ps : robot.bodies[b].shapes) {
      Impl::Piece piece;
      piece.body = static_cast<int>(b);
      // Shapes whose bounding box is off-centre: place the box at that centre.
      Eigen::Isometry3d origin = ps.origin;
      if (ps.shape.kind() == ShapeKind::kPolytope || ps.shape.kind() == ShapeKind::kPolynomialSet) {
        origin = origin * Eigen::Translation3d(ps.shape.BoundingBox().center());
      }
      piece.origin = origin;
      piece.geometry = MakeGeometry(ps.shape, &piece.radius);
      impl_->pieces.push_back(piece);
    }
  }
}

GroundTruth::~GroundTruth() = default;
GroundTruth::GroundTruth(GroundTruth&&) noexcept = default;
GroundTruth& GroundTruth::operator=(GroundTruth&&) noexcept = default;

ClearanceReport GroundTruth::Check(const ChainConfiguration& config,
                                   const std::vector<WorldBox>& obstacles, double time,
                                   double cull) const {
  const RobotModel& robot = *impl_->robot;
  std::vector<Eigen::Isometry3d> bodies;
  ForwardKinematics(robot, config, &bodies, nullptr);
  ClearanceReport report;
  report.min_clearance = std::numeric_limits<double>::infinity();
  for (const auto& piece : impl_->pieces) {
    const Eigen::Isometry3d pose = bodies[piece.body] * piece.origin;
    fcl::CollisionObjectd link(piece.geometry, ToFcl(pose));
    for (const auto& box : obstacles) {
      const Eigen::Vector3d c = box.CenterAt(time);
      const double reach = piece.radius + box.half_extents.norm();
      const double centre_distance = (c - pose.translation()).norm();
      if (centre_distance - reach > std::min(cull, report.min_clearance)) continue;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(box.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T.translation() = c;
      fcl::CollisionObjectd obstacle(
          std::make_shared<fcl::Boxd>(2 * box.half_extents.x(), 2 * box.half_extents.y(),
                                      2 * box.half_extents.z()),
          ToFcl(T));
      fcl::CollisionRequestd creq;
      fcl::CollisionResultd cres;
      fcl::collide(&link, &obstacle, creq, cres);
      const std::string body_name = robot.bodies[piece.body].name;
      if (cres.isCollision()) {
        if (!report.contact) {
          report.contact = true;
          report.body = body_name;
          report.obstacle = box.label;
        }
        report.min_clearance = 0.0;
        continue;
      }
      fcl::DistanceRequestd dreq;
      fcl::DistanceResultd dres;
      const double d = fcl::distance(&link, &obstacle, dreq, dres);
      if (d < report.min_clearance) {
        report.min_clearance = std::max(0.0, d);
        if (!report.contact) {
          report.body = body_name;
          report.obstacle = box.label;
        }
      }
    }
  }
  return report;
}

}  // namespace spatialchain
