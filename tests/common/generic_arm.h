// Generic serial arms of any length on the default robot's holonomic base, for the chain-length
// benchmark (`sc_bench --benchmark_filter=^chain/`) and its tests.
//
// N revolute joints, axes z, y, y repeating (a roll and two pitches), link i of length
// ∝ (2N − i) so that the links shrink to half the first one's length towards the tool and add
// up to `reach`; each link a capsule along its joint frame's z axis. At q = 0 the arm is a
// planar arc from straight up to pointing forward (`bend`), so that the start posture of the
// problem sets is bent for every N. The base is gen3_mobile's (box 0.762 × 0.612 × 0.26 m,
// velocity limits 0.5, 0.5, 1.0, arm mount at (0.2625, 0, 0.2745)). The robot is written as a
// URDF and a sidecar string and read by ParseRobotModel: the same loader, defaults and region
// boxes as a robot from a file. Deterministic.
#pragma once

#include <string>
#include <vector>

#include "common/example_problems.h"
#include "spatialchain/formulation/robot_model.h"

namespace spatialchain::examples {

struct GenericArmOptions {
  int joints = 6;               // N ≥ 1 (stages: 3 + N)
  double reach = 1.0;           // sum of the link lengths [m], mount to tool
  double joint_limit = 2.0;     // position limits ±joint_limit [rad]
  double joint_velocity = 1.4;  // |θ̇| limit [rad/s]
  double max_radius = 0.045;    // capsule radius: min(max_radius, 0.3 · link length)
  // Total pitch of the zero posture [rad], shared equally by the pitch (y) joints' fixed frames:
  // at q = 0 the arm is an arc from straight up to pointing forward (+x), not a straight line,
  // whose tool would be singular along the arm.
  double bend = 1.5707963267948966;

  bool IsValid(std::string* why) const;
};

// Link lengths, mount to tool (N entries adding up to options.reach).
std::vector<double> GenericArmLinkLengths(const GenericArmOptions& options);

// The URDF and sidecar texts (what GenericArm parses). Throw std::invalid_argument on invalid
// options, with the reason.
std::string GenericArmUrdf(const GenericArmOptions& options);
std::string GenericArmSidecar(const GenericArmOptions& options);

// The robot "generic_arm_<N>" (source "generic_arm_<N>.urdf").
RobotModel GenericArm(const GenericArmOptions& options);
inline RobotModel GenericArm(int joints) {
  GenericArmOptions o;
  o.joints = joints;
  return GenericArm(o);
}

// The `reach` problem of the `default` problem set (spatialchain/compare/problem_sets.h: tool
// target 3 cm and 0.05 rad from the start pose, base position term, control weights 1e-3,
// speed and position bounds) on GenericArm(joints), from zero controls. Name "arm<N>_reach".
ExampleProblem GenericArmReach(int joints);

}  // namespace spatialchain::examples
