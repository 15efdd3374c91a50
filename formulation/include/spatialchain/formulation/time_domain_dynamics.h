// Time-domain propagation of the mobile manipulator for the MPC baselines.
//
// State s = (x, y, yaw, q) ∈ R^(3+n) (a vector state: yaw is not wrapped), controls
// u = (v_x, v_y, ω, q̇ [, slack…]) with the base velocities in the body frame, held constant
// over the stage's Δt. Extra trailing controls (slacks) do not move the robot.
#pragma once

#include <memory>

#include "spatialchain/ocp/models.h"

namespace spatialchain {

enum class TimeIntegrator {
  // Exact for constant body velocities: yaw' = yaw + ωΔt, p' = p + R(yaw) M(ωΔt) v Δt with
  // M(φ) = [sin φ/φ, −(1−cos φ)/φ; (1−cos φ)/φ, sin φ/φ] (series below |φ| = 1e-3).
  kExact,
  // Classical RK4 (Coupled-MPC, BASELINES §3). Yaw is linear in time, so RK4's position step is
  // Simpson's rule: p' = p + Δt/6 (R(yaw) + 4 R(yaw + ωΔt/2) + R(yaw + ωΔt)) v.
  kRk4,
};
const char* TimeIntegratorName(TimeIntegrator integrator);

class BaseArmPropagation final : public DynamicsModel {
 public:
  // num_joints arm joints; nu = 3 + num_joints + num_extra controls.
  BaseArmPropagation(int num_joints, double dt, TimeIntegrator integrator, int num_extra = 0);

  double dt() const { return dt_; }
  TimeIntegrator integrator() const { return integrator_; }
  void Calc(DynamicsData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(DynamicsData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  // Position increment Δp (world) and its derivatives by yaw, ω and the body velocity v.
  void BaseStep(double yaw, double w, const Eigen::Vector2d& v, Eigen::Vector2d* dp,
                Eigen::Vector2d* dp_dyaw, Eigen::Vector2d* dp_dw, Eigen::Matrix2d* dp_dv) const;

  int nj_;
  double dt_;
  TimeIntegrator integrator_;
};

}  // namespace spatialchain
