// Relaxed-barrier costs of SLQ-MPC (BASELINES §2, OCS2's RelaxedBarrierPenalty) as scalar
// stage costs of the time-domain state s = (x, y, yaw, q):
//     B(h) = −μ ln h                              h > δ
//          = μ (½((h − 2δ)/δ)² − ½ − ln δ)        h ≤ δ    (C² at h = δ)
// Gradients are exact; the Hessian is OCS2's Σ B″(h) ∇h ∇hᵀ (h's own curvature dropped).
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/formulation/sphere_set.h"
#include "spatialchain/ocp/models.h"

namespace spatialchain {

struct RelaxedBarrier {
  double mu = 5e-3;
  double delta = 1e-4;

  bool IsValid(std::string* why) const;
  double Value(double h) const;
  double Derivative(double h) const;
  double SecondDerivative(double h) const;
};

// Distance to the nearest obstacle at a world point and, when asked, its gradient (an ESDF).
using DistanceField = std::function<double(const Eigen::Vector3d& p, Eigen::Vector3d* gradient)>;

struct SphereBarrierOptions {
  RelaxedBarrier barrier;     // μ = 5e-3, δ = 1e-4 (BASELINES §2)
  double map_margin = 0.0;    // δ_map (0.5 √3 · resolution for an ESDF)
  double max_distance = 2.0;  // d is clamped here (so ℓ has a lower bound)
  double weight = 1.0;        // overall factor (Δt of the stage)

  bool IsValid(std::string* why) const;
};

// ℓ = weight · Σ_i B(h_i), h_i = min(d(c_i(s)), d_max) − r_i − δ_map.
class SphereBarrierCost final : public ScalarCostModel {
 public:
  SphereBarrierCost(std::shared_ptr<const RobotModel> robot, SphereSet spheres, DistanceField field,
                    const SphereBarrierOptions& options, int nu);
  std::string name() const override { return "sphere_barrier"; }
  double LowerBound() const override;
  std::unique_ptr<ScalarCostData> CreateData() const override;
  void Calc(ScalarCostData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ScalarCostData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  std::shared_ptr<const RobotModel> robot_;
  SphereSet spheres_;
  DistanceField field_;
  SphereBarrierOptions options_;
};

struct JointLimitBarrierOptions {
  RelaxedBarrier barrier{1e-2, 1e-3};  // BASELINES §2
  double margin = 5.0 * M_PI / 180.0;  // [rad or m] inside each limit
  double weight = 1.0;

  bool IsValid(std::string* why) const;
};

// ℓ = weight · Σ_j [B(q_j − lo_j − m) + B(hi_j − m − q_j)] over the joints with finite limits
// (revolute, prismatic); continuous joints are free.
class JointLimitBarrierCost final : public ScalarCostModel {
 public:
  JointLimitBarrierCost(const RobotModel& robot, const JointLimitBarrierOptions& options, int nu);
  std::string name() const override { return "joint_limit_barrier"; }
  double LowerBound() const override { return lower_bound_; }
  void Calc(ScalarCostData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ScalarCostData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;
  int num_limited() const { return static_cast<int>(index_.size()); }

 private:
  std::vector<int> index_;   // state index of each limited joint
  Eigen::VectorXd lo_, hi_;  // limits with the margin applied
  JointLimitBarrierOptions options_;
  double lower_bound_ = 0.0;
};

}  // namespace spatialchain
