// The derivative checker itself (ocp/numdiff_check.h): exact derivatives pass, wrong ones fail
// and are located, kinks at and near the point are told apart from errors.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "numdiff.h"
#include "spatialchain/formulation/spatial_chain.h"
#include "spatialchain/ocp/numdiff_check.h"

namespace spatialchain {
namespace {

// f(x) = [sin x0 · x1, |x0 − c| + x1²] on R², with the envelope derivative at the kink.
struct KinkedFunction {
  double c = 0.0;
  void operator()(const Eigen::VectorXd& x, Eigen::VectorXd* v) const {
    (*v)[0] = std::sin(x[0]) * x[1];
    (*v)[1] = std::abs(x[0] - c) + x[1] * x[1];
  }
  Eigen::MatrixXd Jacobian(const Eigen::VectorXd& x) const {
    Eigen::MatrixXd J(2, 2);
    J << std::cos(x[0]) * x[1], std::sin(x[0]), x[0] >= c ? 1.0 : -1.0, 2 * x[1];
    return J;
  }
};

JacobianCheck Check(const KinkedFunction& f, const Eigen::VectorXd& x, const Eigen::MatrixXd& J) {
  const EuclideanSpace space(2);
  const NumDiffOptions o;
  return CompareJacobian(J, NumDiff(space, nullptr, x, 2, f, o.step), o, "J");
}

TEST(NumDiffCheck, SmoothExactDerivativesPassWithoutKinks) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 50; ++i) {
    KinkedFunction f{10.0};  // kink far away
    const Eigen::VectorXd x = Eigen::Vector2d(u(rng), u(rng));
    const JacobianCheck c = Check(f, x, f.Jacobian(x));
    EXPECT_TRUE(c.pass) << c.worst << " " << c.max_rel_error;
    EXPECT_EQ(c.kinks, 0);
    EXPECT_EQ(c.entries, 4);
    EXPECT_LT(c.max_rel_error, 1e-8);
  }
}

TEST(NumDiffCheck, WrongEntryFailsAndIsNamed) {
  KinkedFunction f{10.0};
  const Eigen::VectorXd x = Eigen::Vector2d(0.3, -0.7);
  Eigen::MatrixXd J = f.Jacobian(x);
  J(1, 1) = -J(1, 1);  // sign flip
  const JacobianCheck c = Check(f, x, J);
  EXPECT_FALSE(c.pass);
  EXPECT_EQ(c.worst, "J(1,1)");
  EXPECT_NEAR(c.max_rel_error, 2.8 / 1.4, 1e-6);  // |2·1.4| / max(1, ‖row‖∞ = 1.4)
  EXPECT_EQ(c.kinks, 0);
}

TEST(NumDiffCheck, KinkAtThePointIsAKinkNotAFailure) {
  for (double side : {1.0, -1.0}) {
    KinkedFunction f{0.4};
    const Eigen::VectorXd x = Eigen::Vector2d(0.4, 0.2);  // exactly at the tie
    Eigen::MatrixXd J = f.Jacobian(x);
    J(1, 0) = side;  // either one-sided slope is a valid envelope derivative
    const JacobianCheck c = Check(f, x, J);
    EXPECT_TRUE(c.pass) << c.worst << " " << c.max_rel_error;
    EXPECT_EQ(c.kinks, 1);
    // A value that is neither one-sided slope is an error, kink or not.
    J(1, 0) = 0.3;
    EXPECT_FALSE(Check(f, x, J).pass);
  }
}

TEST(NumDiffCheck, KinkInsideTheStencilIsAKink) {
  const NumDiffOptions o;
  for (double s : {0.1, 0.33, 0.45, 0.7, 0.95}) {
    KinkedFunction f{0.4 + s * o.step};  // the tie lies between x and x + h
    const Eigen::VectorXd x = Eigen::Vector2d(0.4, 0.2);
    const JacobianCheck c = Check(f, x, f.Jacobian(x));
    EXPECT_TRUE(c.pass) << "s = " << s << " " << c.worst << " " << c.max_rel_error;
    EXPECT_LE(c.kinks, 1);
  }
}

