#include "spatialchain/sos/collision_constraint.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "spatialchain/ocp/numdiff_check.h"
#include "spatialchain/sos/support.h"
#include "test_util.h"

namespace spatialchain {
namespace {

Shape TestPolytope() {
  Eigen::Matrix3Xd v(3, 6);
  v << 0.12, -0.1, 0.01, 0.02, 0.03, -0.02,  //
      0.01, 0.02, 0.09, -0.11, 0.01, 0.03,   //
      0.02, -0.01, 0.0, 0.03, 0.15, -0.12;
  return Shape::Polytope(v);
}

std::vector<PlacedShape> LinkShapes(std::mt19937& rng) {
  std::vector<PlacedShape> out;
  for (const Shape& s : {Shape::Box({0.1, 0.05, 0.2}), Shape::Capsule(0.05, 0.2), TestPolytope()}) {
    PlacedShape ps{"link", "test", s, Eigen::Isometry3d::Identity()};
    ps.origin.linear() = test::RandomQuat(rng).toRotationMatrix();
    ps.origin.translation() = 0.05 * test::RandomUnit(rng);
    out.push_back(ps);
  }
  return out;
}

Eigen::VectorXd RandomPose(std::mt19937& rng, const Eigen::Vector3d& c, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  return test::PoseVector(c + Eigen::Vector3d(u(rng), u(rng), u(rng)), test::RandomQuat(rng));
}

// Rows of Cx that match the library checker's central differences (numdiff_check.h) without a
// kink exemption; every row must match, a row at a kink (an active-face switch in the alpha form,
// a vertex switch of the exact polytope support) its one-sided slope. The tests state `rel` on
// the row's 2-norm; entries are checked at rel/√6 relative to the row's largest entry, which
// implies it. Cu must be exactly zero.
int CheckJacobian(const ConstraintModel& m, const Eigen::VectorXd& x, double eps, double rel) {
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(m.nu());
  auto data = m.CreateData();
  m.Calc(data.get(), x, u);
  m.CalcDiff(data.get(), x, u);
  EXPECT_EQ(data->Cu.rows(), m.nc());
  EXPECT_EQ(data->Cu.cols(), m.nu());
  EXPECT_EQ(data->Cu.norm(), 0.0);
  NumDiffOptions o;
  o.step = eps;
  o.tolerance = rel / std::sqrt(6.0);
  o.kink_tolerance = 100 * rel;
  auto probe = m.CreateData();
  const FiniteDifferences fd = NumDiff(
      m.state(), nullptr, x, m.nc(),
      [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) {
        m.Calc(probe.get(), xx, u);
        *v = probe->c;
      },
      eps);
  int checked = 0;
  for (int r = 0; r < m.nc(); ++r) {
    const JacobianCheck c = CompareJacobian(data->Cx.row(r), fd.Rows(r, 1), o, "Cx");
    EXPECT_TRUE(c.pass) << m.name() << " row " << r << ": " << c.worst << " " << c.max_rel_error
                        << "\n"
                        << data->Cx.row(r) << "\n"
                        << fd.Rows(r, 1).Central();
    if (c.pass && c.kinks == 0) ++checked;
  }
  return checked;
}

TEST(CollisionConstraint, ClosedFormJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(61);
  const auto model = std::make_shared<const AlphaModel>(LinkShapes(rng), AlphaOptions{});
  int rows = 0, total = 0;
  for (int t = 0; t < 10; ++t) {
    const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d(0.2, 0.1, 1.0), 5);
    const Eigen::VectorXd x = RandomPose(rng, region.center, 0.2);
    for (double smoothing : {0.0, 0.005}) {
      for (bool normalize : {true, false}) {
        CollisionConstraintOptions o;
        o.form = CollisionForm::kFaces;
        o.margin = 0.1;
        o.smoothing = smoothing;
        o.normalize_faces = normalize;
        const auto faces = MakeCollisionConstraint(model, region, 2, o);
        EXPECT_EQ(faces->name(), "collision_faces");
        EXPECT_EQ(faces->nc(), 3 * region.num_faces());
        EXPECT_EQ(faces->nu(), 2);
        rows += CheckJacobian(*faces, x, 1e-6, 1e-5);
        total += faces->nc();
      }
    }
    CollisionConstraintOptions o;
    o.margin = 0.05;
    const auto alpha = MakeCollisionConstraint(model, region, 1, o);
    EXPECT_EQ(alpha->name(), "collision_alpha");
    EXPECT_EQ(alpha->nc(), 1);
    rows += CheckJacobian(*alpha, x, 1e-6, 1e-5);
    total += 1;
  }
  EXPECT_GT(rows, 0.95 * total);
}

TEST(CollisionConstraint, FacesAndAlphaAgreeOnFeasibility) {
  std::mt19937 rng(62);
  const auto model = std::make_shared<const AlphaModel>(LinkShapes(rng), AlphaOptions{});
  int feasible = 0, infeasible = 0;
  for (int t = 0; t < 200; ++t) {
    const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 4);
    const Eigen::VectorXd x = RandomPose(rng, region.center, 0.4);
    for (double margin : {0.0, 0.2}) {
      CollisionConstraintOptions o;
      o.margin = margin;
      const auto alpha = MakeCollisionConstraint(model, region, 0, o);
      o.form = CollisionForm::kFaces;
      const auto faces = MakeCollisionConstraint(model, region, 0, o);
      auto da = alpha->CreateData(), df = faces->CreateData();
      const Eigen::VectorXd u(0);
      alpha->Calc(da.get(), x, u);
      faces->Calc(df.get(), x, u);
      if (std::abs(da->c[0]) < 1e-9) continue;
      EXPECT_EQ(da->c[0] <= 0.0, df->c.maxCoeff() <= 0.0);
      (da->c[0] <= 0.0 ? feasible : infeasible)++;
      // Each faces row is the distance by which the shape crosses the scaled face.
      const auto* d = static_cast<const CollisionData*>(da.get());
      EXPECT_NEAR(d->last.alpha - (1 - margin), da->c[0], 1e-15);
    }
  }
  EXPECT_GT(feasible, 20);
  EXPECT_GT(infeasible, 20);
}

