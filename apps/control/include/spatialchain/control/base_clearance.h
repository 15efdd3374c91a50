// Self-collision of the arm with its own base. The regions are free space of the world's cloud;
// the robot's own base is no point of it, so nothing in them keeps a folding arm off the base.
// The robot knows its base's geometry: each arm link far enough from the base at home gets one
// more half-space per tick, a face plane of the base's box (the face the link is most outside
// of), in the world at the measured base pose, kept at `margin` from the link plus what the
// base can move in a command's time (the plane is fixed in the world during the solve).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spatialchain::internal {

// A half-space {x : normal·x ≥ offset} (world frame) that a link must stay in.
struct BasePlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double separation = 0.0;  // of the link's balls from the chosen face now [m] (< 0: touching)
};

// `base_box`: the base shapes' box in the base frame; `points`, `radii`: balls (world frame)
// whose hull holds the link. The face among +x, −x, +y, −y, +z of the box (not −z: the floor)
// that the balls are most outside of; the plane keeps them min(margin, separation) from it, so
// the link's present pose always satisfies it (a link closer than the margin may not get any
// closer, and one already touching may not go deeper). `scratch` (optional) is storage kept by
// a caller per link, so that a control tick does not allocate here.
BasePlane ClosestBasePlane(const Eigen::AlignedBox3d& base_box, const Eigen::Isometry3d& base_pose,
                           const Eigen::Matrix3Xd& points, const Eigen::VectorXd& radii,
                           double margin, Eigen::Matrix3Xd* scratch = nullptr);

}  // namespace spatialchain::internal
