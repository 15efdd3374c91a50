// The robot's URDF collision geometry (one piece per <collision> element of the chain's bodies,
// not the sidecar shapes the controller plans regions with), its self-collision pairs, and
// exact distances between pieces and boxes. One geometry for everything that judges contact:
// the simulator's ground truth and the RRT baseline's validity checker. FCL stays inside
// formulation/src (pieces hold it behind an opaque handle).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

// The ground truth's default contact distance [m], also the distance within which a link pair
// at the neutral configuration counts as touching by design (allowed pair).
constexpr double kContactTolerance = 1e-4;

enum class PieceKind { kBox, kSphere, kCylinder };

struct PieceGeometry;  // backend geometry (defined in formulation/src)

struct CollisionPiece {
  int body = -1;                                             // RobotModel body; -1: an obstacle
  int link = -1;                                             // index into UrdfCollision::links
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // body ← geometry
  PieceKind kind = PieceKind::kBox;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  // box half extents
  double radius = 0.0, half_length = 0.0;          // sphere / cylinder
  double bound_radius = 0.0;                       // bounding sphere about the geometry's centre
  std::shared_ptr<const PieceGeometry> geometry;
  // Lowest z of the piece with its geometry frame at world pose `pose` (exact).
  double LowestZ(const Eigen::Isometry3d& pose) const;
};

// A box of half extents `half` centred on its frame (obstacles).
CollisionPiece BoxPiece(const Eigen::Vector3d& half);

// Distance between two pieces with their geometry frames at world poses `pa`, `pb`: exact
// (FCL) when apart, ≤ 0 when they overlap.
double PieceDistance(const CollisionPiece& a, const Eigen::Isometry3d& pa, const CollisionPiece& b,
                     const Eigen::Isometry3d& pb);

struct UrdfCollision {
  std::vector<std::string> links;      // URDF links that carry pieces
  std::vector<std::string> link_body;  // the body name of each link
  std::vector<CollisionPiece> pieces;
  std::vector<std::pair<int, int>> self_pairs;  // piece pairs checked for self-collision
  std::vector<std::pair<std::string, std::string>> allowed;  // sorted link-name pairs
  std::vector<std::string> warnings;  // what is not checked (meshes, links off the chain)

  // World pose of every piece's geometry frame from the body poses (ForwardKinematics).
  void Place(const std::vector<Eigen::Isometry3d>& bodies,
             std::vector<Eigen::Isometry3d>* poses) const;
};

// Reads the collision elements of `urdf_xml` on the chain's bodies (boxes, spheres, cylinders;
// meshes are skipped with a warning). Allowed self-collision pairs, as MoveIt's SRDF rules
// "Adjacent" and "Default": links joined by any URDF joint, pairs within `tolerance` at the
// neutral configuration, plus robot.allowed_collisions (sidecar). Self pairs: pieces of
// different bodies whose links are not allowed. Throws std::invalid_argument for a malformed
// URDF or a chain link missing from it.
UrdfCollision LoadUrdfCollision(const RobotModel& robot, const std::string& urdf_xml,
                                double tolerance = kContactTolerance);

// The text of the robot's URDF file (robot.source); throws std::invalid_argument if unreadable.
std::string ReadUrdfText(const RobotModel& robot);

}  // namespace spatialchain
