#include "ground_truth_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spatialchain::gt {
namespace {

// Bounds on the distance between consecutive body origins (|joint offset| + prismatic travel).
std::vector<double> ChainSegments(const RobotModel& robot) {
  std::vector<double> seg;
  for (const ChainJoint& j : robot.joints) {
    double travel = 0.0;
    if (j.type == JointType::kPrismatic) {
      travel = std::max(std::abs(j.lower), std::abs(j.upper));
      if (!std::isfinite(travel)) {
        throw std::invalid_argument("ground truth: prismatic joint '" + j.name +
                                    "' has no finite limits; its motion bound is undefined");
      }
    }
    seg.push_back(j.origin.translation().norm() + travel);
  }
  return seg;
}

// Lever arms (see Levers): a point at distance `reach` from its body origin is within
// Σ segments of the origin of every earlier body, hence of every earlier joint axis.
Levers LeversOf(const RobotModel& robot, const std::vector<double>& seg, const CollisionPiece& p) {
  const double reach = p.origin.translation().norm() + p.bound_radius;
  Levers out;
  out.levers = Eigen::VectorXd::Zero(robot.num_joints());
  double from_body = reach;  // bound on the distance from the origin of body k to the point
  for (int k = p.body - 1; k >= 0; --k) {
    // Joint k moves body k+1 (whose origin is on joint k's axis).
    out.levers[k] = robot.joints[k].type == JointType::kPrismatic ? 1.0 : from_body;
    from_body += seg[k];
  }
  out.yaw_lever = from_body;
  return out;
}

}  // namespace

TruthModel BuildTruthModel(const RobotModel& robot, const std::string& urdf_xml, double tolerance) {
  TruthModel m;
  static_cast<UrdfCollision&>(m) = LoadUrdfCollision(robot, urdf_xml, tolerance);
  const std::vector<double> seg = ChainSegments(robot);
  for (const CollisionPiece& p : m.pieces) m.motion.push_back(LeversOf(robot, seg, p));
  return m;
}

}  // namespace spatialchain::gt