// Form "vertices": for every face, the maximum of a shape's (face, point) rows is its faces row;
// rows of shapes without generators are the faces rows; Jacobians match finite differences.
TEST(CollisionConstraint, VertexRowsSplitTheFaceRowsExactly) {
  std::mt19937 rng(64);
  std::vector<PlacedShape> shapes = LinkShapes(rng);  // box (8), capsule (2), polytope (6)
  PlacedShape ell{"link", "test", Shape::Ellipsoid({0.05, 0.08, 0.1}),
                  Eigen::Isometry3d::Identity()};
  ell.origin.translation() = Eigen::Vector3d(0.02, -0.03, 0.04);
  shapes.push_back(ell);  // no generators: one row per face
  const auto model = std::make_shared<const AlphaModel>(shapes, AlphaOptions{});
  const int per_face[] = {8, 2, 6, 1};
  int rows = 0, total = 0;
  for (int t = 0; t < 20; ++t) {
    const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d(0.1, 0.2, 0.8), 5);
    const Eigen::VectorXd x = RandomPose(rng, region.center, 0.2);
    CollisionConstraintOptions o;
    o.form = CollisionForm::kFaces;
    o.margin = 0.05;
    const auto faces = MakeCollisionConstraint(model, region, 3, o);
    o.form = CollisionForm::kVertices;
    const auto vertices = MakeCollisionConstraint(model, region, 3, o);
    EXPECT_EQ(vertices->name(), "collision_vertices");
    const int nf = region.num_faces();
    ASSERT_EQ(vertices->nc(), (8 + 2 + 6 + 1) * nf);
    auto df = faces->CreateData(), dv = vertices->CreateData();
    const Eigen::VectorXd u = Eigen::VectorXd::Zero(3);
    faces->Calc(df.get(), x, u);
    vertices->Calc(dv.get(), x, u);
    int row = 0;
    for (int s = 0; s < 4; ++s) {
      for (int j = 0; j < nf; ++j) {
        const double max_row = dv->c.segment(row, per_face[s]).maxCoeff();
        EXPECT_NEAR(max_row, df->c[s * nf + j], 1e-12) << "shape " << s << " face " << j;
        row += per_face[s];
      }
    }
    rows += CheckJacobian(*vertices, x, 1e-6, 1e-5);
    total += vertices->nc();
  }
  // The vertex rows are smooth: every row passes (none is skipped for a kink).
  EXPECT_EQ(rows, total);
}

