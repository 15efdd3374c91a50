// Spheres kept behind planes (Coupled-MPC, BASELINES §3): for sphere i with world centre
// c_i(s) and each of its planes (n_j, b_j),
//     n_jᵀ c_i(s) − b_j + r_i + m − σ ≤ 0,
// with σ = u[slack_index] a slack control (σ = 0 without one). The state is the time-domain
// state s = (x, y, yaw, q).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/formulation/sphere_set.h"
#include "spatialchain/ocp/models.h"

namespace spatialchain {

// The planes {p : n_jᵀ p ≤ b_j} of one sphere's free region (world frame, n_j unit).
struct SpherePlanes {
  int sphere = 0;            // index into SphereSet::spheres
  Eigen::Matrix3Xd normals;  // 3 x m
  Eigen::VectorXd offsets;   // m
};

class SpherePlaneConstraint final : public ConstraintModel {
 public:
  SpherePlaneConstraint(std::shared_ptr<const RobotModel> robot, const SphereSet& spheres,
                        std::vector<SpherePlanes> planes, double margin, int nu,
                        int slack_index = -1);
  std::string name() const override { return "sphere_plane"; }
  std::unique_ptr<ConstraintData> CreateData() const override;
  void Calc(ConstraintData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  std::shared_ptr<const RobotModel> robot_;
  std::vector<BodySphere> spheres_;  // one per entry of planes_
  std::vector<SpherePlanes> planes_;
  double margin_;
  int slack_;
};

// c(f(x, u), u): a constraint of the next knot written on the stage that reaches it, so that
// the stage's controls (a slack) can relax it. `inner` acts on the propagation's next state
// with the stage's controls.
class PropagatedConstraint final : public ConstraintModel {
 public:
  PropagatedConstraint(std::shared_ptr<const DynamicsModel> dynamics,
                       std::shared_ptr<const ConstraintModel> inner);
  std::string name() const override { return inner_->name(); }
  std::unique_ptr<ConstraintData> CreateData() const override;
  void Calc(ConstraintData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  std::shared_ptr<const DynamicsModel> dynamics_;
  std::shared_ptr<const ConstraintModel> inner_;
};

}  // namespace spatialchain
