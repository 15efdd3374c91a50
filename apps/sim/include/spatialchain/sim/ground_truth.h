// Ground truth, independent of the controller (SPEC §5): the URDF collision geometry of every
// link (not the sidecar shapes the controller plans with) against every true obstacle, the
// floor (arm links) and the robot's other links (non-allowed pairs), checked continuously over
// a motion by conservative advancement. The geometry and its allowed pairs are
// formulation/urdf_collision.h, which the RRT baseline's validity checker uses too.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/formulation/urdf_collision.h"
#include "spatialchain/sim/world.h"

namespace spatialchain {

struct GroundTruthOptions {
  // Obstacle pairs that stay farther apart than this over a whole interval are not measured:
  // clearances are exact up to `cull` (min_clearance = +inf when nothing is that close).
  double cull = 2.0;
  // A measured distance at or below this is a contact [m]. Between samples the certified lower
  // bound on every distance stays above tolerance / 2 > 0, so no true contact is missed.
  double contact_tolerance = kContactTolerance;  // 1e-4
  // A pair that its first measurement does not certify for the whole interval is measured at
  // least at this many uniform samples of it (scenario `simulation.substeps`), adaptive
  // samples on top.
  int min_samples = 1;
  // URDF text to read the collision geometry from; empty: read the file robot.source.
  std::string urdf_xml;
  bool IsValid(std::string* why) const;
};

struct Contact {
  std::string kind;   // "obstacle", "floor" or "self"
  std::string body;   // the RobotModel body the link belongs to
  std::string link;   // the URDF link
  std::string other;  // the obstacle's label, "floor", or the other link (self)
  double time = 0.0;  // first sample at which the pair was within the contact tolerance
};

struct ClearanceReport {
  bool contact = false;
  // Minimum measured link–obstacle distance (floor and self pairs not included); 0 on contact.
  double min_clearance = std::numeric_limits<double>::infinity();
  // The first contact (earliest time), else the closest link–obstacle pair.
  std::string kind, body, link, obstacle;
  double time = 0.0;
  std::vector<Contact> contacts;  // every pair that came into contact, at its first time
  long intervals = 0;             // sub-intervals certified (robot poses evaluated)
};

// A motion config(t), t ∈ [t0, t1], with bounds on its rates over the interval: the base's
// translational speed, |yaw rate| and |joint rates| (what the motion bound is computed from).
struct Motion {
  double t0 = 0.0, t1 = 0.0;
  std::function<void(double t, ChainConfiguration* out)> at;
  double base_speed = 0.0;
  double yaw_rate = 0.0;
  Eigen::VectorXd joint_rates;
};

// Linear interpolation in configuration between (t0, a) and (t1, b), t1 >= t0.
Motion LinearMotion(const ChainConfiguration& a, double t0, const ChainConfiguration& b, double t1);

class GroundTruth {
 public:
  // Reads the URDF collision geometry and derives the allowed self-collision pairs: links
  // adjacent through any joint, pairs in contact at the neutral and the zero configuration
  // (MoveIt's SRDF rules "Adjacent" and "Default"), plus robot.allowed_collisions (sidecar).
  // Throws std::invalid_argument for an unreadable URDF or a prismatic joint without limits.
  explicit GroundTruth(const RobotModel& robot, const GroundTruthOptions& options = {});
  ~GroundTruth();
  GroundTruth(GroundTruth&&) noexcept;
  GroundTruth& operator=(GroundTruth&&) noexcept;

  // One instant.
  ClearanceReport Check(const ChainConfiguration& config, const std::vector<WorldBox>& obstacles,
                        double time) const;
  // The whole motion (conservative advancement). Not thread-safe (scratch buffers).
  ClearanceReport CheckMotion(const Motion& motion, const std::vector<WorldBox>& obstacles) const;

  // Link pairs never reported as self-collision (sorted names, sorted list).
  const std::vector<std::pair<std::string, std::string>>& allowed_pairs() const;
  // What is not checked (mesh collisions without a loader, links off the chain).
  const std::vector<std::string>& warnings() const;
  // The motion bound of the README: max speed of any point of `link` under `motion`'s rates.
  double SpeedBound(const std::string& link, const Motion& motion) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