TEST(CollisionConstraint, RelaxationShiftsEveryRow) {
  std::mt19937 rng(65);
  const auto model = std::make_shared<const AlphaModel>(LinkShapes(rng), AlphaOptions{});
  const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 3);
  const Eigen::VectorXd x = RandomPose(rng, region.center, 0.3);
  for (CollisionForm form :
       {CollisionForm::kAlpha, CollisionForm::kFaces, CollisionForm::kVertices}) {
    CollisionConstraintOptions o;
    o.form = form;
    const auto plain = MakeCollisionConstraint(model, region, 0, o);
    std::uniform_real_distribution<double> uni(0.0, 0.1);
    Eigen::VectorXd relax(plain->nc());
    for (int i = 0; i < relax.size(); ++i) relax[i] = uni(rng);
    const auto relaxed = MakeCollisionConstraint(model, region, 0, o, relax);
    auto dp = plain->CreateData(), dr = relaxed->CreateData();
    const Eigen::VectorXd u(0);
    plain->Calc(dp.get(), x, u);
    relaxed->Calc(dr.get(), x, u);
    EXPECT_LT((dr->c - (dp->c - relax)).cwiseAbs().maxCoeff(), 1e-14) << CollisionFormName(form);
    plain->CalcDiff(dp.get(), x, u);
    relaxed->CalcDiff(dr.get(), x, u);
    EXPECT_LT((dr->c - (dp->c - relax)).cwiseAbs().maxCoeff(), 1e-14) << CollisionFormName(form);
    EXPECT_EQ(dr->Cx, dp->Cx);
    EXPECT_THROW(
        MakeCollisionConstraint(model, region, 0, o, Eigen::VectorXd::Ones(plain->nc() + 1)),
        std::invalid_argument);
    EXPECT_THROW(MakeCollisionConstraint(model, region, 0, o, -relax), std::invalid_argument);
  }
}

// Issue #16: a constraint updated in place (SetRegion, SetRelaxation) is, value for value and
// derivative for derivative, the constraint built afresh for that region with the same face
// slots; its rows for the region's faces are those of the unpadded build, the others neutral.
TEST(CollisionConstraint, InPlaceUpdateMatchesAFreshBuild) {
  std::mt19937 rng(66);
  const auto model = std::make_shared<const AlphaModel>(LinkShapes(rng), AlphaOptions{});
  for (CollisionForm form :
       {CollisionForm::kFaces, CollisionForm::kVertices, CollisionForm::kAlpha}) {
    CollisionConstraintOptions o;
    o.form = form;
    o.margin = 0.03;
    o.face_capacity = 12;
    const auto kept =
        MakeCollisionConstraint(model, test::RandomRegion(rng, Eigen::Vector3d::Zero(), 2), 1, o);
    auto kept_data = kept->CreateData();
    const int nc = kept->nc();
    const Eigen::VectorXd u = Eigen::VectorXd::Zero(1);
    for (int t = 0; t < 8; ++t) {
      const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d(0.1, 0.0, 0.5), t % 5);
      const Eigen::VectorXd x = RandomPose(rng, region.center, 0.2);
      // The last evaluation at x was of the previous region: CalcDiff must not reuse it.
      kept->Calc(kept_data.get(), x, u);
      ASSERT_TRUE(kept->SetRegion(region.A, region.b, region.center));
      ASSERT_EQ(kept->nc(), nc);
      const auto fresh = MakeCollisionConstraint(model, region, 1, o);
      ASSERT_EQ(fresh->nc(), nc) << CollisionFormName(form);
      Eigen::VectorXd relax = Eigen::VectorXd::Zero(nc);
      if (t % 2) {
        std::uniform_real_distribution<double> uni(0.0, 0.05);
        for (int i = 0; i < nc; ++i) relax[i] = uni(rng);
      }
      kept->SetRelaxation(relax);
      const auto fresh_relaxed = MakeCollisionConstraint(model, region, 1, o, relax);
      auto fd = fresh_relaxed->CreateData();
      fresh_relaxed->Calc(fd.get(), x, u);
      fresh_relaxed->CalcDiff(fd.get(), x, u);
      kept->CalcDiff(kept_data.get(), x, u);  // no Calc at x since the update
      EXPECT_EQ(kept_data->Cx, fd->Cx) << CollisionFormName(form) << " tick " << t;
      kept->Calc(kept_data.get(), x, u);
      EXPECT_EQ(kept_data->c, fd->c) << CollisionFormName(form) << " tick " << t;
      // Against the unpadded build: the active rows in order, the others neutral.
      const auto unpadded = kept->Unpadded();
      auto ud = unpadded->CreateData();
      unpadded->Calc(ud.get(), x, u);
      unpadded->CalcDiff(ud.get(), x, u);
      int j = 0;
      for (int i = 0; i < nc; ++i) {
        if (kept->RowActive(i)) {
          EXPECT_EQ(kept_data->c[i], ud->c[j]) << i;
          EXPECT_EQ(kept_data->Cx.row(i), ud->Cx.row(j)) << i;
          ++j;
        } else {
          EXPECT_EQ(kept_data->c[i], CollisionConstraint::kNeutralRow) << i;
          EXPECT_EQ(kept_data->Cx.row(i).norm(), 0.0) << i;
        }
      }
      EXPECT_EQ(j, unpadded->nc());
      // The finite-difference twin of the updated model.
      if (form != CollisionForm::kAlpha) CheckJacobian(*kept, x, 1e-6, 1e-5);
    }
    // Too many faces: refused, the model unchanged.
    if (form != CollisionForm::kAlpha) {
      const ConvexRegion big = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 7);
      const ConvexRegion before = static_cast<const FacesCollisionConstraint&>(*kept).region();
      EXPECT_FALSE(kept->SetRegion(big.A, big.b, big.center));
      EXPECT_EQ(static_cast<const FacesCollisionConstraint&>(*kept).region().A, before.A);
    }
    const ConvexRegion outside = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 1);
    EXPECT_THROW(kept->SetRegion(outside.A, outside.b, Eigen::Vector3d(9.0, 0.0, 0.0)),
                 std::invalid_argument);
    EXPECT_THROW(kept->SetRelaxation(-Eigen::VectorXd::Ones(nc)), std::invalid_argument);
  }
}