TEST(NumDiffCheck, RoundingIsNeverTakenForAKink) {
  // Below the finite differences' accuracy exact derivatives fail: nothing hides as a kink.
  KinkedFunction f{10.0};
  const Eigen::VectorXd x = Eigen::Vector2d(0.3, -0.7);
  const EuclideanSpace space(2);
  NumDiffOptions o;
  o.tolerance = 1e-15;
  const JacobianCheck c =
      CompareJacobian(f.Jacobian(x), NumDiff(space, nullptr, x, 2, f, o.step), o);
  EXPECT_FALSE(c.pass);
  EXPECT_EQ(c.kinks, 0);
}

TEST(NumDiffCheck, ManifoldValuedJacobiansUseTheTangentAtTheValue) {
  const PoseSpace space;
  std::mt19937 rng(2);
  for (int i = 0; i < 40; ++i) {
    const Eigen::VectorXd x = testing::RandomPose(rng, i), dx = testing::RandomPose(rng, i).head(6);
    Eigen::MatrixXd Jx(6, 6), Jdx(6, 6);
    space.JacobiansIntegrate(x, dx, Jx, Jdx);
    const NumDiffOptions o;
    const FiniteDifferences fd = NumDiff(
        space, &space, x, 7,
        [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) { space.Integrate(xx, dx, *v); },
        o.step);
    const JacobianCheck c = CompareJacobian(Jx, fd, o, "Jx");
    EXPECT_TRUE(c.pass) << c.worst;
    Eigen::MatrixXd wrong = Jx;
    wrong.bottomRightCorner<3, 3>().transposeInPlace();  // R instead of Rᵀ
    EXPECT_FALSE(CompareJacobian(wrong, fd, o, "Jx").pass) << i;
  }
}

// A propagation with one wrong sign in Fu.
class FlippedPropagation final : public DynamicsModel {
 public:
  explicit FlippedPropagation(std::shared_ptr<const DynamicsModel> inner)
      : DynamicsModel(inner->state_ptr(), inner->next_state_ptr(), inner->nu()),
        inner_(std::move(inner)) {}
  std::unique_ptr<DynamicsData> CreateData() const override { return inner_->CreateData(); }
  void Calc(DynamicsData* d, const ConstVectorRef& x, const ConstVectorRef& u) const override {
    inner_->Calc(d, x, u);
  }
  void CalcDiff(DynamicsData* d, const ConstVectorRef& x, const ConstVectorRef& u) const override {
    inner_->CalcDiff(d, x, u);
    d->Fu(5, 0) = -d->Fu(5, 0);
  }

 private:
  std::shared_ptr<const DynamicsModel> inner_;
};

TEST(NumDiffCheck, ModelChecksNameTheWrongJacobian) {
  std::mt19937 rng(3);
  auto joint = std::make_shared<const JointPropagation>(ToIsometry(testing::RandomPose(rng, 1)),
                                                        Eigen::Vector3d(0.2, 0.3, 0.9), false, 0.1);
  const Eigen::VectorXd x = testing::RandomPose(rng, 2);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 0.7);
  const NumDiffOptions o;
  EXPECT_TRUE(CheckDynamics(*joint, x, u, o).pass);
  const JacobianCheck c = CheckDynamics(FlippedPropagation(joint), x, u, o);
  EXPECT_FALSE(c.pass);
  EXPECT_EQ(c.worst, "Fu(5,0)");
  EXPECT_EQ(c.entries, 6 * 6 + 6);
}

TEST(NumDiffCheck, RejectsBadOptionsAndSizes) {
  NumDiffOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.step = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("step"), std::string::npos);
  const EuclideanSpace space(2);
  KinkedFunction f;
  EXPECT_THROW(NumDiff(space, nullptr, Eigen::VectorXd::Zero(3), 2, f, 1e-6),
               std::invalid_argument);
  const FiniteDifferences fd = NumDiff(space, nullptr, Eigen::VectorXd::Zero(2), 2, f, 1e-6);
  EXPECT_THROW(CompareJacobian(Eigen::MatrixXd::Zero(3, 2), fd, NumDiffOptions{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
