// Audit: replay a logged trajectory through the ground truth alone (linear in configuration
// between rows) and list every contact. The log is the steps.csv of `simulate --out`, or any
// CSV whose first columns are t, x, y, yaw, q1..qn.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/sim/ground_truth.h"
#include "spatialchain/sim/scenario.h"
#include "spatialchain/sim/world.h"

namespace spatialchain {

struct LoggedTrajectory {
  std::vector<double> t;  // strictly increasing
  std::vector<ChainConfiguration> configs;
};

// Throws std::invalid_argument "FILE:LINE:COLUMN: ..." for a missing or unexpected column, a
// field that is not a finite number, a row that is too short, or a t that does not increase.
LoggedTrajectory ReadStepsCsv(const std::string& path, int num_joints);

struct AuditResult {
  // Every contact, once per contact episode: a pair in contact over consecutive rows' intervals
  // is listed at its first time. Sorted by time.
  std::vector<Contact> contacts;
  double min_clearance = 0.0;  // to obstacles, over the whole log (+inf: none within cull)
  long checked_intervals = 0;  // ground-truth sub-intervals
  int rows = 0;
  std::vector<std::string> warnings;  // what the ground truth does not check
  std::vector<std::pair<std::string, std::string>> allowed_pairs;  // never self-contacts
};

AuditResult AuditTrajectory(const RobotModel& robot, const std::vector<WorldBox>& obstacles,
                            const LoggedTrajectory& log, const GroundTruthOptions& options = {});

// The scenario's robot and obstacles, its simulation.substeps as the minimum samples, the log
// read from `steps_csv`. Bad input throws std::invalid_argument.
AuditResult AuditScenarioLog(const Scenario& scenario, const std::string& steps_csv);

}  // namespace spatialchain
