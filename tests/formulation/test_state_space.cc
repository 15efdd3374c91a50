#include <random>

#include <gtest/gtest.h>

#include "numdiff.h"
#include "spatialchain/ocp/so3.h"
#include "spatialchain/ocp/state_space.h"

namespace spatialchain {
namespace {

using testing::Matches;
using testing::RandomPose;
using testing::Tolerance;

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
    const EuclideanSpace r3(3);
    const NumDiffOptions o = Tolerance(1e-6);
    const FiniteDifferences fd = NumDiff(
        r3, nullptr, phi, 3,
        [&](const Eigen::VectorXd& p, Eigen::VectorXd* v) {
          *v = so3::LogQuat(so3::ExpQuat(phi).conjugate() * so3::ExpQuat(p));
        },
        o.step);
    EXPECT_TRUE(Matches(CompareJacobian(so3::RightJacobian(phi), fd, o, "Jr")));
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
    const NumDiffOptions o = Tolerance(1e-6);
    const EuclideanSpace r6(6);
    EXPECT_TRUE(Matches(CompareJacobian(
        Jx,
        NumDiff(space, &space, x, 7,
                [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) { space.Integrate(xx, dx, *v); },
                o.step),
        o, "Jx")));
    // d/d(dx) through a Euclidean perturbation of dx, measured in the tangent at x ⊕ dx.
    EXPECT_TRUE(Matches(CompareJacobian(
        Jdx,
        NumDiff(r6, &space, dx, 7,
                [&](const Eigen::VectorXd& d, Eigen::VectorXd* v) { space.Integrate(x, d, *v); },
                o.step),
        o, "Jdx")));
    space.JacobiansDifference(x, x1, J0, J1);
    // Skip the Log's cut at π where the difference jumps.
    Eigen::VectorXd d(6);
    space.Difference(x, x1, d);
    if (d.tail<3>().norm() > 3.0) continue;
    EXPECT_TRUE(Matches(CompareJacobian(
        J0,
        NumDiff(space, nullptr, x, 6,
                [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) { space.Difference(xx, x1, *v); },
                o.step),
        o, "J0")))
        << "point " << i;
    EXPECT_TRUE(Matches(CompareJacobian(
        J1,
        NumDiff(space, nullptr, x1, 6,
                [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) { space.Difference(x, xx, *v); },
                o.step),
        o, "J1")))
        << "point " << i;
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
