#include "spatialchain/sim/plant.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {

bool PlantSettings::IsValid(std::string* why) const {
  if (!(command_noise >= 0.0) || !std::isfinite(command_noise)) {
    if (why) *why = "command_noise must be finite and >= 0";
    return false;
  }
  if (delay_steps < 0) {
    if (why) *why = "delay_steps must be >= 0, got " + std::to_string(delay_steps);
    return false;
  }
  return true;
}

Plant::Plant(const RobotModel& robot, const PlantSettings& settings, double dt)
    : robot_(robot), settings_(settings), dt_(dt), rng_(settings.seed) {
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument("simulation: " + why);
  if (!(dt > 0.0)) throw std::invalid_argument("plant: dt must be > 0");
  limits_.resize(robot.num_stages());
  limits_.head<3>() << robot.base_limits.vx, robot.base_limits.vy, robot.base_limits.wz;
  for (int i = 0; i < robot.num_joints(); ++i) limits_[3 + i] = robot.joints[i].velocity;
}

AppliedCommand Plant::Apply(const Eigen::VectorXd& u, bool stopped,
                            const ChainConfiguration& config) {
  const int n = robot_.num_stages();
  if (u.size() != n) {
    throw std::invalid_argument("plant: command of size " + std::to_string(u.size()) +
                                ", expected " + std::to_string(n));
  }
  pending_.emplace_back(u, stopped);
  AppliedCommand out;
  out.requested = Eigen::VectorXd::Zero(n);
  out.stopped = true;
  if (static_cast<int>(pending_.size()) > settings_.delay_steps) {
    out.requested = pending_.front().first;
    out.stopped = pending_.front().second;
    pending_.pop_front();
  }
  // Noise on a moving command only: a stopped robot holds still (brakes).
  if (settings_.command_noise > 0 && !out.stopped) {
    for (int i = 0; i < n; ++i) out.requested[i] += settings_.command_noise * noise_(rng_);
  }
  out.u = out.requested.cwiseMax(-limits_).cwiseMin(limits_);
  out.velocity_clipped = (out.u - out.requested).cwiseAbs().maxCoeff() > 1e-12;
  for (int i = 0; i < robot_.num_joints(); ++i) {
    const ChainJoint& j = robot_.joints[i];
    double& v = out.u[3 + i];
    const double q = config.q[i];
    // At (or driven past within this period) a limit: stop there.
    if ((v > 0 && q + v * dt_ > j.upper) || (v < 0 && q + v * dt_ < j.lower)) {
      const double room = v > 0 ? std::max(0.0, j.upper - q) : std::min(0.0, j.lower - q);
      v = room / dt_;
      out.position_clipped = true;
    }
  }
  velocity_clips_ += out.velocity_clipped ? 1 : 0;
  position_clips_ += out.position_clipped ? 1 : 0;
  return out;
}

ChainConfiguration Plant::Advance(const ChainConfiguration& config, const Eigen::VectorXd& u,
                                  double tau) const {
  ChainConfiguration next = StepConfiguration(robot_, config, u, tau);
  for (int i = 0; i < robot_.num_joints(); ++i) {
    next.q[i] = std::clamp(next.q[i], std::min(robot_.joints[i].lower, config.q[i]),
                           std::max(robot_.joints[i].upper, config.q[i]));
  }
  return next;
}

}  // namespace spatialchain
