#include "spatialchain/sos/putinar.h"

#include <random>

#include <gtest/gtest.h>

#include "spatialchain/ocp/numdiff_check.h"
#include "test_util.h"

namespace spatialchain {
namespace {

std::vector<Polynomial> Inequalities(const Shape& s) {
  std::vector<Polynomial> f;
  for (const auto& t : s.polynomial_inequalities()) f.push_back(Polynomial::FromTerms(t));
  return f;
}

PutinarProgram ProgramFor(const Shape& s, int degree, const std::string& backend) {
  SosOptions o;
  o.degree = degree;
  o.backend = backend;
  return PutinarProgram(Inequalities(s), s.BoundingBox(), o);
}

TEST(PutinarProgram, DegreesAndBlocks) {
  // Box: D raised to 1, every multiplier a scalar -> a single LP block.
  const PutinarProgram box = ProgramFor(Shape::Box({0.1, 0.2, 0.3}), 0, "csdp");
  EXPECT_EQ(box.degree(), 1);
  EXPECT_EQ(box.multiplier_degrees(), (std::vector<int>{0, 0, 0, 0, 0, 0, 0}));
  ASSERT_EQ(box.sdp_template().blocks.size(), 1u);
  EXPECT_EQ(box.sdp_template().blocks[0].kind, SdpBlock::Kind::kNonnegative);
  EXPECT_EQ(box.sdp_template().blocks[0].size, 7);
  EXPECT_EQ(box.sdp_template().num_constraints(), 3);  // x, y, z
  // Ellipsoid: D = 2, σ_0 quadratic (10x10 Gram), σ_1 scalar.
  const PutinarProgram ell = ProgramFor(Shape::Ellipsoid({0.1, 0.2, 0.3}), 0, "csdp");
  EXPECT_EQ(ell.degree(), 2);
  EXPECT_EQ(ell.multiplier_degrees(), (std::vector<int>{2, 0}));
  EXPECT_EQ(ell.sdp_template().num_constraints(), 9);
  // Quartic at degree 4: σ_0 of degree 4; the non-convex set's plane gets a quadratic σ.
  const PutinarProgram q = ProgramFor(test::NonConvexQuartic(), 4, "csdp");
  EXPECT_EQ(q.multiplier_degrees(), (std::vector<int>{4, 0, 2}));
  EXPECT_EQ(q.sdp_template().num_constraints(), 34);
}

struct ExactCase {
  Shape shape;
  int degree;
};

std::vector<ExactCase> ExactCases() {
  Eigen::Matrix3Xd v(3, 7);
  v << 0.1, -0.1, 0.0, 0.02, 0.03, -0.05, 0.0,  //
      0.0, 0.02, 0.12, -0.1, 0.01, 0.04, 0.0,   //
      0.01, 0.0, 0.02, 0.03, 0.15, -0.08, 0.01;
  return {
      {Shape::Box({0.1, 0.05, 0.2}), 0},       {Shape::Polytope(v), 0},
      {Shape::Ellipsoid({0.1, 0.2, 0.05}), 2}, {Shape::Sphere(0.08), 2},
      {Shape::Cylinder(0.04, 0.3), 2},         {Shape::Superellipsoid({0.1, 0.15, 0.08}, 4), 4}};
}

class PutinarBackends : public ::testing::TestWithParam<std::string> {};

TEST_P(PutinarBackends, SupportBoundIsExactForConvexKinds) {
  std::mt19937 rng(41);
  for (const auto& c : ExactCases()) {
    SCOPED_TRACE(c.shape.Spec());
    const PutinarProgram prog = ProgramFor(c.shape, c.degree, GetParam());
    for (int t = 0; t < 4; ++t) {
      const Eigen::Vector3d w = test::RandomUnit(rng) * 1.3;
      const double b0 = std::uniform_real_distribution<double>(-1, 1)(rng);
      const PutinarProgram::Bound b = prog.UpperBound(Polynomial::Linear(w, b0));
      ASSERT_EQ(b.status, SdpStatus::kOptimal) << b.message;
      Eigen::Vector3d x;
      const double h = c.shape.Support(w, &x) + b0;
      EXPECT_NEAR(b.value, h, 1e-6);
      // The moments give the maximiser (unique for these random directions).
      EXPECT_LT((b.argmax - x).norm(), 1e-4) << b.argmax.transpose() << " vs " << x.transpose();
    }
  }
}

TEST_P(PutinarBackends, NonConvexBoundIsSafeTightAndDifferentiable) {
  const Shape s = test::NonConvexQuartic();
  std::mt19937 rng(42);
  const auto pts = test::BoundaryPoints(s, 100000, rng);
  const PutinarProgram prog = ProgramFor(s, 4, GetParam());
  for (int t = 0; t < 3; ++t) {
    const Eigen::Vector3d w = test::RandomUnit(rng);
    const PutinarProgram::Bound b = prog.UpperBound(Polynomial::Linear(w));
    ASSERT_TRUE(SdpSucceeded(b.status)) << b.message;
    double best = -1e9;
    for (const auto& p : pts) best = std::max(best, w.dot(p));
    EXPECT_GE(b.value, best - 1e-7);
    EXPECT_LE(b.value, best + 1e-2);
    // Envelope theorem: ∂t/∂w = the linear moments. Relative to the largest entry (no floor);
    // 9.9e-4 of ‖fd‖∞ stays within 1e-3 of ‖argmax‖ as the check passing makes them agree.
    NumDiffOptions o;
    o.step = 1e-4;
    o.tolerance = 9.9e-4;
    o.scale_floor = 0.0;
    const FiniteDifferences fd = NumDiff(
        EuclideanSpace(3), nullptr, w, 1,
        [&](const Eigen::VectorXd& v, Eigen::VectorXd* t) {
          (*t)[0] = prog.UpperBound(Polynomial::Linear(Eigen::Vector3d(v))).value;
        },
        o.step);
    const JacobianCheck c = CompareJacobian(b.argmax.transpose(), fd, o, "dt/dw");
    EXPECT_TRUE(c.pass) << c.worst << " " << c.max_rel_error;
    EXPECT_EQ(c.kinks, 0);
  }
}

TEST_P(PutinarBackends, UnboundedSetFailsWithAStatus) {
  // W = {x ≥ 0, y² ≤ 1, z² ≤ 1}: max x is +∞, no certificate exists.
  SosOptions o;
  o.backend = GetParam();
  o.degree = 2;
  std::vector<Polynomial> f = {Polynomial::Variable(0),
                               Polynomial::Constant(1) - Polynomial::Variable(1).Pow(2),
                               Polynomial::Constant(1) - Polynomial::Variable(2).Pow(2)};
  const PutinarProgram prog(
      f, Eigen::AlignedBox3d(Eigen::Vector3d(0, -1, -1), Eigen::Vector3d(1, 1, 1)), o);
  const PutinarProgram::Bound b = prog.UpperBound(Polynomial::Linear({1, 0, 0}));
  EXPECT_FALSE(SdpSucceeded(b.status)) << SdpStatusName(b.status) << " value " << b.value;
}

INSTANTIATE_TEST_SUITE_P(Sos, PutinarBackends, ::testing::Values("csdp", "dsdp"));

TEST(PutinarProgram, MonomialTheModuleCannotProduceIsInfeasible) {
  // Only x is constrained and D = 1: z cannot appear in σ_0 + Σ λ_i f_i.
  SosOptions o;
  const PutinarProgram prog({Polynomial::Constant(1) - Polynomial::Variable(0),
                             Polynomial::Constant(1) + Polynomial::Variable(0)},
                            Eigen::AlignedBox3d(-Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones()),
                            o);
  const auto b = prog.UpperBound(Polynomial::Linear({0, 0, 1}));
  EXPECT_EQ(b.status, SdpStatus::kPrimalInfeasible);
  EXPECT_NE(b.message.find("cannot produce"), std::string::npos) << b.message;
  const auto ok = prog.UpperBound(Polynomial::Linear({2, 0, 0}, 0.5));
  ASSERT_TRUE(SdpSucceeded(ok.status)) << ok.message;
  EXPECT_NEAR(ok.value, 2.5, 1e-6);
}

TEST(PutinarProgram, RejectsBadInput) {
  const Eigen::AlignedBox3d box(-Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones());
  SosOptions o;
  EXPECT_THROW(PutinarProgram({}, box, o), std::invalid_argument);
  EXPECT_THROW(PutinarProgram({Polynomial()}, box, o), std::invalid_argument);
  EXPECT_THROW(
      PutinarProgram({Polynomial::Constant(1) - Polynomial::Variable(0)},
                     Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 1)), o),
      std::invalid_argument);
  SosOptions bad = o;
  bad.backend = "mosek";
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("mosek"), std::string::npos);
  EXPECT_THROW(PutinarProgram({Polynomial::Variable(0)}, box, bad), std::invalid_argument);
  bad = o;
  bad.degree = -1;
  EXPECT_FALSE(bad.IsValid(&why));
  const PutinarProgram prog({Polynomial::Constant(1) - Polynomial::Variable(0).Pow(2)}, box, o);
  EXPECT_THROW(prog.UpperBound(Polynomial::Variable(1).Pow(3)), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
