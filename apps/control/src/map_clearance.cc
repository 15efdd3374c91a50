#include "spatialchain/control/map_clearance.h"

#include <algorithm>

#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/urdf_collision.h"

namespace spatialchain {

struct MapClearance::Impl {
  const RobotModel* robot = nullptr;
  UrdfCollision geometry;
  struct Box {
    CollisionPiece piece;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  };
  std::vector<Box> boxes;
  mutable std::vector<Eigen::Isometry3d> bodies, poses;  // scratch

  // Minimum over the checked pairs, capped at `cap` (pairs that cannot come below the minimum
  // so far are not measured); returns at once when it falls below `stop`.
  double Min(const ChainConfiguration& config, double cap, double stop) const;
};

double MapClearance::Impl::Min(const ChainConfiguration& config, double cap, double stop) const {
  ForwardKinematics(*robot, config, &bodies, nullptr);
  geometry.Place(bodies, &poses);
  const auto& pieces = geometry.pieces;
  double best = cap;
  auto take = [&](double d) {
    best = std::min(best, d);
    return best < stop;
  };
  // The floor z = 0 for the arm links (the base stands on it), exactly.
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (pieces[i].body > 0 && take(pieces[i].LowestZ(poses[i]))) return best;
  }
  for (const auto& [a, b] : geometry.self_pairs) {
    const double gap = (poses[a].translation() - poses[b].translation()).norm() -
                       pieces[a].bound_radius - pieces[b].bound_radius;
    if (gap >= best) continue;
    if (take(PieceDistance(pieces[a], poses[a], pieces[b], poses[b]))) return best;
  }
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Eigen::Vector3d c = poses[i].translation();
    for (const Box& box : boxes) {
      const double gap =
          (box.pose.translation() - c).norm() - pieces[i].bound_radius - box.piece.bound_radius;
      if (gap >= best) continue;
      if (take(PieceDistance(pieces[i], poses[i], box.piece, box.pose))) return best;
    }
  }
  return best;
}

MapClearance::MapClearance(const RobotModel& robot, const PriorMap& map,
                           const std::string& urdf_xml)
    : impl_(std::make_unique<Impl>()) {
  impl_->robot = &robot;
  // The ground truth's geometry and allowed pairs (its default contact tolerance).
  impl_->geometry = LoadUrdfCollision(robot, urdf_xml.empty() ? ReadUrdfText(robot) : urdf_xml);
  for (const auto& box : map.boxes) {
    Impl::Box b;
    b.piece = BoxPiece(box.half_extents);
    b.pose.linear() = Eigen::AngleAxisd(box.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    b.pose.translation() = box.center;
    impl_->boxes.push_back(std::move(b));
  }
}

MapClearance::~MapClearance() = default;
MapClearance::MapClearance(MapClearance&&) noexcept = default;
MapClearance& MapClearance::operator=(MapClearance&&) noexcept = default;

int MapClearance::num_boxes() const { return static_cast<int>(impl_->boxes.size()); }

const std::vector<std::pair<std::string, std::string>>& MapClearance::allowed_pairs() const {
  return impl_->geometry.allowed;
}

const std::vector<std::string>& MapClearance::warnings() const { return impl_->geometry.warnings; }

double MapClearance::Clearance(const ChainConfiguration& config, double cull) const {
  return std::max(0.0, impl_->Min(config, cull, 0.0));
}

bool MapClearance::Clear(const ChainConfiguration& config, double min_clearance) const {
  return impl_->Min(config, min_clearance, min_clearance) >= min_clearance;
}

}  // namespace spatialchain
