// The generic stage-wise optimal-control problem every backend solves.
//
//   minimise   Σ_k [Σ_terms Σ_i w_i r_i(x_k, u_k)² + Σ_scalar ℓ(x_k, u_k)]
//              + Σ_terms Σ_i w_i r_i(x_N)² + Σ_scalar ℓ(x_N)
//   subject to x_{k+1} = f_k(x_k, u_k),  x_0 given,
//              c_k(x_k, u_k) ≤ 0,  c_N(x_N) ≤ 0,  u_lo_k ≤ u_k ≤ u_hi_k.
//
// Knots may live on different manifolds, stages may have different control sizes, and the
// horizon is whatever the stage list says: nothing here assumes the spatial chain.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/ocp/models.h"

namespace spatialchain {

struct CostTerm {
  std::string name;
  std::shared_ptr<const ResidualModel> residual;
  Eigen::VectorXd weights;  // diagonal, ≥ 0, size residual->nr()
};

struct StageModel {
  std::string name;
  std::shared_ptr<const DynamicsModel> dynamics;
  std::vector<CostTerm> costs;
  std::vector<std::shared_ptr<const ConstraintModel>> constraints;
  Eigen::VectorXd u_lower, u_upper;  // size nu; ±infinity for unbounded
  std::vector<std::shared_ptr<const ScalarCostModel>> scalar_costs;  // non-residual costs
};

struct TerminalModel {
  std::vector<CostTerm> costs;                                       // residuals with nu == 0
  std::vector<std::shared_ptr<const ConstraintModel>> constraints;   // nu == 0
  std::vector<std::shared_ptr<const ScalarCostModel>> scalar_costs;  // nu == 0
};

class StagewiseProblem {
 public:
  // Validates sizes and state spaces; throws std::invalid_argument naming what does not fit.
  StagewiseProblem(Eigen::VectorXd x0, std::vector<StageModel> stages, TerminalModel terminal);

  int num_stages() const { return static_cast<int>(stages_.size()); }
  const StageModel& stage(int k) const { return stages_[k]; }
  const std::vector<StageModel>& stages() const { return stages_; }
  const TerminalModel& terminal() const { return terminal_; }
  const Eigen::VectorXd& x0() const { return x0_; }

  // State space of knot k, k ∈ [0, N].
  const StateSpace& state_space(int k) const { return *spaces_[k]; }
  int nu(int k) const { return stages_[k].dynamics->nu(); }
  int control_offset(int k) const { return u_offset_[k]; }
  int nu_total() const { return u_offset_.back(); }
  // Constraint rows: stage k owns rows [constraint_offset(k), constraint_offset(k+1)); the
  // terminal constraints own [constraint_offset(N), nc_total()).
  int nc(int k) const { return c_offset_[k + 1] - c_offset_[k]; }
  int constraint_offset(int k) const { return c_offset_[k]; }
  int nc_total() const { return c_offset_.back(); }
  bool has_constraints() const { return nc_total() > 0; }
  // True when some stage or the terminal has a non-residual (scalar) cost.
  bool has_scalar_costs() const;
  // Scalar costs of stage k, or of the terminal for k == N.
  const std::vector<std::shared_ptr<const ScalarCostModel>>& scalar_costs(int k) const {
    return k < num_stages() ? stages_[k].scalar_costs : terminal_.scalar_costs;
  }

  // Stacked bounds over all controls.
  Eigen::VectorXd StackedLowerBounds() const;
  Eigen::VectorXd StackedUpperBounds() const;
  // Both into *lo, *hi (their storage reused when the sizes fit).
  void StackedBounds(Eigen::VectorXd* lo, Eigen::VectorXd* hi) const;

  // In-place updates that keep the structure (every size and model), for a problem kept across
  // control ticks (SpatialChainProblem): what a backend or a ProblemData made for it stays
  // valid. Checked as in the constructor (std::invalid_argument); none allocates.
  void set_x0(const ConstVectorRef& x0);
  void SetControlBounds(int k, const ConstVectorRef& lower, const ConstVectorRef& upper);
  // Weights of cost term `term` of stage k, or of the terminal for k == N.
  void SetCostWeights(int k, int term, const ConstVectorRef& weights);

