// Reading robots: URDF (urdfdom) plus an optional sidecar YAML for what URDF cannot express.
#pragma once

#include <string>

#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

struct RobotLoadOptions {
  // Tip link of the chain. Empty: the sidecar's `tip`, else the single deepest chain.
  std::string tip;
  // Sidecar file. Empty: "<urdf without .urdf>.sidecar.yaml" beside the URDF when it exists.
  // "none": do not read one.
  std::string sidecar;
};

// Defaults for what a sidecar supplies (RobotModel::sources and Body::*_source record which
// values are defaults), so a plain URDF without a sidecar is a usable robot:
//   tip                    the single deepest chain (several: error asking for --tip)
//   base.velocity_limits   BaseLimits{}: |vx|, |vy| 0.5 m/s, |wz| 1 rad/s
//   base.height            0 (the root link's frame on the floor)
//   home                   0 where the limits allow it, else the middle of the limits
//   allowed_collisions     none (the ground truth still skips adjacent links and pairs that touch
//                          at home)
//   per body: shapes       the URDF <collision> boxes, cylinders, spheres (meshes: warning)
//             segment      the midline of the shapes' bounding box
//             region_box   the paper's box, DefaultBaseRegionBox() for the root link (the base),
//                          DefaultArmRegionBox() for the others, grown on any axis where the
//                          shapes reach further than the box minus kRegionBoxClearance from the
//                          segment (b = c: the largest distance from the segment's line)
// Joint velocity limits come from the URDF <limit velocity>; position limits (revolute,
// prismatic) from <limit lower upper>. These have no default: a chain joint without them is an
// error naming the file and the joint.
inline Eigen::Vector3d DefaultBaseRegionBox() { return Eigen::Vector3d(0.8, 0.8, 0.8); }
inline Eigen::Vector3d DefaultArmRegionBox() { return Eigen::Vector3d(0.4, 0.3, 0.3); }
constexpr double kRegionBoxClearance = 0.15;  // m the link can move inside a default box

// Throws std::invalid_argument with the file name and what is wrong (missing file, malformed
// XML, unsupported joint on the chain, ambiguous or branching chain without a tip, bad sidecar
// key or value, a joint without position or velocity limits).
RobotModel LoadRobotModel(const std::string& urdf_path, const RobotLoadOptions& options = {});

// Same from strings; `source` names the input in messages. Empty sidecar_yaml = no sidecar.
RobotModel ParseRobotModel(const std::string& urdf_xml, const std::string& source,
                           const std::string& tip = "", const std::string& sidecar_yaml = "",
                           const std::string& sidecar_source = "");

}  // namespace spatialchain
