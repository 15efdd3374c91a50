// Model/Data pairs of the stage-wise problem: propagation, residuals, inequality constraints.
//
// Models are immutable and shareable; each owns the shape of its Data and allocates it once in
// CreateData(). Calc() evaluates values, CalcDiff() the Jacobians at the point of the last Calc()
// on the same Data. Neither allocates.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "spatialchain/ocp/state_space.h"

namespace spatialchain {

// ---------------------------------------------------------------------------------------------
// Propagation x_{k+1} = f(x_k, u_k).
struct DynamicsData {
  DynamicsData(int nx_next, int ndx, int ndx_next, int nu);
  virtual ~DynamicsData() = default;
  Eigen::VectorXd xnext;  // nx_next
  Eigen::MatrixXd Fx;     // ndx_next x ndx
  Eigen::MatrixXd Fu;     // ndx_next x nu
};

class DynamicsModel {
 public:
  DynamicsModel(std::shared_ptr<const StateSpace> state, std::shared_ptr<const StateSpace> next,
                int nu);
  virtual ~DynamicsModel() = default;

  const StateSpace& state() const { return *state_; }
  const StateSpace& next_state() const { return *next_; }
  const std::shared_ptr<const StateSpace>& state_ptr() const { return state_; }
  const std::shared_ptr<const StateSpace>& next_state_ptr() const { return next_; }
  int nu() const { return nu_; }

  virtual std::unique_ptr<DynamicsData> CreateData() const;
  virtual void Calc(DynamicsData* data, const ConstVectorRef& x, const ConstVectorRef& u) const = 0;
  virtual void CalcDiff(DynamicsData* data, const ConstVectorRef& x,
                        const ConstVectorRef& u) const = 0;

 private:
  std::shared_ptr<const StateSpace> state_, next_;
  int nu_;
};

// ---------------------------------------------------------------------------------------------
// Residual r(x, u); costs are Σ_i w_i r_i² with diagonal weights w ≥ 0.
struct ResidualData {
  ResidualData(int nr, int ndx, int nu);
  virtual ~ResidualData() = default;
  Eigen::VectorXd r;   // nr
  Eigen::MatrixXd Rx;  // nr x ndx
  Eigen::MatrixXd Ru;  // nr x nu
};

class ResidualModel {
 public:
  ResidualModel(std::shared_ptr<const StateSpace> state, int nr, int nu);
  virtual ~ResidualModel() = default;

  const StateSpace& state() const { return *state_; }
  int nr() const { return nr_; }
  int nu() const { return nu_; }
  virtual std::string name() const = 0;

  virtual std::unique_ptr<ResidualData> CreateData() const;
  virtual void Calc(ResidualData* data, const ConstVectorRef& x, const ConstVectorRef& u) const = 0;
  virtual void CalcDiff(ResidualData* data, const ConstVectorRef& x,
                        const ConstVectorRef& u) const = 0;

 private:
  std::shared_ptr<const StateSpace> state_;
  int nr_, nu_;
};

// ---------------------------------------------------------------------------------------------
// Inequality constraints c(x, u) ≤ 0.
struct ConstraintData {
  ConstraintData(int nc, int ndx, int nu);
  virtual ~ConstraintData() = default;
  Eigen::VectorXd c;   // nc
  Eigen::MatrixXd Cx;  // nc x ndx
  Eigen::MatrixXd Cu;  // nc x nu
};

class ConstraintModel {
 public:
  ConstraintModel(std::shared_ptr<const StateSpace> state, int nc, int nu);
  virtual ~ConstraintModel() = default;

  const StateSpace& state() const { return *state_; }
  int nc() const { return nc_; }
  int nu() const { return nu_; }
  virtual std::string name() const = 0;

  virtual std::unique_ptr<ConstraintData> CreateData() const;
  virtual void Calc(ConstraintData* data, const ConstVectorRef& x,
                    const ConstVectorRef& u) const = 0;
  virtual void CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                        const ConstVectorRef& u) const = 0;

 private:
  std::shared_ptr<const StateSpace> state_;
  int nc_, nu_;
};

// ---------------------------------------------------------------------------------------------
// Scalar stage cost ℓ(x, u) that is not a weighted sum of squares (barriers, for instance).
// CalcDiff gives the gradient and a positive semi-definite Hessian approximation (the analogue
// of the Gauss-Newton Hessian of the residual costs).
struct ScalarCostData {
  ScalarCostData(int ndx, int nu);
  virtual ~ScalarCostData() = default;
  double value = 0.0;
  Eigen::VectorXd Lx, Lu;         // ndx, nu
  Eigen::MatrixXd Lxx, Luu, Lux;  // ndx x ndx, nu x nu, nu x ndx
};

class ScalarCostModel {
 public:
  ScalarCostModel(std::shared_ptr<const StateSpace> state, int nu);
  virtual ~ScalarCostModel() = default;

  const StateSpace& state() const { return *state_; }
  int nu() const { return nu_; }
  virtual std::string name() const = 0;
  // A bound with ℓ(x, u) ≥ LowerBound() everywhere, −∞ when there is none. With a finite bound
  // a least-squares backend can write ℓ as the residual sqrt(2 (ℓ − bound)).
  virtual double LowerBound() const;

  virtual std::unique_ptr<ScalarCostData> CreateData() const;
  // value only.
  virtual void Calc(ScalarCostData* data, const ConstVectorRef& x,
                    const ConstVectorRef& u) const = 0;
  // value, gradient and Hessian approximation.
  virtual void CalcDiff(ScalarCostData* data, const ConstVectorRef& x,
                        const ConstVectorRef& u) const = 0;

 private:
  std::shared_ptr<const StateSpace> state_;
  int nu_;
};

// ---------------------------------------------------------------------------------------------
// Generic residuals that any problem can use.

// r = u - u_ref.
class ControlResidual final : public ResidualModel {
 public:
  ControlResidual(std::shared_ptr<const StateSpace> state, Eigen::VectorXd u_ref);
  std::string name() const override { return "control"; }
  void Calc(ResidualData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ResidualData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;
  const Eigen::VectorXd& reference() const { return u_ref_; }
  // In place (the size stays nr()); throws std::invalid_argument otherwise.
  void set_reference(const ConstVectorRef& u_ref);

 private:
  Eigen::VectorXd u_ref_;
};

// r = x ⊖ x_ref (tangent-space state error), for vector-space and manifold problems alike.
class StateResidual final : public ResidualModel {
 public:
  StateResidual(std::shared_ptr<const StateSpace> state, Eigen::VectorXd x_ref, int nu);
  std::string name() const override { return "state"; }
  std::unique_ptr<ResidualData> CreateData() const override;
  void Calc(ResidualData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ResidualData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  Eigen::VectorXd x_ref_;
};

}  // namespace spatialchain
