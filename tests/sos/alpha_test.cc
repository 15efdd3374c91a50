#include "spatialchain/sos/alpha.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "spatialchain/ocp/numdiff_check.h"
#include "test_util.h"

namespace spatialchain {
namespace {

Shape TestPolytope() {
  Eigen::Matrix3Xd v(3, 7);
  v << 0.12, -0.1, 0.01, 0.02, 0.03, -0.02, 0.05,  //
      0.01, 0.02, 0.09, -0.11, 0.01, 0.03, 0.06,   //
      0.02, -0.01, 0.0, 0.03, 0.15, -0.12, -0.04;
  return Shape::Polytope(v);
}

std::vector<Shape> ConvexShapes() {
  return {Shape::Box({0.1, 0.05, 0.2}),
          Shape::Sphere(0.07),
          Shape::Cylinder(0.04, 0.3),
          Shape::Capsule(0.05, 0.2),
          Shape::Ellipsoid({0.1, 0.2, 0.05}),
          Shape::Superellipsoid({0.1, 0.15, 0.08}, 4),
          TestPolytope()};
}

PlacedShape Place(const Shape& s, std::mt19937& rng, bool offset) {
  PlacedShape ps{"link", "test", s, Eigen::Isometry3d::Identity()};
  if (offset) {
    ps.origin.linear() = test::RandomQuat(rng).toRotationMatrix();
    ps.origin.translation() = 0.05 * test::RandomUnit(rng);
  }
  return ps;
}

Eigen::VectorXd RandomPoseNear(std::mt19937& rng, const Eigen::Vector3d& c, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  return test::PoseVector(c + Eigen::Vector3d(u(rng), u(rng), u(rng)), test::RandomQuat(rng));
}

// max over the points of α_j(x) = F_j (R x + p − c) / g_j (body points x).
double SampledAlpha(const ConvexRegion& region, const std::vector<Eigen::Vector3d>& body_pts,
                    const Eigen::VectorXd& pose) {
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  PoseToRotationTranslation(pose, &R, &p);
  double best = -1e9;
  for (const auto& x : body_pts) {
    const Eigen::Vector3d y = R * x + p - region.center;
    for (int j = 0; j < region.num_faces(); ++j) {
      best = std::max(best, region.A.row(j).dot(y) / region.g(j));
    }
  }
  return best;
}

std::vector<Eigen::Vector3d> BodyPoints(const PlacedShape& ps, int n, std::mt19937& rng) {
  auto pts = test::BoundaryPoints(ps.shape, n, rng);
  // Random rays almost never hit a corner: add the corners of boxes and polytopes.
  if (ps.shape.kind() == ShapeKind::kPolytope) {
    for (int k = 0; k < ps.shape.vertices().cols(); ++k) pts.push_back(ps.shape.vertices().col(k));
  } else if (ps.shape.kind() == ShapeKind::kBox) {
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d s((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
      pts.push_back(s.cwiseProduct(ps.shape.size()));
    }
  }
  for (auto& x : pts) x = ps.origin * x;
  return pts;
}

// α's gradient against the library checker (numdiff_check.h). The tests state `rel` on the
// 2-norm, relative to max(floor, ‖fd‖); entries are checked at rel/√6 relative to
// max(floor, ‖fd‖∞), which implies it. At a tie (kinks > 0) the gradient must be a one-sided
// slope.
JacobianCheck AlphaGradientCheck(const AlphaModel& m, const ConvexRegion& region,
                                 const Eigen::VectorXd& x, double eps, double rel, double floor) {
  const AlphaResult r0 = m.Evaluate(region, x);
  NumDiffOptions o;
  o.step = eps;
  o.tolerance = rel / std::sqrt(6.0);
  o.kink_tolerance = 100 * rel;
  o.scale_floor = floor;
  const PoseSpace space;
  const FiniteDifferences fd = NumDiff(
      space, nullptr, x, 1,
      [&](const Eigen::VectorXd& xi, Eigen::VectorXd* v) {
        (*v)[0] = m.Evaluate(region, xi).alpha;
      },
      eps);
  return CompareJacobian(r0.gradient.transpose(), fd, o, "dalpha");
}

TEST(ClosedFormAlpha, MatchesSampledPointsAndTouchesTheScaledRegion) {
  std::mt19937 rng(51);
  for (const Shape& s : ConvexShapes()) {
    SCOPED_TRACE(s.Spec());
    const PlacedShape ps = Place(s, rng, true);
    const auto pts = BodyPoints(ps, 20000, rng);
    const AlphaModel m({ps}, {});
    for (int t = 0; t < 5; ++t) {
      const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d(1, 2, 0.5), 6);
      const Eigen::VectorXd x = RandomPoseNear(rng, region.center, 0.2);
      const AlphaResult r = m.Evaluate(region, x);
      ASSERT_EQ(r.status, AlphaStatus::kOk);
      const double sampled = SampledAlpha(region, pts, x);
      EXPECT_GE(r.alpha, sampled - 1e-12);
      EXPECT_LE(r.alpha, sampled + 0.01 * std::abs(r.alpha));
      // x* is a point of the link on the boundary of the α-scaled region.
      Eigen::Matrix3d R;
      Eigen::Vector3d p;
      PoseToRotationTranslation(x, &R, &p);
      EXPECT_TRUE(s.Contains(ps.origin.inverse() * r.argmax_body, 1e-9));
      const Eigen::Vector3d y = R * r.argmax_body + p - region.center;
      EXPECT_NEAR(region.A.row(r.active_face).dot(y), r.alpha * region.g(r.active_face), 1e-12);
      EXPECT_LE(((region.A * y).array() - r.alpha * (region.b - region.A * region.center).array())
                    .maxCoeff(),
                1e-12);
    }
  }
}

TEST(ClosedFormAlpha, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(52);
  int checked = 0;
  for (const Shape& s : ConvexShapes()) {
    SCOPED_TRACE(s.Spec());
    for (bool offset : {false, true}) {
      const AlphaModel m({Place(s, rng, offset)}, {});
      for (int t = 0; t < 8; ++t) {
        const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d(-1, 0, 1), 5);
        const Eigen::VectorXd x = RandomPoseNear(rng, region.center, 0.2);
        const JacobianCheck c = AlphaGradientCheck(m, region, x, 1e-6, 1e-5, 1.0);
        EXPECT_TRUE(c.pass) << c.worst << " " << c.max_rel_error;
        if (c.kinks == 0) ++checked;
      }
    }
  }
  EXPECT_GT(checked, 90);  // ties are rare
}

TEST(ClosedFormAlpha, SeveralShapesTakeTheMaximum) {
  std::mt19937 rng(53);
  std::vector<PlacedShape> shapes;
  for (const Shape& s : ConvexShapes()) shapes.push_back(Place(s, rng, true));
  const AlphaModel all(shapes, {});
  for (int t = 0; t < 10; ++t) {
    const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 4);
    const Eigen::VectorXd x = RandomPoseNear(rng, region.center, 0.2);
    const AlphaResult r = all.Evaluate(region, x);
    double best = -1e9;
    int best_shape = -1;
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      const double a = AlphaModel({shapes[i]}, {}).Evaluate(region, x).alpha;
      if (a > best) {
        best = a;
        best_shape = static_cast<int>(i);
      }
    }
    EXPECT_DOUBLE_EQ(r.alpha, best);
    EXPECT_EQ(r.active_shape, best_shape);
    const JacobianCheck c = AlphaGradientCheck(all, region, x, 1e-6, 1e-5, 1.0);
    EXPECT_TRUE(c.pass) << c.worst << " " << c.max_rel_error;
    // The bounding boxes contain the shapes: their α is an upper bound.
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    PoseToRotationTranslation(x, &R, &p);
    EXPECT_GE(all.EvaluateBoundingBoxes(region, R, p).alpha, r.alpha - 1e-12);
  }
}

