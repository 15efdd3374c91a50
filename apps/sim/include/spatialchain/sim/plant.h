// The plant: what the robot's actuators do with a command. Commands arrive `delay_steps`
// periods late, get Gaussian noise (only while the applied command moves), are clipped to the
// velocity limits, and joints stop at their position limits. Every clip is counted.
#pragma once

#include <deque>
#include <random>
#include <string>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

struct PlantSettings {
  double command_noise = 0.0;  // std of additive Gaussian noise [unit/s]
  int delay_steps = 0;         // the command of tick t is applied at tick t + delay_steps
  unsigned seed = 1;
  bool IsValid(std::string* why) const;
};

// The command applied during one period.
struct AppliedCommand {
  Eigen::VectorXd u;           // after delay, noise and clipping
  Eigen::VectorXd requested;   // what arrived at the actuators (after delay and noise)
  bool stopped = false;        // the applied command was a stop
  bool velocity_clipped = false;  // some |u_i| exceeded its limit
  bool position_clipped = false;  // some joint met its position limit this period
};

class Plant {
 public:
  Plant(const RobotModel& robot, const PlantSettings& settings, double dt);

  // Queues the command computed this tick and returns the one to apply from `config` during
  // this period (zero during the first delay_steps ticks).
  AppliedCommand Apply(const Eigen::VectorXd& u, bool stopped, const ChainConfiguration& config);
  // The configuration tau ∈ [0, dt] into the period under the applied command `u` (joints
  // held at their position limits; u from Apply already stops them there).
  ChainConfiguration Advance(const ChainConfiguration& config, const Eigen::VectorXd& u,
                             double tau) const;

  int velocity_clips() const { return velocity_clips_; }
  int position_clips() const { return position_clips_; }

 private:
  const RobotModel& robot_;
  PlantSettings settings_;
  double dt_;
  std::deque<std::pair<Eigen::VectorXd, bool>> pending_;
  std::mt19937 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  Eigen::VectorXd limits_;  // |u_i| limits
  int velocity_clips_ = 0, position_clips_ = 0;
};

}  // namespace spatialchain
