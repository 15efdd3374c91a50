// The spatial chain (SPEC §2): the single-step control problem of a mobile manipulator written as
// a stage-wise problem along its kinematic chain — base x, base y, base yaw, one stage per arm
// joint — with knot k+1 = knot k · T_fixed · Motion(u_k Δt).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/pose.h"
#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/ocp/problem.h"

namespace spatialchain {

// x_{k+1} = x_k · T_fixed · Motion(u Δt), Motion a rotation about or translation along `axis`.
class JointPropagation final : public DynamicsModel {
 public:
  JointPropagation(const Eigen::Isometry3d& fixed, const Eigen::Vector3d& axis, bool prismatic,
                   double dt);
  void Calc(DynamicsData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(DynamicsData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

  const Eigen::Isometry3d& fixed() const { return fixed_; }
  const Eigen::Vector3d& axis() const { return axis_; }
  bool prismatic() const { return prismatic_; }
  double dt() const { return dt_; }
  // In place (SpatialChainProblem::Update); dt checked as in the constructor.
  void Set(const Eigen::Isometry3d& fixed, double dt);

 private:
  Eigen::Isometry3d fixed_;
  Eigen::Vector3d axis_;
  bool prismatic_;
  double dt_;
};

enum class PoseComponents { kPosition, kOrientation, kBoth };
const char* PoseComponentsName(PoseComponents c);

// Pose tracking of the frame x · offset against a target: r = [p − p̂ ; e_r] with the paper's
// quaternion error e_r = r_w r̂_v − r̂_w r_v + r̂_v × r_v (the vector part of r⁻¹ ⊗ r̂), or one
// of the two halves. Residual size 3 or 6.
class PoseResidual final : public ResidualModel {
 public:
  PoseResidual(const Eigen::Isometry3d& target, PoseComponents components, int nu,
               const Eigen::Isometry3d& offset = Eigen::Isometry3d::Identity());
  std::string name() const override;
  void Calc(ResidualData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ResidualData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;
  PoseComponents components() const { return components_; }
  // In place (SpatialChainProblem::Update); checked as in the constructor.
  void set_target(const Eigen::Isometry3d& target);

 private:
  Eigen::Vector3d target_p_;
  Eigen::Quaterniond target_q_;
  PoseComponents components_;
  Eigen::Isometry3d offset_;
};

// A point of a link (body frame) kept behind a plane: n·(p + R point) − d ≤ 0.
class HalfSpaceConstraint final : public ConstraintModel {
 public:
  HalfSpaceConstraint(const Eigen::Vector3d& normal, double offset, const Eigen::Vector3d& point,
                      int nu, std::string label = "halfspace");
  std::string name() const override { return label_; }
  void Calc(ConstraintData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  Eigen::Vector3d normal_;
  double offset_;
  Eigen::Vector3d point_;
  std::string label_;
};

struct PoseTarget {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  PoseComponents components = PoseComponents::kBoth;
  Eigen::VectorXd weights;  // diagonal Q: 3 (one component) or 6 (both) entries, ≥ 0
};

// Everything of one control tick except the robot and its measured state.
struct SpatialChainTask {
  double dt = 0.05;
  // knot_targets[k] tracks knot k (k = 1 … N; index 0 unused); may be shorter than N+1.
  std::vector<std::optional<PoseTarget>> knot_targets;
  std::optional<PoseTarget> tool_target;  // terminal end-effector pose (x_N · T_tool)
  Eigen::VectorXd control_reference;      // û, N entries (empty: zeros)
  Eigen::VectorXd control_weights;        // R_k, N entries (empty: all 1e-3)
  // Extra inequality constraints on knots (k ≥ 1). Their nu must be ChainConstraintNu(robot, k).
  struct KnotConstraint {
    int knot = 0;
    std::shared_ptr<const ConstraintModel> constraint;
  };
  std::vector<KnotConstraint> constraints;

  bool IsValid(const RobotModel& robot, std::string* why) const;
};

// Control size of the stage that carries knot k's constraints (1 for k < N, 0 for k = N).
int ChainConstraintNu(const RobotModel& robot, int knot);

// u_k ∈ [max(u_min, (θ_min − θ^t)/Δt), min(u_max, (θ_max − θ^t)/Δt)] (SPEC §2). A joint already
// beyond a limit gets the degenerate interval that moves it back fastest.
void ChainControlBounds(const RobotModel& robot, const ChainConfiguration& measured, double dt,
                        Eigen::VectorXd* lower, Eigen::VectorXd* upper);

// The measured base pose as knot x_0.
PoseVector ChainInitialKnot(const RobotModel& robot, const ChainConfiguration& measured);

// Builds the stage-wise problem of one tick. Throws std::invalid_argument for NaN in the
// measured state, sizes that do not fit, or an invalid task.
StagewiseProblem BuildSpatialChainProblem(const RobotModel& robot,
                                          const ChainConfiguration& measured,
                                          const SpatialChainTask& task);

// The problem of BuildSpatialChainProblem kept across control ticks (issue #16). Update()
// writes the next tick's measured state and task into the models of the first build, in place
// and without allocating, when the task has the same structure (Fits): the same targets
// present, with the same components, and the same constraint models at the same knots. The
// sizes and models then stay, so a backend's workspace and a ProblemData made for problem()
// stay valid. The constraint models are the caller's, which updates them in place itself.
class SpatialChainProblem {
 public:
  // As BuildSpatialChainProblem (same throws); `robot` must outlive this object.
  SpatialChainProblem(const RobotModel& robot, const ChainConfiguration& measured,
                      const SpatialChainTask& task);
  bool Fits(const SpatialChainTask& task) const;
  // problem() becomes BuildSpatialChainProblem(robot, measured, task), value for value. Throws
  // std::invalid_argument as that does, or when !Fits(task); the problem is then unspecified.
  void Update(const ChainConfiguration& measured, const SpatialChainTask& task);
  const StagewiseProblem& problem() const { return problem_; }

  struct Models;  // the models Update() writes into (spatial_chain.cc)

 private:
  SpatialChainProblem(const RobotModel& robot, const ChainConfiguration& measured,
                      const SpatialChainTask& task, std::shared_ptr<Models> models);

  const RobotModel& robot_;
  std::shared_ptr<Models> models_;
  StagewiseProblem problem_;
  Eigen::VectorXd lo_, hi_;  // Update's scratch
};

}  // namespace spatialchain
