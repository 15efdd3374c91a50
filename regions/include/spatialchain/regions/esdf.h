// Euclidean distance field (unsigned) of the sensed obstacles (SLQ-MPC, BASELINES §2):
// dynamicEDT3D on a world-fixed grid, updated incrementally from each tick's cloud.
//
// Cells are cubes of `resolution` with centres lower + (i + ½) resolution. A tick occupies the
// cells of the seen points and frees the cells inside the sensing sphere that were occupied
// and are not seen now; cells outside the sphere keep what they had (out of view). Distances
// are cell-centre to nearest occupied cell centre, clamped at max_distance, and interpolated
// trilinearly between cell centres.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace spatialchain {

struct EsdfOptions {
  double resolution = 0.05;     // [m]
  double max_distance = 2.0;    // [m] distances are clamped here
  double sensing_radius = 3.0;  // [m] cells inside it are cleared when no longer seen
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();  // grid bounds (world)
  Eigen::Vector3d upper = Eigen::Vector3d::Ones();

  bool IsValid(std::string* why) const;
};

class EsdfSnapshot;

class Esdf {
 public:
  // Throws std::invalid_argument for invalid options.
  explicit Esdf(const EsdfOptions& options);
  ~Esdf();
  Esdf(Esdf&&) noexcept;
  Esdf& operator=(Esdf&&) noexcept;

  const EsdfOptions& options() const;
  Eigen::Vector3i size() const;  // cells per axis

  // One tick: `points` (3 x N, world) seen from `sensor`. Points outside the grid and
  // non-finite ones are ignored.
  void Update(const Eigen::Matrix3Xd& points, const Eigen::Vector3d& sensor);

  // Trilinear distance [m] at a world point, clamped at max_distance, and its gradient. The
  // point is first clamped into the box of the cell centres (the gradient has no component
  // across a clamped axis).
  double Distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;
  // Distance stored at a cell [m].
  double CellDistance(const Eigen::Vector3i& cell) const;
  int num_occupied() const;
  // An immutable copy of the present distances (Distance() gives the same values): what a
  // problem built on this tick's field keeps when the field moves on (problem snapshots).
  std::shared_ptr<const EsdfSnapshot> Snapshot() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The distances of one tick, frozen (Esdf::Snapshot).
class EsdfSnapshot {
 public:
  double Distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;

 private:
  friend class Esdf;
  EsdfSnapshot(const EsdfOptions& options, const Eigen::Vector3i& n, std::vector<double> values);
  EsdfOptions options_;
  Eigen::Vector3i n_;
  std::vector<double> values_;
};

}  // namespace spatialchain