struct SosCase {
  Shape shape;
  int degree;
};

std::vector<SosCase> SosExactCases() {
  return {{Shape::Box({0.1, 0.05, 0.2}), 0},
          {TestPolytope(), 0},
          {Shape::Ellipsoid({0.1, 0.2, 0.05}), 2},
          {Shape::Superellipsoid({0.12, 0.1, 0.07}, 4), 4}};
}

class SosAlpha : public ::testing::TestWithParam<std::string> {};

TEST_P(SosAlpha, EqualsTheClosedFormOnRandomPosesAndRegions) {
  std::mt19937 rng(54);
  for (const auto& c : SosExactCases()) {
    SCOPED_TRACE(c.shape.Spec());
    const PlacedShape ps = Place(c.shape, rng, true);
    AlphaOptions o = ParseAlphaMethod("sos-" + GetParam());
    o.sos.degree = c.degree;
    const AlphaModel sos({ps}, o), closed({ps}, {});
    for (int t = 0; t < 3; ++t) {
      const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d(0.5, -0.5, 1), 3);
      const Eigen::VectorXd x = RandomPoseNear(rng, region.center, 0.2);
      const AlphaResult a = sos.Evaluate(region, x), b = closed.Evaluate(region, x);
      ASSERT_EQ(a.status, AlphaStatus::kOk) << a.message;
      EXPECT_NEAR(a.alpha, b.alpha, 1e-6);
      EXPECT_EQ(a.active_face, b.active_face);
      EXPECT_LT((a.gradient - b.gradient).norm(), 1e-3 * b.gradient.norm());
    }
  }
}

