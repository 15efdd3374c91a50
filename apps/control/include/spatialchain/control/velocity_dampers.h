// NEO's velocity dampers (Haviland & Corke 2021; BASELINES.md §4): for every (link shape, cloud
// point) pair closer than the influence distance d_i, one row limiting the speed at which the
// closest link point approaches the point,
//
//   n̂ᵀ J_p u ≤ ξ (d − d_s) / (d_i − d_s),
//
// with n̂ the unit normal from the link toward the point, J_p the world-frame Jacobian of the
// closest link point with respect to the stacked stage velocities u (base body v_x, v_y, ω, q̇)
// and d the distance. The left side is −ḋ (closest_point.h: ḋ = d_pose · J_frame u): the rows
// keep d from falling below d_s, approaching at most as fast as the rest shrinks.
//
// Candidates come from one k-d tree radius query per shape around its bounding sphere
// (radius + d_i); the exact distance decides. Storage grows to the largest tick, then is reused.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/regions/kdtree_cloud.h"

namespace spatialchain {

struct VelocityDamperOptions {
  double influence = 0.3;  // d_i [m]
  double stop = 0.05;      // d_s [m]
  double gain = 1.0;       // ξ [m/s]
  bool IsValid(std::string* why) const;
};

struct DamperRow {
  int shape = 0;  // index into VelocityDampers' shape list
  int point = 0;  // cloud column
  double distance = 0.0;
  Eigen::Vector3d point_xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d closest = Eigen::Vector3d::Zero();  // on the link, world
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // link → point
};

class VelocityDampers {
 public:
  // Collects every body's shapes. Throws std::invalid_argument for bad options.
  VelocityDampers(const RobotModel& robot, const VelocityDamperOptions& options);

  // This tick's rows for the link poses `body_poses` (ForwardKinematics) and the cloud.
  void Build(const std::vector<Eigen::Isometry3d>& body_poses, const KdTreeCloud& tree);

  int rows() const { return rows_; }
  // Row i is A().row(i) · u ≤ b()[i]; only the first rows() rows are this tick's.
  const Eigen::MatrixXd& A() const { return A_; }
  const Eigen::VectorXd& b() const { return b_; }
  const std::vector<DamperRow>& info() const { return info_; }  // first rows() entries
  int candidates() const { return candidates_; }  // closest-point evaluations this tick

  int num_shapes() const { return static_cast<int>(shapes_.size()); }
  int shape_body(int shape) const { return shapes_[shape].body; }
  const PlacedShape& shape(int shape) const { return *shapes_[shape].placed; }
  const VelocityDamperOptions& options() const { return options_; }

 private:
  struct LinkShape {
    int body = 0;
    const PlacedShape* placed = nullptr;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  // bounding sphere, body frame
    double radius = 0.0;
  };
  void Grow(int rows);

  const RobotModel& robot_;
  VelocityDamperOptions options_;
  std::vector<LinkShape> shapes_;
  int rows_ = 0, candidates_ = 0;
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
  std::vector<DamperRow> info_;
  Eigen::MatrixXd frame_jacobian_;  // 6 × num_stages, of the body being processed
  std::vector<int> indices_;
};

}  // namespace spatialchain
