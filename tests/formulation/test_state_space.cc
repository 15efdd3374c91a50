#include <random>

#include <gtest/gtest.h>

#include "numdiff.h"
#include "spatialchain/ocp/so3.h"
#include "spatialchain/ocp/state_space.h"

namespace spatialchain {
namespace {

using testing::NumDiffState;
using testing::RandomPose;
using testing::RelativeError;

constexpr int kPoints = 120;

TEST(So3, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < kPoints; ++i) {
    Eigen::Vector3d phi(u(rng), u(rng), u(rng));
    phi *= (i % 3 == 0 ? 1e-8 : 3.0) / std::max(1e-12, phi.norm()) * std::abs(u(rng));
    EXPECT_LT((so3::LogQuat(so3::ExpQuat(phi)) - phi).norm(), 1e-10) << phi.transpose();
  }
}

TEST(So3, RightJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::Vector3d phi(u(rng), u(rng), u(rng));
    // Exp(φ + δ) = Exp(φ) Exp(Jr δ)  ⇒  Jr = d Log(Exp(φ)⁻¹ Exp(φ + δ)) / dδ.
    Eigen::Matrix3d fd;
    const double h = 1e-6;
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[c] = h;
      const auto qp = so3::ExpQuat(phi).conjugate() * so3::ExpQuat(phi + d);
      const auto qm = so3::ExpQuat(phi).conjugate() * so3::ExpQuat(phi - d);
      fd.col(c) = (so3::LogQuat(qp) - so3::LogQuat(qm)) / (2 * h);
    }
    EXPECT_LT(RelativeError(so3::RightJacobian(phi), fd), 1e-6);
    EXPECT_LT((so3::RightJacobian(phi) * so3::RightJacobianInverse(phi) -
               Eigen::Matrix3d::Identity()).norm(), 1e-10);
  }
}

TEST(PoseSpace, IntegrateDifferenceRoundTrip) {
  PoseSpace space;
  std::mt19937 rng(3);
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::VectorXd x0 = RandomPose(rng, i), x1 = RandomPose(rng, i + 1);
    Eigen::VectorXd d(6), back(7);
    space.Difference(x0, x1, d);
    space.Integrate(x0, d, back);
    Eigen::VectorXd zero(6);
    space.Difference(x1, back, zero);
    EXPECT_LT(zero.norm(), 1e-9) << "point " << i;
  }
}

TEST(PoseSpace, JacobiansMatchFiniteDifferences) {
  PoseSpace space;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::VectorXd x = RandomPose(rng, i);
    const Eigen::VectorXd x1 = RandomPose(rng, i + 2);
    Eigen::VectorXd dx(6);
    dx << u(rng), u(rng), u(rng), u(rng), u(rng), u(rng);
    Eigen::MatrixXd Jx(6, 6), Jdx(6, 6), J0(6, 6), J1(6, 6);
    space.JacobiansIntegrate(x, dx, Jx, Jdx);
    auto integrate = [&](const Eigen::VectorXd& xx) {
      Eigen::VectorXd out(7);
      space.Integrate(xx, dx, out);
      return out;
    };
    EXPECT_LT(RelativeError(Jx, testing::NumDiffStateToState(space, space, x, integrate)), 1e-6);
    // d/d(dx) through a Euclidean perturbation of dx.
    Eigen::MatrixXd fd(6, 6);
    Eigen::VectorXd base(7);
    space.Integrate(x, dx, base);
    for (int c = 0; c < 6; ++c) {
      Eigen::VectorXd p = dx, m = dx, op(7), om(7), dp(6), dm(6);
      p[c] += 1e-6;
      m[c] -= 1e-6;
      space.Integrate(x, p, op);
      space.Integrate(x, m, om);
      space.Difference(base, op, dp);
      space.Difference(base, om, dm);
      fd.col(c) = (dp - dm) / 2e-6;
    }
    EXPECT_LT(RelativeError(Jdx, fd), 1e-6);
    space.JacobiansDifference(x, x1, J0, J1);
    auto diff0 = [&](const Eigen::VectorXd& xx) {
      Eigen::VectorXd out(6);
      space.Difference(xx, x1, out);
      return out;
    };
    auto diff1 = [&](const Eigen::VectorXd& xx) {
      Eigen::VectorXd out(6);
      space.Difference(x, xx, out);
      return out;
    };
    // Skip the Log's cut at π where the difference jumps.
    Eigen::VectorXd d(6);
    space.Difference(x, x1, d);
    if (d.tail<3>().norm() > 3.0) continue;
    EXPECT_LT(RelativeError(J0, NumDiffState(space, x, diff0)), 1e-6) << "point " << i;
    EXPECT_LT(RelativeError(J1, NumDiffState(space, x1, diff1)), 1e-6) << "point " << i;
  }
}

TEST(PoseSpace, RejectsNonUnitQuaternionAndNaN) {
  PoseSpace space;
  Eigen::VectorXd x = space.Neutral();
  std::string why;
  EXPECT_TRUE(space.IsValidPoint(x, &why));
  x[6] = 2.0;
  EXPECT_FALSE(space.IsValidPoint(x, &why));
  EXPECT_NE(why.find("norm"), std::string::npos);
  x = space.Neutral();
  x[1] = std::nan("");
  EXPECT_FALSE(space.IsValidPoint(x, &why));
  EXPECT_NE(why.find("coordinate 1"), std::string::npos);
}

TEST(EuclideanSpace, JacobiansAreIdentity) {
  EuclideanSpace space(3);
  Eigen::VectorXd x(3), y(3), out(3);
  x << 1, 2, 3;
  y << -1, 0, 4;
  space.Difference(x, y, out);
  EXPECT_TRUE(out.isApprox(y - x));
  Eigen::MatrixXd J0(3, 3), J1(3, 3);
  space.JacobiansDifference(x, y, J0, J1);
  EXPECT_TRUE(J0.isApprox(-Eigen::MatrixXd::Identity(3, 3)));
  EXPECT_TRUE(J1.isApprox(Eigen::MatrixXd::Identity(3, 3)));
}

}  // namespace
}  // namespace spatialchain