TEST(CollisionConstraint, FacesRowIsTheSignedDistanceOfTheFarthestPoint) {
  std::mt19937 rng(63);
  PlacedShape ps{"l", "t", Shape::Sphere(0.1), Eigen::Isometry3d::Identity()};
  ps.origin.translation() = Eigen::Vector3d(0.05, 0, 0);
  const auto model =
      std::make_shared<const AlphaModel>(std::vector<PlacedShape>{ps}, AlphaOptions{});
  const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 3);
  CollisionConstraintOptions o;
  o.form = CollisionForm::kFaces;
  const auto faces = MakeCollisionConstraint(model, region, 0, o);
  auto data = faces->CreateData();
  const Eigen::VectorXd x = RandomPose(rng, region.center, 0.2);
  faces->Calc(data.get(), x, Eigen::VectorXd(0));
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  PoseToRotationTranslation(x, &R, &p);
  const Eigen::Vector3d centre = R * ps.origin.translation() + p;
  for (int j = 0; j < region.num_faces(); ++j) {
    const Eigen::Vector3d n = region.A.row(j).normalized();
    const double plane = region.b[j] / region.A.row(j).norm();
    EXPECT_NEAR(data->c[j], n.dot(centre) + 0.1 - plane, 1e-12);
  }
}

TEST(CollisionConstraint, SosJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(64);
  PlacedShape ps{"l", "t", test::NonConvexQuartic(), Eigen::Isometry3d::Identity()};
  ps.origin.translation() = Eigen::Vector3d(0.02, 0.0, -0.03);
  AlphaOptions ao = ParseAlphaMethod("sos-csdp");
  ao.sos.degree = 4;
  const auto model = std::make_shared<const AlphaModel>(std::vector<PlacedShape>{ps}, ao);
  const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d(0, 0, 1), 0);
  const Eigen::VectorXd x = RandomPose(rng, region.center, 0.1);
  CollisionConstraintOptions o;
  const auto alpha = MakeCollisionConstraint(model, region, 3, o);
  EXPECT_EQ(CheckJacobian(*alpha, x, 1e-4, 1e-3), 1);
  o.form = CollisionForm::kFaces;
  const auto faces = MakeCollisionConstraint(model, region, 3, o);
  EXPECT_GE(CheckJacobian(*faces, x, 1e-4, 1e-3), 5);
}

TEST(CollisionConstraint, SosCalcDiffWithoutCalcAtThatPointRecomputes) {
  std::mt19937 rng(65);
  PlacedShape ps{"l", "t", Shape::Ellipsoid({0.1, 0.2, 0.05}), Eigen::Isometry3d::Identity()};
  const auto sos = std::make_shared<const AlphaModel>(std::vector<PlacedShape>{ps},
                                                      ParseAlphaMethod("sos-dsdp"));
  const auto closed =
      std::make_shared<const AlphaModel>(std::vector<PlacedShape>{ps}, AlphaOptions{});
  const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 2);
  const auto cs = MakeCollisionConstraint(sos, region, 0, {});
  const auto cc = MakeCollisionConstraint(closed, region, 0, {});
  auto ds = cs->CreateData(), d2 = cs->CreateData(), dc = cc->CreateData();
  const Eigen::VectorXd u(0);
  const Eigen::VectorXd x1 = RandomPose(rng, region.center, 0.2);
  const Eigen::VectorXd x2 = RandomPose(rng, region.center, 0.2);
  cs->Calc(ds.get(), x1, u);
  cs->Calc(d2.get(), x2, u);  // another Data: the model keeps nothing
  cs->CalcDiff(ds.get(), x2, u);
  cc->Calc(dc.get(), x2, u);
  cc->CalcDiff(dc.get(), x2, u);
  EXPECT_NEAR(ds->c[0], dc->c[0], 1e-6);
  EXPECT_LT((ds->Cx - dc->Cx).norm(), 1e-4 * dc->Cx.norm());
  EXPECT_NEAR(d2->c[0], dc->c[0], 1e-6);
}

