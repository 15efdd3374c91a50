// A mobile manipulator as a serial chain: three virtual base stages (x, y, yaw) followed by one
// stage per actuated arm joint, with the link shapes attached to the moving bodies.
#pragma once

#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/shape.h"

namespace spatialchain {

enum class JointType { kRevolute, kContinuous, kPrismatic };
const char* JointTypeName(JointType type);

// One actuated joint of the arm. The joint's motion acts in the joint frame, which sits at
// `origin` in the parent body frame (fixed joints before it are folded into `origin`).
struct ChainJoint {
  std::string name;
  JointType type = JointType::kRevolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, joint frame
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  double lower = -std::numeric_limits<double>::infinity();  // position limits
  double upper = std::numeric_limits<double>::infinity();
  double velocity = std::numeric_limits<double>::infinity();  // |θ̇| limit
  std::string parent_link, child_link;
};

// A rigid group of URDF links moving together (a link and its fixed-joint descendants).
struct Body {
  std::string name;  // the URDF link whose frame is the body frame
  struct LinkFrame {
    std::string link;
    Eigen::Isometry3d offset;  // body frame ← link frame
  };
  std::vector<LinkFrame> links;  // includes the body link itself (identity offset) first
  std::vector<PlacedShape> shapes;
  // Skeleton segment (body frame): the link's midline, the seed of its free region.
  Eigen::Vector3d segment_start = Eigen::Vector3d::Zero();
  Eigen::Vector3d segment_end = Eigen::Vector3d::Zero();
  // Region bounding box (a, b, c) of SPEC §4; zero = use the toolkit's default for this body
  // (the loader fills it for every body with shapes, see robot_loader.h "Defaults").
  Eigen::Vector3d region_box = Eigen::Vector3d::Zero();
  // Where segment and region_box came from: the sidecar's path, or "default (...)".
  std::string segment_source, region_box_source;
};

struct BaseLimits {
  double vx = 0.5, vy = 0.5, wz = 1.0;  // |v_x|, |v_y| [m/s], |ω| [rad/s]
};

// What the toolkit knows of a robot. Built by LoadRobotModel (robot_loader.h); immutable after.
struct RobotModel {
  std::string name;
  std::string source;  // file it came from
  std::string root_link, tip_link;
  BaseLimits base_limits;
  double base_height = 0.0;  // z of the base frame above the floor
  std::vector<ChainJoint> joints;  // actuated arm joints, root to tip
  // bodies[0] = the base (knot 3), bodies[i] = child body of joints[i-1] (knot 3 + i).
  std::vector<Body> bodies;
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();  // last body ← tip (tool) frame
  std::vector<std::string> ignored_links;  // off-chain links behind moving joints
  std::vector<std::string> warnings;       // e.g. mesh collisions without a sidecar shape
  // Sidecar `allowed_collisions`: URDF link pairs whose contact the ground truth never reports
  // as self-collision (added to the pairs it derives from the URDF itself).
  std::vector<std::pair<std::string, std::string>> allowed_collisions;
  // Start ("home") posture of the arm: sidecar `home`, else empty (ChainConfiguration::Neutral
  // then takes the middle of the limits).
  Eigen::VectorXd home;
  // Named arm postures of the sidecar's `postures` (e.g. `folded`: every link low, for passing
  // under obstacles; a scenario starts there with `task.start.posture`).
  std::map<std::string, Eigen::VectorXd> postures;
  // Where the values a URDF cannot hold came from: the sidecar's path, "option" (tip given by
  // the caller) or "default (...)" naming the default (robot_loader.h "Defaults").
  struct Sources {
    std::string tip, base_limits, base_height, home, allowed_collisions;
  } sources;

  int num_joints() const { return static_cast<int>(joints.size()); }
  int num_stages() const { return 3 + num_joints(); }
  // Stage names: base_x, base_y, base_yaw, then the joint names.
  std::vector<std::string> StageNames() const;
  // Knot index of body b (knot 0 is the base before the step; bodies start at knot 3).
  static int BodyKnot(int body) { return 3 + body; }
};

// The measured state at time t: base pose on the floor and joint positions.
struct ChainConfiguration {
  double x = 0.0, y = 0.0, yaw = 0.0;
  Eigen::VectorXd q;

  // Parses "x,y,yaw,q1,…,qn"; throws std::invalid_argument naming the bad entry.
  static ChainConfiguration Parse(const std::string& text, int num_joints);
  // Zero base pose, joints at robot.home when set, else 0 where 0 is within the limits and the
  // middle of the limits where it is not.
  static ChainConfiguration Neutral(const RobotModel& robot);
  // Throws std::invalid_argument naming the field ("q[2] is NaN", "expected 6 joints, got 5").
  void Validate(const RobotModel& robot) const;
};

}  // namespace spatialchain
