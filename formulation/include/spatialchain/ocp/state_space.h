// State manifolds of the stage-wise optimal-control problem.
//
// Every knot of a stage-wise problem lives on a manifold with nx() coordinates and an ndx()-dim
// tangent space. Solvers only ever touch states through Integrate / Difference, so the same
// backend solves problems on poses (the spatial chain) and on vector spaces (time-domain MPC).
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

namespace spatialchain {

using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
using VectorRef = Eigen::Ref<Eigen::VectorXd>;
using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;

class StateSpace {
 public:
  virtual ~StateSpace() = default;

  virtual int nx() const = 0;
  virtual int ndx() const = 0;
  virtual std::string name() const = 0;

  // out = x ⊕ dx.
  virtual void Integrate(const ConstVectorRef& x, const ConstVectorRef& dx, VectorRef out) const = 0;
  // out = x1 ⊖ x0, so that Integrate(x0, out) == x1.
  virtual void Difference(const ConstVectorRef& x0, const ConstVectorRef& x1,
                          VectorRef out) const = 0;
  // Jacobians of Integrate with respect to x (tangent perturbation of x) and to dx.
  virtual void JacobiansIntegrate(const ConstVectorRef& x, const ConstVectorRef& dx, MatrixRef Jx,
                                  MatrixRef Jdx) const = 0;
  // Jacobians of Difference(x0, x1) with respect to x0 and x1.
  virtual void JacobiansDifference(const ConstVectorRef& x0, const ConstVectorRef& x1,
                                   MatrixRef J0, MatrixRef J1) const = 0;
  virtual Eigen::VectorXd Neutral() const = 0;
  // True when x is a finite point of the manifold; otherwise explains why.
  virtual bool IsValidPoint(const ConstVectorRef& x, std::string* why) const;
};

class EuclideanSpace final : public StateSpace {
 public:
  explicit EuclideanSpace(int n);
  int nx() const override { return n_; }
  int ndx() const override { return n_; }
  std::string name() const override;
  void Integrate(const ConstVectorRef& x, const ConstVectorRef& dx, VectorRef out) const override;
  void Difference(const ConstVectorRef& x0, const ConstVectorRef& x1,
                  VectorRef out) const override;
  void JacobiansIntegrate(const ConstVectorRef& x, const ConstVectorRef& dx, MatrixRef Jx,
                          MatrixRef Jdx) const override;
  void JacobiansDifference(const ConstVectorRef& x0, const ConstVectorRef& x1, MatrixRef J0,
                           MatrixRef J1) const override;
  Eigen::VectorXd Neutral() const override;

 private:
  int n_;
};

// Rigid-body pose as R^3 x SO(3): coordinates [px py pz qx qy qz qw] (quaternion last, the
// order used everywhere in spatialchain), tangent [dp (world frame); dθ (body frame)].
// Integrate: p + dp, q ⊗ Exp(dθ).  Difference: [p1 - p0; Log(q0⁻¹ ⊗ q1)].
class PoseSpace final : public StateSpace {
 public:
  int nx() const override { return 7; }
  int ndx() const override { return 6; }
  std::string name() const override { return "pose(R3xSO3)"; }
  void Integrate(const ConstVectorRef& x, const ConstVectorRef& dx, VectorRef out) const override;
  void Difference(const ConstVectorRef& x0, const ConstVectorRef& x1,
                  VectorRef out) const override;
  void JacobiansIntegrate(const ConstVectorRef& x, const ConstVectorRef& dx, MatrixRef Jx,
                          MatrixRef Jdx) const override;
  void JacobiansDifference(const ConstVectorRef& x0, const ConstVectorRef& x1, MatrixRef J0,
                           MatrixRef J1) const override;
  Eigen::VectorXd Neutral() const override;
  bool IsValidPoint(const ConstVectorRef& x, std::string* why) const override;
};

// Shared instances (the spaces are stateless).
std::shared_ptr<const PoseSpace> PoseSpaceInstance();

}  // namespace spatialchain
