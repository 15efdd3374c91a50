// The ground truth's robot (internal to apps/sim): one piece per URDF <collision> element on
// the chain's bodies, with the constants of the motion bound, and the self-collision pairs.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <fcl/geometry/collision_geometry.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/robot_model.h"

namespace spatialchain::gt {

enum class PieceKind { kBox, kSphere, kCylinder };

struct Piece {
  int body = 0;
  int link = 0;                                              // index into TruthModel::links
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // body ← geometry
  PieceKind kind = PieceKind::kBox;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  // box half extents
  double radius = 0.0, half_length = 0.0;          // sphere / cylinder
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  double bound_radius = 0.0;  // bounding sphere about the geometry's centre
  // Motion bound: |ṗ| ≤ base_speed + yaw_rate·yaw_lever + Σ_j |q̇_j|·levers[j] for every point.
  double yaw_lever = 0.0;
  Eigen::VectorXd levers;
  // Lowest z of the piece at world pose `pose` (of the geometry frame).
  double LowestZ(const Eigen::Isometry3d& pose) const;
};

struct TruthModel {
  std::vector<std::string> links;      // URDF links that carry pieces
  std::vector<std::string> link_body;  // the body name of each link
  std::vector<Piece> pieces;
  std::vector<std::pair<int, int>> self_pairs;  // piece pairs checked for self-collision
  std::vector<std::pair<std::string, std::string>> allowed;  // sorted link-name pairs
  std::vector<std::string> warnings;
};

// Reads the URDF's collision geometry; pairs within `tolerance` at the neutral or the zero
// configuration are allowed (see GroundTruth).
TruthModel BuildTruthModel(const RobotModel& robot, const std::string& urdf_xml, double tolerance);

// Distance between two pieces at world poses (negative or 0 when they overlap).
double PieceDistance(const Piece& a, const Eigen::Isometry3d& pa, const Piece& b,
                     const Eigen::Isometry3d& pb);

fcl::Transform3d ToFcl(const Eigen::Isometry3d& T);

}  // namespace spatialchain::gt
