#include "spatialchain/formulation/relaxed_barrier.h"

#include <algorithm>
#include <stdexcept>

#include "spatialchain/formulation/whole_body_kinematics.h"

namespace spatialchain {
namespace {

bool Fail(std::string* why, const std::string& m) {
  if (why) *why = m;
  return false;
}
bool PositiveFinite(double v) { return v > 0.0 && std::isfinite(v); }

struct SphereBarrierData final : ScalarCostData {
  SphereBarrierData(const RobotModel& robot, int nu)
      : ScalarCostData(3 + robot.num_joints(), nu),
        kin(robot),
        jp(3, 3 + robot.num_joints()),
        grad_h(3 + robot.num_joints()) {}
  WholeBodyKinematics kin;
  Eigen::MatrixXd jp;
  Eigen::VectorXd grad_h;
};

}  // namespace

bool RelaxedBarrier::IsValid(std::string* why) const {
  if (!PositiveFinite(mu))
    return Fail(why, "barrier mu must be finite and > 0, got " + std::to_string(mu));
  if (!PositiveFinite(delta)) {
    return Fail(why, "barrier delta must be finite and > 0, got " + std::to_string(delta));
  }
  return true;
}

double RelaxedBarrier::Value(double h) const {
  if (h > delta) return -mu * std::log(h);
  const double z = (h - 2.0 * delta) / delta;
  return mu * (0.5 * z * z - 0.5 - std::log(delta));
}

double RelaxedBarrier::Derivative(double h) const {
  if (h > delta) return -mu / h;
  return mu * (h - 2.0 * delta) / (delta * delta);
}

double RelaxedBarrier::SecondDerivative(double h) const {
  if (h > delta) return mu / (h * h);
  return mu / (delta * delta);
}

bool SphereBarrierOptions::IsValid(std::string* why) const {
  if (!barrier.IsValid(why)) return false;
  if (!(map_margin >= 0.0) || !std::isfinite(map_margin)) {
    return Fail(why, "map_margin must be finite and >= 0, got " + std::to_string(map_margin));
  }
  if (!PositiveFinite(max_distance)) {
    return Fail(why, "max_distance must be finite and > 0, got " + std::to_string(max_distance));
  }
  if (!(weight >= 0.0) || !std::isfinite(weight)) {
    return Fail(why, "weight must be finite and >= 0, got " + std::to_string(weight));
  }
  return true;
}

SphereBarrierCost::SphereBarrierCost(std::shared_ptr<const RobotModel> robot, SphereSet spheres,
                                     DistanceField field, const SphereBarrierOptions& options,
                                     int nu)
    : ScalarCostModel(std::make_shared<EuclideanSpace>(3 + (robot ? robot->num_joints() : 0)), nu),
      robot_(std::move(robot)),
      spheres_(std::move(spheres)),
      field_(std::move(field)),
      options_(options) {
  std::string why;
  if (!robot_) throw std::invalid_argument("SphereBarrierCost: robot must be set");
  if (!field_) throw std::invalid_argument("SphereBarrierCost: distance field must be set");
  if (!options.IsValid(&why)) throw std::invalid_argument("SphereBarrierCost: " + why);
  for (const auto& s : spheres_.spheres) {
    if (s.body < 0 || s.body >= static_cast<int>(robot_->bodies.size())) {
      throw std::invalid_argument("SphereBarrierCost: sphere on body " + std::to_string(s.body) +
                                  ", the robot has " + std::to_string(robot_->bodies.size()));
    }
  }
}

double SphereBarrierCost::LowerBound() const {
  // B decreases in h and h ≤ d_max − r − δ_map; one μ below keeps sqrt(2(ℓ − bound)) away from 0.
  double b = 0.0;
  for (const auto& s : spheres_.spheres) {
    b += options_.barrier.Value(options_.max_distance - s.radius - options_.map_margin);
  }
  return options_.weight * (b - options_.barrier.mu);
}

std::unique_ptr<ScalarCostData> SphereBarrierCost::CreateData() const {
  return std::make_unique<SphereBarrierData>(*robot_, nu());
}

void SphereBarrierCost::Calc(ScalarCostData* data, const ConstVectorRef& x,
                             const ConstVectorRef&) const {
  auto* d = static_cast<SphereBarrierData*>(data);
  d->kin.Update(x);
  double sum = 0.0;
  for (const auto& s : spheres_.spheres) {
    const Eigen::Vector3d c = d->kin.body(s.body) * s.centre;
    const double dist = std::min(field_(c, nullptr), options_.max_distance);
    sum += options_.barrier.Value(dist - s.radius - options_.map_margin);
  }
  d->value = options_.weight * sum;
}

void SphereBarrierCost::CalcDiff(ScalarCostData* data, const ConstVectorRef& x,
                                 const ConstVectorRef&) const {
  auto* d = static_cast<SphereBarrierData*>(data);
  d->kin.Update(x);
  d->value = 0.0;
  d->Lx.setZero();
  d->Lxx.setZero();
  d->Lu.setZero();
  d->Luu.setZero();
  d->Lux.setZero();
  const double w = options_.weight;
  for (const auto& s : spheres_.spheres) {
    const Eigen::Vector3d c = d->kin.body(s.body) * s.centre;
    Eigen::Vector3d g;
    double dist = field_(c, &g);
    if (dist >= options_.max_distance) {
      dist = options_.max_distance;
      g.setZero();
    }
    const double h = dist - s.radius - options_.map_margin;
    d->value += w * options_.barrier.Value(h);
    if (g.squaredNorm() == 0.0) continue;
    d->kin.PointJacobian(s.body, c, d->jp);
    d->grad_h.noalias() = d->jp.transpose() * g;
    d->Lx.noalias() += w * options_.barrier.Derivative(h) * d->grad_h;
    d->Lxx.noalias() +=
        w * options_.barrier.SecondDerivative(h) * d->grad_h * d->grad_h.transpose();
  }
}

bool JointLimitBarrierOptions::IsValid(std::string* why) const {
  if (!barrier.IsValid(why)) return false;
  if (!(margin >= 0.0) || !std::isfinite(margin)) {
    return Fail(why, "margin must be finite and >= 0, got " + std::to_string(margin));
  }
  if (!(weight >= 0.0) || !std::isfinite(weight)) {
    return Fail(why, "weight must be finite and >= 0, got " + std::to_string(weight));
  }
  return true;
}

JointLimitBarrierCost::JointLimitBarrierCost(const RobotModel& robot,
                                             const JointLimitBarrierOptions& options, int nu)
    : ScalarCostModel(std::make_shared<EuclideanSpace>(3 + robot.num_joints()), nu),
      options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("JointLimitBarrierCost: " + why);
  std::vector<double> lo, hi;
  for (int j = 0; j < robot.num_joints(); ++j) {
    const ChainJoint& cj = robot.joints[j];
    if (cj.type == JointType::kContinuous || !std::isfinite(cj.lower) || !std::isfinite(cj.upper)) {
      continue;
    }
    const double l = cj.lower + options.margin, u = cj.upper - options.margin;
    if (!(u > l)) {
      throw std::invalid_argument("JointLimitBarrierCost: joint '" + cj.name + "' range [" +
                                  std::to_string(cj.lower) + ", " + std::to_string(cj.upper) +
                                  "] leaves nothing inside the margin " +
                                  std::to_string(options.margin));
    }
    index_.push_back(3 + j);
    lo.push_back(l);
    hi.push_back(u);
  }
  lo_ = Eigen::Map<Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  hi_ = Eigen::Map<Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
  // B(h) + B(W − h) is convex and symmetric, smallest at h = W/2; one μ below that.
  double b = 0.0;
  for (int i = 0; i < lo_.size(); ++i) {
    b += 2.0 * options.barrier.Value(0.5 * (hi_[i] - lo_[i])) - options.barrier.mu;
  }
  lower_bound_ = options.weight * b;
}

void JointLimitBarrierCost::Calc(ScalarCostData* data, const ConstVectorRef& x,
                                 const ConstVectorRef&) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < index_.size(); ++i) {
    const double q = x[index_[i]];
    sum += options_.barrier.Value(q - lo_[i]) + options_.barrier.Value(hi_[i] - q);
  }
  data->value = options_.weight * sum;
}

void JointLimitBarrierCost::CalcDiff(ScalarCostData* data, const ConstVectorRef& x,
                                     const ConstVectorRef& u) const {
  Calc(data, x, u);
  data->Lx.setZero();
  data->Lxx.setZero();
  data->Lu.setZero();
  data->Luu.setZero();
  data->Lux.setZero();
  const double w = options_.weight;
  const RelaxedBarrier& b = options_.barrier;
  for (std::size_t i = 0; i < index_.size(); ++i) {
    const int k = index_[i];
    const double q = x[k];
    data->Lx[k] = w * (b.Derivative(q - lo_[i]) - b.Derivative(hi_[i] - q));
    data->Lxx(k, k) = w * (b.SecondDerivative(q - lo_[i]) + b.SecondDerivative(hi_[i] - q));
  }
}

}  // namespace spatialchain
