// The robot side of replay.json from a RobotModel (library sc_report_robot: sc_report +
// sc_formulation, no simulator): one ReplayLink per body with its shapes in the body frame,
// and the per-tick body poses. What the simulator calls when it fills ReplayData.
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/report/replay.h"

namespace spatialchain::report {

ReplayPose ToReplayPose(const Eigen::Isometry3d& T);
// Superellipsoids and polynomial sets become "bounds" (their bounding box, drawn as wireframe).
ReplayShape ToReplayShape(const PlacedShape& shape);
// One link per body (ReplayData::links; frame poses are body poses).
std::vector<ReplayLink> ReplayLinks(const RobotModel& robot);
// ReplayFrame::link_poses at `config` (ForwardKinematics body poses).
std::vector<ReplayPose> ReplayLinkPoses(const RobotModel& robot, const ChainConfiguration& config);

}  // namespace spatialchain::report
