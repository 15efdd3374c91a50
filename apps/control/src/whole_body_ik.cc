#include "spatialchain/control/whole_body_ik.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {
namespace {

constexpr double kPi = 3.14159265358979323846;

double WrapNear(double v, double centre) { return centre + std::remainder(v - centre, 2.0 * kPi); }

// Joint limits (finite ones) by projection.
void ClampJoints(const RobotModel& robot, Eigen::VectorXd* q) {
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[static_cast<std::size_t>(i)];
    (*q)[i] = std::clamp((*q)[i], j.lower, j.upper);
  }
}

void Apply(const Eigen::VectorXd& dz, ChainConfiguration* c) {
  c->x += dz[0];
  c->y += dz[1];
  c->yaw += dz[2];
  c->q += dz.tail(c->q.size());
}

bool Converged(const Vector6d& e, double tol) {
  return e.head<3>().norm() <= tol && e.tail<3>().norm() <= tol;
}

double MaxDifference(const ChainConfiguration& a, const ChainConfiguration& b) {
  double d = std::max({std::abs(a.x - b.x), std::abs(a.y - b.y),
                       std::abs(std::remainder(a.yaw - b.yaw, 2.0 * kPi))});
  return std::max(d, (a.q - b.q).cwiseAbs().maxCoeff());
}

}  // namespace

bool IkOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (solutions < 1) return fail("ik.solutions must be >= 1, got " + std::to_string(solutions));
  if (max_restarts < solutions) return fail("ik.max_restarts must be >= ik.solutions");
  if (max_iterations < 1) return fail("ik.max_iterations must be >= 1");
  if (!(damping > 0.0)) return fail("ik.damping must be > 0, got " + std::to_string(damping));
  if (!(tolerance > 0.0)) return fail("ik.tolerance must be > 0");
  if (!(base_radius > 0.0)) return fail("ik.base_radius must be > 0");
  if (!(min_clearance >= 0.0)) return fail("ik.min_clearance must be >= 0");
  if (!(distinct >= 0.0)) return fail("ik.distinct must be >= 0");
  return true;
}

Vector6d ToolPoseError(const RobotModel& robot, const ChainConfiguration& config,
                       const Eigen::Isometry3d& target) {
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, config, &bodies, &tool);
  Vector6d e;
  e.head<3>() = tool.translation() - target.translation();
  const Eigen::AngleAxisd aa(tool.linear() * target.linear().transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

Eigen::MatrixXd ToolJacobian(const RobotModel& robot, const ChainConfiguration& config) {
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, config, &bodies, &tool);
  const Eigen::Vector3d p = tool.translation();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, robot.num_stages());
  J(0, 0) = 1.0;
  J(1, 1) = 1.0;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  J.block<3, 1>(0, 2) = z.cross(p - bodies[0].translation());
  J.block<3, 1>(3, 2) = z;
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[static_cast<std::size_t>(i)];
    const Eigen::Isometry3d& frame = bodies[static_cast<std::size_t>(i) + 1];
    const Eigen::Vector3d a = frame.linear() * j.axis;
    if (j.type == JointType::kPrismatic) {
      J.block<3, 1>(0, 3 + i) = a;
    } else {
      J.block<3, 1>(0, 3 + i) = a.cross(p - frame.translation());
      J.block<3, 1>(3, 3 + i) = a;
    }
  }
  return J;
}

// Levenberg–Marquardt: accept a step that lowers ‖e‖ (λ shrinks), else grow λ and retry.
bool SolveIkFrom(const RobotModel& robot, const Eigen::Isometry3d& target, const IkOptions& options,
                 ChainConfiguration* config) {
  double lambda = options.damping;
  Vector6d e = ToolPoseError(robot, *config, target);
  const int n = robot.num_stages();
  for (int it = 0; it < options.max_iterations; ++it) {
    if (Converged(e, options.tolerance)) return true;
    const Eigen::MatrixXd J = ToolJacobian(robot, *config);
    const Eigen::MatrixXd A = J.transpose() * J + lambda * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd dz = -A.ldlt().solve(J.transpose() * e);
    ChainConfiguration trial = *config;
    Apply(dz, &trial);
    ClampJoints(robot, &trial.q);
    const Vector6d et = ToolPoseError(robot, trial, target);
    if (et.norm() < e.norm()) {
      *config = trial;
      e = et;
      lambda = std::max(lambda * 0.3, 1e-9);
    } else {
      lambda *= 10.0;
      if (lambda > 1e6) break;
    }
  }
  return Converged(e, options.tolerance);
}

std::vector<ChainConfiguration> CollisionFreeIk(
    const RobotModel& robot, const Eigen::Isometry3d& target, const MapClearance& map,
    const ChainConfiguration& near, const Eigen::Vector2d& base_lower,
    const Eigen::Vector2d& base_upper, const IkOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("CollisionFreeIk: " + why);
  near.Validate(robot);
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d t = target.translation();
  std::vector<ChainConfiguration> out;
  for (int r = 0; r < options.max_restarts && static_cast<int>(out.size()) < options.solutions;
       ++r) {
    // Seed: base in the disc about the target, facing it within ±90°, joints uniform.
    ChainConfiguration c = near;
    const double rho = options.base_radius * std::sqrt(unit(rng));
    const double phi = 2.0 * kPi * unit(rng);
    c.x = t.x() + rho * std::cos(phi);
    c.y = t.y() + rho * std::sin(phi);
    c.yaw = std::atan2(t.y() - c.y, t.x() - c.x) + kPi * (unit(rng) - 0.5);
    for (int i = 0; i < robot.num_joints(); ++i) {
      const ChainJoint& j = robot.joints[static_cast<std::size_t>(i)];
      const bool bounded = std::isfinite(j.lower) && std::isfinite(j.upper);
      const double lo = bounded ? j.lower : near.q[i] - kPi;
      const double hi = bounded ? j.upper : near.q[i] + kPi;
      c.q[i] = lo + (hi - lo) * unit(rng);
    }
    if (!SolveIkFrom(robot, target, options, &c)) continue;
    for (int i = 0; i < robot.num_joints(); ++i) {
      if (robot.joints[static_cast<std::size_t>(i)].type == JointType::kContinuous) {
        c.q[i] = WrapNear(c.q[i], near.q[i]);
      }
    }
    c.yaw = std::remainder(c.yaw, 2.0 * kPi);
    if (c.x < base_lower.x() || c.y < base_lower.y() || c.x > base_upper.x() ||
        c.y > base_upper.y()) {
      continue;
    }
    const bool distinct = std::none_of(out.begin(), out.end(), [&](const ChainConfiguration& s) {
      return MaxDifference(s, c) < options.distinct;
    });
    if (distinct && map.Clear(c, options.min_clearance)) out.push_back(c);
  }
  return out;
}

}  // namespace spatialchain
