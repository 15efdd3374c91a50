#include "spatialchain/ocp/state_space.h"

#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "spatialchain/ocp/so3.h"

namespace spatialchain {

bool StateSpace::IsValidPoint(const ConstVectorRef& x, std::string* why) const {
  if (x.size() != nx()) {
    if (why) *why = "expected " + std::to_string(nx()) + " coordinates, got " +
                    std::to_string(x.size());
    return false;
  }
  for (int i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      if (why) *why = "coordinate " + std::to_string(i) + " is not finite";
      return false;
    }
  }
  return true;
}

// ------------------------------------------------------------------------------ Euclidean
EuclideanSpace::EuclideanSpace(int n) : n_(n) {}
std::string EuclideanSpace::name() const { return "R" + std::to_string(n_); }
void EuclideanSpace::Integrate(const ConstVectorRef& x, const ConstVectorRef& dx,
                               VectorRef out) const {
  out = x + dx;
}
void EuclideanSpace::Difference(const ConstVectorRef& x0, const ConstVectorRef& x1,
                                VectorRef out) const {
  out = x1 - x0;
}
void EuclideanSpace::JacobiansIntegrate(const ConstVectorRef&, const ConstVectorRef&, MatrixRef Jx,
                                        MatrixRef Jdx) const {
  Jx.setIdentity();
  Jdx.setIdentity();
}
void EuclideanSpace::JacobiansDifference(const ConstVectorRef&, const ConstVectorRef&,
                                         MatrixRef J0, MatrixRef J1) const {
  J0 = -Eigen::MatrixXd::Identity(n_, n_);
  J1.setIdentity();
}
Eigen::VectorXd EuclideanSpace::Neutral() const { return Eigen::VectorXd::Zero(n_); }

// ------------------------------------------------------------------------------ Pose
namespace {
Eigen::Quaterniond Quat(const ConstVectorRef& x) {
  return Eigen::Quaterniond(x[6], x[3], x[4], x[5]);
}
void SetQuat(const Eigen::Quaterniond& q, VectorRef out) {
  out[3] = q.x();
  out[4] = q.y();
  out[5] = q.z();
  out[6] = q.w();
}
}  // namespace

void PoseSpace::Integrate(const ConstVectorRef& x, const ConstVectorRef& dx, VectorRef out) const {
  out.head<3>() = x.head<3>() + dx.head<3>();
  Eigen::Quaterniond q = Quat(x) * so3::ExpQuat(dx.tail<3>());
  SetQuat(q.normalized(), out);
}

void PoseSpace::Difference(const ConstVectorRef& x0, const ConstVectorRef& x1,
                           VectorRef out) const {
  out.head<3>() = x1.head<3>() - x0.head<3>();
  out.tail<3>() = so3::LogQuat(Quat(x0).conjugate() * Quat(x1));
}

void PoseSpace::JacobiansIntegrate(const ConstVectorRef&, const ConstVectorRef& dx, MatrixRef Jx,
                                   MatrixRef Jdx) const {
  const Eigen::Vector3d phi = dx.tail<3>();
  Jx.setZero();
  Jdx.setZero();
  Jx.topLeftCorner<3, 3>().setIdentity();
  Jx.bottomRightCorner<3, 3>() = so3::ExpQuat(phi).toRotationMatrix().transpose();
  Jdx.topLeftCorner<3, 3>().setIdentity();
  Jdx.bottomRightCorner<3, 3>() = so3::RightJacobian(phi);
}

void PoseSpace::JacobiansDifference(const ConstVectorRef& x0, const ConstVectorRef& x1,
                                    MatrixRef J0, MatrixRef J1) const {
  const Eigen::Vector3d phi = so3::LogQuat(Quat(x0).conjugate() * Quat(x1));
  const Eigen::Matrix3d jr_inv = so3::RightJacobianInverse(phi);
  J0.setZero();
  J1.setZero();
  J0.topLeftCorner<3, 3>() = -Eigen::Matrix3d::Identity();
  J1.topLeftCorner<3, 3>().setIdentity();
  // d Log(q0⁻¹q1)/dδ0 = -Jr⁻¹(φ) Exp(φ)ᵀ = -Jl⁻¹(φ) = -Jr⁻¹(-φ).
  J0.bottomRightCorner<3, 3>() = -so3::RightJacobianInverse(-phi);
  J1.bottomRightCorner<3, 3>() = jr_inv;
}

Eigen::VectorXd PoseSpace::Neutral() const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7);
  x[6] = 1.0;
  return x;
}

bool PoseSpace::IsValidPoint(const ConstVectorRef& x, std::string* why) const {
  if (!StateSpace::IsValidPoint(x, why)) return false;
  const double n = x.tail<4>().norm();
  if (std::abs(n - 1.0) > 1e-6) {
    if (why) {
      std::ostringstream os;
      os << "quaternion [qx qy qz qw] has norm " << n << ", expected 1";
      *why = os.str();
    }
    return false;
  }
  return true;
}

std::shared_ptr<const PoseSpace> PoseSpaceInstance() {
  static const auto instance = std::make_shared<const PoseSpace>();
  return instance;
}

}  // namespace spatialchain
