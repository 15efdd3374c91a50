// What one link asks the region builder for: its skeleton segment and its local bounding box,
// and the oriented box in the segment frame that these define.
//
// Segment frame (the convention of Liu et al.'s DecompUtil, used by the paper's authors):
//   d = (p2 − p1)/‖p2 − p1‖  along the segment; for a zero-length seed (‖p2 − p1‖ < 1e-9 m,
//                            a point seed) d = world x,
//   h = (d_y, −d_x, 0)/‖·‖   horizontal and across the segment; for a vertical segment
//                            (‖(d_x, d_y)‖ < 1e-9) h = −world x,
//   v = d × h                completes a right-handed frame (for a horizontal segment it points
//                            down; the box is symmetric, so only which axis gets b and which c
//                            matters: b is the horizontal one).
// Local box (a, b, c): the box reaches a beyond each end along d, ±b along h and ±c along v:
// centre = (p1 + p2)/2, half-extents (‖p2 − p1‖/2 + a, b, c). So the seed always lies inside.
#pragma once

#include <string>

#include <Eigen/Core>

namespace spatialchain {

// Paper values (a, b, c) for the base and for arm links.
inline Eigen::Vector3d BaseRegionBox() { return Eigen::Vector3d(0.8, 0.8, 0.8); }
inline Eigen::Vector3d ArmRegionBox() { return Eigen::Vector3d(0.4, 0.3, 0.3); }

struct LinkSeed {
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero();  // segment ends, world frame
  Eigen::Vector3d p2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d box = ArmRegionBox();  // (a, b, c), see above
  // Optional: the link's present shape as the union of balls (keep_points_i, keep_radii_i),
  // world frame, whose convex hull contains it (e.g. box corners with radius 0, capsule ends
  // with its radius). The ellipsoid method then keeps this whole hull inside the region, not
  // only the segment: no shifted plane may cut it (such a plane is moved out to the hull and
  // counted as clamped), so that standing still stays inside the region whenever the link
  // clears the cloud.
  Eigen::Matrix3Xd keep_points;
  Eigen::VectorXd keep_radii;

  // Finite ends; a ≥ 0, b > 0, c > 0, and a > 0 for a point seed (else the box is flat);
  // keep_radii ≥ 0, one per keep point.
  bool IsValid(std::string* why) const;
  // max over the segment and the keep balls of n·x (n unit), and a maximiser.
  double Support(const Eigen::Vector3d& n, Eigen::Vector3d* argmax = nullptr) const;
  // For a point q: the unit direction n from the point of conv(segment ends, keep centres)
  // closest to q (Wolfe's minimum-norm point), and n·q − Support(n), a lower bound on the
  // distance from q to the link (the distance itself when the keep radii are equal); −∞ when
  // q lies in that hull.
  double Separation(const Eigen::Vector3d& q, Eigen::Vector3d* n) const;
};

// Seeds shorter than this are point seeds.
constexpr double kPointSeedLength = 1e-9;

struct LocalBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    // segment midpoint
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns d, h, v
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  double seed_length = 0.0;

  bool point_seed() const { return seed_length < kPointSeedLength; }
  // Segment-frame coordinates of a world point: axesᵀ (x − center).
  Eigen::Vector3d ToLocal(const Eigen::Vector3d& x) const {
    return axes.transpose() * (x - center);
  }
  // The 8 world corners of the box grown by `grow` on every side.
  Eigen::Matrix<double, 3, 8> Corners(double grow = 0.0) const;
};

// Frame columns (d, h, v) for a segment, as documented above.
Eigen::Matrix3d SegmentFrame(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);
// Throws std::invalid_argument ("expected …, got …") for an invalid seed.
LocalBox MakeLocalBox(const LinkSeed& seed);

}  // namespace spatialchain