TEST(CollisionConstraint, FailedSdpFallsBackToTheBoundingBox) {
  // Unbounded polynomial "link" with a finite (declared) bounding box.
  const Shape open = Shape::PolynomialSet(
      {{{1.0, 1, 0, 0}}, {{0.01, 0, 0, 0}, {-1.0, 0, 2, 0}}, {{0.01, 0, 0, 0}, {-1.0, 0, 0, 2}}},
      Eigen::Vector3d(0.1, 0.1, 0.1));
  const auto model = std::make_shared<const AlphaModel>(
      std::vector<PlacedShape>{{"l", "t", open, Eigen::Isometry3d::Identity()}},
      ParseAlphaMethod("sos-csdp"));
  std::mt19937 rng(66);
  const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 0);
  const Eigen::VectorXd x =
      test::PoseVector(Eigen::Vector3d(0.01, 0, 0), Eigen::Quaterniond::Identity());
  for (CollisionForm form : {CollisionForm::kAlpha, CollisionForm::kFaces}) {
    CollisionConstraintOptions o;
    o.form = form;
    const auto c = MakeCollisionConstraint(model, region, 0, o);
    auto data = c->CreateData();
    c->Calc(data.get(), x, Eigen::VectorXd(0));
    const auto* d = static_cast<const CollisionData*>(data.get());
    EXPECT_TRUE(d->used_fallback);
    EXPECT_EQ(d->sdp_failures, 1);
    EXPECT_TRUE(data->c.allFinite());
    c->CalcDiff(data.get(), x, Eigen::VectorXd(0));
    EXPECT_TRUE(data->Cx.allFinite());
    EXPECT_EQ(d->sdp_failures, 1);  // CalcDiff at the same x reuses the Calc
    if (form == CollisionForm::kAlpha) {
      Eigen::Matrix3d R;
      Eigen::Vector3d p;
      PoseToRotationTranslation(x, &R, &p);
      EXPECT_DOUBLE_EQ(data->c[0], model->EvaluateBoundingBoxes(region, R, p).alpha - 1.0);
    }
  }
}

TEST(CollisionConstraint, RejectsBadInput) {
  std::mt19937 rng(67);
  const auto model = std::make_shared<const AlphaModel>(LinkShapes(rng), AlphaOptions{});
  ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 2);
  CollisionConstraintOptions o;
  ConvexRegion outside = region;
  outside.center = Eigen::Vector3d(10, 0, 0);
  try {
    MakeCollisionConstraint(model, outside, 0, o);
    ADD_FAILURE() << "accepted a region that does not contain its centre";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does not contain its centre"), std::string::npos);
  }
  ConvexRegion open = region;
  open.A = region.A.topRows(5);
  open.b = region.b.head(5);
  EXPECT_THROW(MakeCollisionConstraint(model, open, 0, o), std::invalid_argument);
  o.margin = 1.0;
  EXPECT_THROW(MakeCollisionConstraint(model, region, 0, o), std::invalid_argument);
  o.margin = 0.0;
  o.smoothing = 0.01;  // alpha form has no smoothing
  EXPECT_THROW(MakeCollisionConstraint(model, region, 0, o), std::invalid_argument);
  o.form = CollisionForm::kFaces;
  const auto sos = std::make_shared<const AlphaModel>(
      std::vector<PlacedShape>{{"l", "t", Shape::Sphere(0.1), Eigen::Isometry3d::Identity()}},
      ParseAlphaMethod("sos-csdp"));
  EXPECT_THROW(MakeCollisionConstraint(sos, region, 0, o), std::invalid_argument);
  EXPECT_THROW(MakeCollisionConstraint(nullptr, region, 0, {}), std::invalid_argument);
  EXPECT_THROW(MakeCollisionConstraint(model, region, -1, {}), std::invalid_argument);
  EXPECT_EQ(ParseCollisionForm("faces"), CollisionForm::kFaces);
  EXPECT_EQ(ParseCollisionForm("vertices"), CollisionForm::kVertices);
  EXPECT_STREQ(CollisionFormName(CollisionForm::kVertices), "vertices");
  EXPECT_THROW(ParseCollisionForm("alpha-smooth"), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
