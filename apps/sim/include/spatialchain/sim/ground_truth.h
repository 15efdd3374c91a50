// Ground truth, independent of the controller: FCL between every link's true shape and every
// true obstacle (SPEC §5). FCL stays inside ground_truth.cc.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "spatialchain/sim/world.h"
#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

struct ClearanceReport {
  bool contact = false;
  double min_clearance = 0.0;  // min distance over all (shape, obstacle) pairs; 0 on contact
  std::string body, obstacle;  // the closest pair (the first contact when contact)
};

class GroundTruth {
 public:
  // Shapes without an FCL primitive (superellipsoid, polynomial set) are checked through their
  // bounding box, which contains them: contacts can be over-reported, never missed.
  explicit GroundTruth(const RobotModel& robot);
  ~GroundTruth();
  GroundTruth(GroundTruth&&) noexcept;
  GroundTruth& operator=(GroundTruth&&) noexcept;

  // Obstacles farther than `cull` from every shape's bounding sphere are skipped.
  ClearanceReport Check(const ChainConfiguration& config, const std::vector<WorldBox>& obstacles,
                        double time, double cull = 2.0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