  // Names of every constraint row, for reports ("stage 4/alpha[link_2]" ...).
  std::vector<std::string> ConstraintRowNames() const;

 private:
  Eigen::VectorXd x0_;
  std::vector<StageModel> stages_;
  TerminalModel terminal_;
  std::vector<std::shared_ptr<const StateSpace>> spaces_;
  std::vector<int> u_offset_;  // N+1 entries
  std::vector<int> c_offset_;  // N+2 entries
};

// Per-stage evaluation buffers.
struct StageData {
  std::unique_ptr<DynamicsData> dynamics;
  std::vector<std::unique_ptr<ResidualData>> residuals;
  std::vector<std::unique_ptr<ConstraintData>> constraints;
  std::vector<std::unique_ptr<ScalarCostData>> scalar_costs;
  double cost = 0.0;
  Eigen::VectorXd Lx, Lu;         // cost gradient (tangent space)
  Eigen::MatrixXd Lxx, Luu, Lux;  // Gauss-Newton Hessian blocks
  Eigen::VectorXd c;              // stacked constraint values of the stage
  Eigen::MatrixXd Cx, Cu;         // stacked constraint Jacobians
};

// All evaluation buffers of one problem. Made once by CreateProblemData(); every evaluation
// below reuses them and does not allocate.
struct ProblemData {
  std::vector<Eigen::VectorXd> xs;  // N+1 knots
  Eigen::VectorXd us;               // stacked controls of the last rollout
  std::vector<StageData> stages;    // N stages + 1 terminal (index N)
  double cost = 0.0;
  Eigen::VectorXd constraints;  // stacked constraint values (nc_total)

  // Condensed (single-shooting) derivatives with respect to the stacked controls.
  std::vector<Eigen::MatrixXd> sensitivity;  // dx_k/dU, ndx_k x nu_total
  Eigen::VectorXd gradient;                  // dJ/dU
  Eigen::MatrixXd hessian_gn;                // Gauss-Newton d²J/dU²
  Eigen::MatrixXd constraint_jacobian;       // dc/dU, nc_total x nu_total
};

ProblemData CreateProblemData(const StagewiseProblem& problem);

// Propagates x_0 with the stacked controls us into data->xs (values only).
void Rollout(const StagewiseProblem& problem, const ConstVectorRef& us, ProblemData* data);

// Given knots data->xs and controls us: costs and constraint values of every stage.
// Returns the total cost. Does not propagate.
double CalcCostsAndConstraints(const StagewiseProblem& problem, const ConstVectorRef& us,
                               ProblemData* data);

// After CalcCostsAndConstraints at the same point: propagation, cost and constraint Jacobians
// of every stage (Fx, Fu, Lx, Lu, Gauss-Newton Lxx/Luu/Lux, Cx, Cu).
void CalcStageDerivatives(const StagewiseProblem& problem, const ConstVectorRef& us,
                          ProblemData* data);

// After CalcStageDerivatives: the condensed gradient, Gauss-Newton Hessian and constraint
// Jacobian with respect to the stacked controls.
void CalcCondensedDerivatives(const StagewiseProblem& problem, ProblemData* data);

// Convenience: Rollout + costs/constraints (+ derivatives when asked). Returns the cost.
double Evaluate(const StagewiseProblem& problem, const ConstVectorRef& us, ProblemData* data,
                bool with_derivatives, bool condensed = false);

// Evaluates the scalar costs of stage k (terminal: k == N) at (x, u) into sd->scalar_costs and
// adds their values (and, with derivatives, gradients and, unless add_hessians is false,
// Hessians) to sd->cost, Lx, ...: for backends that evaluate stages themselves; the functions
// above already include them.
void AddScalarCosts(const StagewiseProblem& problem, int k, const ConstVectorRef& x,
                    const ConstVectorRef& u, bool derivatives, StageData* sd,
                    bool add_hessians = true);

// Cost of one stage (or the terminal, k == N) from residual values already computed.
double StageCost(const StagewiseProblem& problem, int k, const ProblemData& data);

// max(0, max_i c_i) over all constraints, from data->constraints.
double MaxConstraintViolation(const ProblemData& data);

}  // namespace spatialchain
