#include "spatialchain/control/map_clearance.h"

#include <algorithm>
#include <limits>
#include <vector>

#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {

struct MapClearance::Impl {
  const RobotModel* robot = nullptr;
  struct Piece {
    int body = 0;
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // body ← shape
    double radius = 0.0;  // bounding sphere about the shape origin
    std::unique_ptr<fcl::CollisionObjectd> object;
  };
  struct Box {
    Eigen::Vector3d center;
    double radius = 0.0;
    std::unique_ptr<fcl::CollisionObjectd> object;
  };
  std::vector<Piece> pieces;
  std::vector<Box> boxes;
  mutable std::vector<Eigen::Isometry3d> bodies;  // scratch

  // Places every link shape at `config`.
  void Place(const ChainConfiguration& config) const;
  // Distance of one (piece, box) pair: < 0 on contact (FCL's convention).
  double Distance(const Piece& p, const Box& b) const;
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
  return std::make_shared<fcl::Boxd>(2 * h.x(), 2 * h.y(), 2 * h.z());
}

fcl::Transform3d ToFcl(const Eigen::Isometry3d& T) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = T.linear();
  out.translation() = T.translation();
  return out;
}

}  // namespace

void MapClearance::Impl::Place(const ChainConfiguration& config) const {
  ForwardKinematics(*robot, config, &bodies, nullptr);
  for (const auto& p : pieces) {
    p.object->setTransform(ToFcl(bodies[p.body] * p.origin));
    p.object->computeAABB();
  }
}

double MapClearance::Impl::Distance(const Piece& p, const Box& b) const {
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  return fcl::distance(p.object.get(), b.object.get(), request, result);
}

MapClearance::MapClearance(const RobotModel& robot, const PriorMap& map)
    : impl_(std::make_unique<Impl>()) {
  impl_->robot = &robot;
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    for (const auto& ps : robot.bodies[b].shapes) {
      Impl::Piece piece;
      piece.body = static_cast<int>(b);
      piece.origin = ps.origin;
      const ShapeKind kind = ps.shape.kind();
      if (kind == ShapeKind::kPolytope || kind == ShapeKind::kPolynomialSet) {
        // Their bounding box is off-centre: place the box at that centre.
        piece.origin = piece.origin * Eigen::Translation3d(ps.shape.BoundingBox().center());
      }
      piece.object = std::make_unique<fcl::CollisionObjectd>(MakeGeometry(ps.shape, &piece.radius));
      impl_->pieces.push_back(std::move(piece));
    }
  }
  for (const auto& box : map.boxes) {
    Impl::Box b;
    b.center = box.center;
    b.radius = box.half_extents.norm();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(box.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = box.center;
    const Eigen::Vector3d size = 2.0 * box.half_extents;
    b.object = std::make_unique<fcl::CollisionObjectd>(
        std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z()), ToFcl(T));
    b.object->computeAABB();
    impl_->boxes.push_back(std::move(b));
  }
}

MapClearance::~MapClearance() = default;
MapClearance::MapClearance(MapClearance&&) noexcept = default;
MapClearance& MapClearance::operator=(MapClearance&&) noexcept = default;

int MapClearance::num_boxes() const { return static_cast<int>(impl_->boxes.size()); }

double MapClearance::Clearance(const ChainConfiguration& config, double cull) const {
  impl_->Place(config);
  double best = cull;
  const auto& pieces = impl_->pieces;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const auto& p = pieces[i];
    const Eigen::Vector3d c = p.object->getTranslation();
    for (const auto& b : impl_->boxes) {
      if ((b.center - c).norm() - p.radius - b.radius > best) continue;
      const double d = impl_->Distance(p, b);
      if (d <= 0.0) return 0.0;
      best = std::min(best, d);
    }
    // The floor (arm links; by the bounding sphere, conservative) and the other links of the
    // chain that are not adjacent to this one (as the ground truth checks them).
    if (p.body > 0) best = std::min(best, std::max(0.0, c.z() - p.radius));
    for (std::size_t j = i + 1; j < pieces.size(); ++j) {
      const auto& q = pieces[j];
      if (std::abs(q.body - p.body) < 2) continue;
      if ((q.object->getTranslation() - c).norm() - p.radius - q.radius > best) continue;
      fcl::DistanceRequestd request;
      fcl::DistanceResultd result;
      const double d = fcl::distance(p.object.get(), q.object.get(), request, result);
      if (d <= 0.0) return 0.0;
      best = std::min(best, d);
    }
  }
  return best;
}

bool MapClearance::Clear(const ChainConfiguration& config, double min_clearance) const {
  impl_->Place(config);
  for (const auto& p : impl_->pieces) {
    const Eigen::Vector3d c = p.object->getTranslation();
    for (const auto& b : impl_->boxes) {
      if ((b.center - c).norm() - p.radius - b.radius >= min_clearance) continue;
      if (impl_->Distance(p, b) < min_clearance) return false;
    }
  }
  return true;
}

}  // namespace spatialchain