TEST_P(SosAlpha, NonConvexSetIsBoundedSafelyAndTightly) {
  std::mt19937 rng(55);
  const Shape s = test::NonConvexQuartic();
  // The set really is non-convex: two points inside, their midpoint outside.
  const Eigen::Vector3d a(0.2 * 1.001, 0.15 * 0.1, 0.0), b(0.2 * 1.001, -0.15 * 0.1, 0.0);
  ASSERT_TRUE(s.Contains(a) && s.Contains(b));
  ASSERT_FALSE(s.Contains(0.5 * (a + b)));

  const PlacedShape ps = Place(s, rng, true);
  const auto pts = BodyPoints(ps, 100000, rng);
  AlphaOptions o = ParseAlphaMethod("sos-" + GetParam());
  o.sos.degree = 4;
  const AlphaModel m({ps}, o);
  for (int t = 0; t < 2; ++t) {
    const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d(0, 0, 0.7), 2);
    const Eigen::VectorXd x = RandomPoseNear(rng, region.center, 0.15);
    const AlphaResult r = m.Evaluate(region, x);
    ASSERT_NE(r.status, AlphaStatus::kSdpFailed) << r.message;
    const double sampled = SampledAlpha(region, pts, x);
    EXPECT_GE(r.alpha, sampled - 1e-7);
    EXPECT_LE(r.alpha, sampled + 1e-2);
  }
}

TEST_P(SosAlpha, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(56);
  // DSDP is a few times slower on these SDPs: one pose per shape keeps the suite fast.
  const int poses = GetParam() == "csdp" ? 2 : 1;
  const std::vector<SosCase> cases = {{test::NonConvexQuartic(), 4},
                                      {Shape::Ellipsoid({0.1, 0.2, 0.05}), 2}};
  int checked = 0;
  for (const SosCase& c : cases) {
    AlphaOptions o = ParseAlphaMethod("sos-" + GetParam());
    o.sos.degree = c.degree;
    const AlphaModel m({Place(c.shape, rng, true)}, o);
    for (int t = 0; t < poses; ++t) {
      const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d(0, 1, 0), 0);
      const Eigen::VectorXd x = RandomPoseNear(rng, region.center, 0.15);
      const AlphaResult r = m.Evaluate(region, x);
      ASSERT_NE(r.status, AlphaStatus::kSdpFailed) << r.message;
      const JacobianCheck c = AlphaGradientCheck(m, region, x, 1e-4, 1e-3, 0.0);
      EXPECT_TRUE(c.pass) << c.worst << " " << c.max_rel_error;
      if (c.kinks == 0) ++checked;
    }
  }
  EXPECT_GE(checked, poses + 1);
}

INSTANTIATE_TEST_SUITE_P(Alpha, SosAlpha, ::testing::Values("csdp", "dsdp"));

TEST(AlphaModel, RejectsWhatItCannotCompute) {
  EXPECT_THROW(AlphaModel({}, {}), std::invalid_argument);
  const PlacedShape poly{"l", "t", test::NonConvexQuartic(), Eigen::Isometry3d::Identity()};
  try {
    AlphaModel({poly}, {});
    ADD_FAILURE() << "closed form accepted a polynomial set";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SOS"), std::string::npos) << e.what();
  }
  const PlacedShape capsule{"l", "t", Shape::Capsule(0.05, 0.2), Eigen::Isometry3d::Identity()};
  EXPECT_THROW(AlphaModel({capsule}, ParseAlphaMethod("sos-csdp")), std::invalid_argument);
  AlphaOptions bad = ParseAlphaMethod("sos-dsdp");
  bad.sos.sdp.max_iterations = 0;
  EXPECT_THROW(AlphaModel({poly}, bad), std::invalid_argument);
  EXPECT_THROW(ParseAlphaMethod("sos"), std::invalid_argument);
  EXPECT_EQ(AlphaMethodName(ParseAlphaMethod("sos-dsdp")), "sos-dsdp");
  EXPECT_EQ(AlphaMethodName(ParseAlphaMethod("closed")), "closed");
  const AlphaModel m({capsule}, {});
  std::mt19937 rng(1);
  EXPECT_THROW(
      m.Evaluate(test::RandomRegion(rng, Eigen::Vector3d::Zero(), 0), Eigen::VectorXd::Zero(6)),
      std::invalid_argument);
}

TEST(AlphaModel, FailedSdpGivesAStatus) {
  // An unbounded "link" {x ≥ 0, y² ≤ a², z² ≤ a²}: no certificate for faces facing +x.
  const Shape open = Shape::PolynomialSet(
      {{{1.0, 1, 0, 0}}, {{0.01, 0, 0, 0}, {-1.0, 0, 2, 0}}, {{0.01, 0, 0, 0}, {-1.0, 0, 0, 2}}},
      Eigen::Vector3d(0.1, 0.1, 0.1));
  for (const std::string method : {"sos-csdp", "sos-dsdp"}) {
    const AlphaModel m({{"l", "t", open, Eigen::Isometry3d::Identity()}}, ParseAlphaMethod(method));
    std::mt19937 rng(57);
    const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 0);
    const AlphaResult r = m.Evaluate(
        region, test::PoseVector(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()));
    EXPECT_EQ(r.status, AlphaStatus::kSdpFailed) << method;
    EXPECT_TRUE(std::isnan(r.alpha));
    EXPECT_NE(r.message.find("SDP"), std::string::npos) << r.message;
  }
}

}  // namespace
}  // namespace spatialchain
