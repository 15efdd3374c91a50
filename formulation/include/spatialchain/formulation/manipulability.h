// Yoshikawa's manipulability of the arm, m(q) = √det(J Jᵀ) = Π σ_k(J), with J the 6 × n
// geometric Jacobian of the tool frame over the arm joints only (the base is left out, as in
// NEO), and its gradient with respect to the joint positions — NEO's linear cost term.
//
// m does not depend on the frame J is written in (rotations and moving the reference point are
// unimodular), so the world frame at the tool point is used. The gradient is
// ∂m/∂q_i = Σ_k (Π_{l≠k} σ_l) u_kᵀ (∂J/∂q_i) v_k (= m tr((JJᵀ)⁻¹ J ∂Jᵀ/∂q_i) away from
// singularities, finite at them), with ∂J/∂q_i in closed form from the joint axes.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

// Returns m(q) and, when `gradient` is given, ∂m/∂q (num_joints entries). Validates `config`.
double Manipulability(const RobotModel& robot, const ChainConfiguration& config,
                      Eigen::VectorXd* gradient = nullptr);

// The arm's geometric Jacobian at the tool point, world frame ([v; ω], 6 × num_joints), and
// its derivatives ∂J/∂q_i (`hessian`, one 6 × num_joints block per joint, optional).
void ArmJacobian(const RobotModel& robot, const ChainConfiguration& config, Eigen::MatrixXd* J,
                 std::vector<Eigen::MatrixXd>* hessian = nullptr);

}  // namespace spatialchain
