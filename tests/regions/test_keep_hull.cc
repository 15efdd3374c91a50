// The link's present shape (LinkSeed keep balls): Support, Separation (Wolfe's minimum-norm
// point), validation, and the ellipsoid builder keeping the whole keep hull inside the region.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "region_test_util.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/link_seed.h"
#include "spatialchain/regions/region_builder.h"

namespace spatialchain {
namespace {

using testing::Violation;

Eigen::Vector3d RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized();
}

Eigen::Matrix3d RandomRotation(std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(*rng), g(*rng), g(*rng), g(*rng));
  q.normalize();
  return q.toRotationMatrix();
}

// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
// Works for degenerate triangles (edges, points) as well.
Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 1e-300)) {  // collinear: best of the three edges
    Eigen::Vector3d best = a;
    for (const auto& [s, t] : {std::pair{a, b}, std::pair{b, c}, std::pair{a, c}}) {
      const Eigen::Vector3d st = t - s;
      const double l2 = st.squaredNorm();
      const double u = l2 > 0.0 ? std::clamp((p - s).dot(st) / l2, 0.0, 1.0) : 0.0;
      const Eigen::Vector3d x = s + u * st;
      if ((x - p).squaredNorm() < (best - p).squaredNorm()) best = x;
    }
    return best;
  }
  const double v = vb / denom, w = vc / denom;
  return a + v * ab + w * ac;
}

// Brute force: for q outside conv(pts), the closest hull point lies on a boundary facet, hence in
// some triangle of the points (Carathéodory in the facet's plane).
Eigen::Vector3d BruteClosestInHull(const std::vector<Eigen::Vector3d>& pts,
                                   const Eigen::Vector3d& q) {
  Eigen::Vector3d best = pts[0];
  const int m = static_cast<int>(pts.size());
  for (int i = 0; i < m; ++i) {
    for (int j = i; j < m; ++j) {
      for (int k = j; k < m; ++k) {
        const Eigen::Vector3d x = ClosestOnTriangle(q, pts[i], pts[j], pts[k]);
        if ((x - q).squaredNorm() < (best - q).squaredNorm()) best = x;
      }
    }
  }
  return best;
}

// Exact distance from q to the solid oriented box centre + R·[−e, e] (0 inside).
double PointOrientedBoxDistance(const Eigen::Vector3d& q, const Eigen::Vector3d& centre,
                                const Eigen::Matrix3d& R, const Eigen::Vector3d& e) {
  const Eigen::Vector3d l = R.transpose() * (q - centre);
  return (l.cwiseAbs() - e).cwiseMax(0.0).norm();
}

// A box-shaped link: the seed runs along the box's long axis (end-face centres), the keep points
// are its 8 corners with radius 0.
struct BoxLink {
  Eigen::Vector3d centre;
  Eigen::Matrix3d R;
  Eigen::Vector3d e;  // half extents, e.x() the long one
  LinkSeed seed;
};

BoxLink RandomBoxLink(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), len(0.1, 0.3), thick(0.03, 0.1);
  BoxLink link;
  link.centre = Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
  link.R = RandomRotation(rng);
  link.e = Eigen::Vector3d(len(*rng), thick(*rng), thick(*rng));
  link.seed.p1 = link.centre - link.e.x() * link.R.col(0);
  link.seed.p2 = link.centre + link.e.x() * link.R.col(0);
  link.seed.box = ArmRegionBox();  // (0.4, 0.3, 0.3): holds the corners (√(0.1² + 0.1²) < 0.3)
  link.seed.keep_points.resize(3, 8);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d s((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
    link.seed.keep_points.col(k) = link.centre + link.R * s.cwiseProduct(link.e);
  }
  link.seed.keep_radii = Eigen::VectorXd::Zero(8);
  return link;
}

// ---------------------------------------------------------------------------------------------
// Support, Separation, IsValid.

TEST(LinkSeedKeep, SupportEqualsBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), rad(0.0, 0.3);
  std::uniform_int_distribution<int> count(0, 12);
  for (int trial = 0; trial < 200; ++trial) {
    LinkSeed s;
    s.p1 = Eigen::Vector3d(u(rng), u(rng), u(rng));
    s.p2 = Eigen::Vector3d(u(rng), u(rng), u(rng));
    const int m = count(rng);
    s.keep_points.resize(3, m);
    s.keep_radii.resize(m);
    for (int i = 0; i < m; ++i) {
      s.keep_points.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng));
      s.keep_radii[i] = (i % 3 == 0) ? 0.0 : rad(rng);
    }
    ASSERT_TRUE(s.IsValid(nullptr));
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d n = RandomUnit(&rng);
      double brute = std::max(n.dot(s.p1), n.dot(s.p2));
      for (int i = 0; i < m; ++i) brute = std::max(brute, n.dot(s.keep_points.col(i)) + s.keep_radii[i]);
      Eigen::Vector3d arg;
      const double h = s.Support(n, &arg);
      EXPECT_NEAR(h, brute, 1e-12) << "trial " << trial;
      EXPECT_NEAR(s.Support(n), h, 0.0);  // argmax optional
      // The maximiser attains the value and belongs to the shape (an end or a ball).
      EXPECT_NEAR(n.dot(arg), h, 1e-12);
      double in_shape = std::min((arg - s.p1).norm(), (arg - s.p2).norm());
      for (int i = 0; i < m; ++i) {
        in_shape = std::min(in_shape, std::max(0.0, (arg - s.keep_points.col(i)).norm() -
                                                        s.keep_radii[i]));
      }
      EXPECT_LE(in_shape, 1e-12) << "argmax not on the shape, trial " << trial;
    }
  }
}

TEST(LinkSeedKeep, SeparationIsTheExactHullDistanceForEqualRadii) {
  std::mt19937 rng(23);
  std::normal_distribution<double> g(0.0, 0.3);
  std::uniform_int_distribution<int> count(8, 16);
  std::uniform_real_distribution<double> rad(0.0, 0.2), far(0.05, 2.0), unit(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int m = count(rng);
    const double r = (trial % 5 == 0) ? 0.0 : rad(rng);
    LinkSeed s;
    s.keep_points.resize(3, m);
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < m; ++i) {
      s.keep_points.col(i) = Eigen::Vector3d(g(rng), g(rng), g(rng));
      pts.push_back(s.keep_points.col(i));
    }
    s.keep_radii = Eigen::VectorXd::Constant(m, r);
    // Segment ends inside the hull of the centres (a centre and a convex combination).
    s.p1 = s.keep_points.col(0);
    s.p2 = 0.5 * (s.keep_points.col(1) + s.keep_points.col(2));
    ASSERT_TRUE(s.IsValid(nullptr));

    // q outside: beyond the support in a random direction.
    const Eigen::Vector3d dir = RandomUnit(&rng);
    double hmax = -std::numeric_limits<double>::infinity();
    for (const auto& p : pts) hmax = std::max(hmax, dir.dot(p));
    const Eigen::Vector3d q =
        0.5 * (s.keep_points.col(3) + s.keep_points.col(4)) +
        (hmax - dir.dot(0.5 * (s.keep_points.col(3) + s.keep_points.col(4))) + far(rng)) * dir +
        0.3 * unit(rng) * RandomUnit(&rng);

    const Eigen::Vector3d c_true = BruteClosestInHull(pts, q);
    const double d_true = (q - c_true).norm();
    if (d_true < 1e-3) continue;  // the perturbation moved q (almost) into the hull
    ++checked;

    Eigen::Vector3d n = Eigen::Vector3d::Constant(std::nan(""));
    const double value = s.Separation(q, &n);
    ASSERT_TRUE(std::isfinite(value)) << "trial " << trial;
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    EXPECT_NEAR(value, d_true - r, 1e-9) << "trial " << trial << " m " << m;
    EXPECT_NEAR(value, n.dot(q) - s.Support(n), 1e-12);
    // Recover c and check it is the projection of q onto the hull.
    const Eigen::Vector3d c = q - (value + r) * n;
    EXPECT_LT((c - c_true).norm(), 1e-7) << "trial " << trial;
    for (int i = 0; i < m; ++i) {
      EXPECT_LE((q - c).dot(pts[i] - c), 1e-9) << "trial " << trial << " centre " << i;
      // A lower bound on the distance to every ball.
      EXPECT_LE(value, (q - pts[i]).norm() - r + 1e-12) << "trial " << trial << " centre " << i;
    }
  }
  EXPECT_GT(checked, 250);
}

TEST(LinkSeedKeep, SeparationInsideTheHullIsNotPositive) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 0.3);
  std::uniform_real_distribution<double> rad(0.0, 0.2), w(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int m = 8 + trial % 9;
    LinkSeed s;
    s.keep_points.resize(3, m);
    for (int i = 0; i < m; ++i) s.keep_points.col(i) = Eigen::Vector3d(g(rng), g(rng), g(rng));
    s.keep_radii = Eigen::VectorXd::Constant(m, (trial % 4 == 0) ? 0.0 : rad(rng));
    s.p1 = s.keep_points.col(0);
    s.p2 = s.keep_points.col(1);
    // A strict convex combination of the centres.
    Eigen::VectorXd lambda(m);
    for (int i = 0; i < m; ++i) lambda[i] = 0.05 + w(rng);
    lambda /= lambda.sum();
    const Eigen::Vector3d q = s.keep_points * lambda;
    Eigen::Vector3d n;
    const double value = s.Separation(q, &n);
    EXPECT_TRUE(value <= 1e-9) << "trial " << trial << ": " << value;
  }
  // A centre itself, and a point of the segment.
  LinkSeed s;
  s.p1 = Eigen::Vector3d(0, 0, 0);
  s.p2 = Eigen::Vector3d(1, 0, 0);
  Eigen::Vector3d n;
  EXPECT_EQ(s.Separation(Eigen::Vector3d(0.5, 0, 0), &n), -std::numeric_limits<double>::infinity());
  EXPECT_NEAR(s.Separation(Eigen::Vector3d(0.5, 0.3, 0), &n), 0.3, 1e-12);
  EXPECT_LT((n - Eigen::Vector3d::UnitY()).norm(), 1e-12);
}

TEST(LinkSeedKeep, SeparationFromABoxIsTheExactBoxDistance) {
  // Box corners are highly degenerate for Wolfe's algorithm (4 coplanar points per face).
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  int checked = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const BoxLink link = RandomBoxLink(&rng);
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d q = link.centre + Eigen::Vector3d(u(rng), u(rng), u(rng));
      const double d = PointOrientedBoxDistance(q, link.centre, link.R, link.e);
      Eigen::Vector3d n;
      const double value = link.seed.Separation(q, &n);
      if (d == 0.0) {
        EXPECT_TRUE(value <= 1e-9) << value;
        continue;
      }
      ++checked;
      EXPECT_NEAR(value, d, 1e-9) << "trial " << trial << " point " << k;
    }
  }
  EXPECT_GT(checked, 1000);
  // Axis-aligned, exactly in front of a face, of an edge and of a corner.
  LinkSeed s;
  s.p1 = Eigen::Vector3d(-1, 0, 0);
  s.p2 = Eigen::Vector3d(1, 0, 0);
  s.keep_points.resize(3, 8);
  for (int k = 0; k < 8; ++k) {
    s.keep_points.col(k) =
        Eigen::Vector3d((k & 1) ? 1.0 : -1.0, (k & 2) ? 0.5 : -0.5, (k & 4) ? 0.5 : -0.5);
  }
  s.keep_radii = Eigen::VectorXd::Zero(8);
  Eigen::Vector3d n;
  EXPECT_NEAR(s.Separation(Eigen::Vector3d(0.2, 0.1, 1.5), &n), 1.0, 1e-12);
  EXPECT_LT((n - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  EXPECT_NEAR(s.Separation(Eigen::Vector3d(0.0, 1.5, 1.5), &n), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s.Separation(Eigen::Vector3d(2.0, 1.5, 1.5), &n), std::sqrt(3.0), 1e-12);
  EXPECT_LT((n - Eigen::Vector3d(1, 1, 1).normalized()).norm(), 1e-9);
}

TEST(LinkSeedKeep, IsValidChecksKeepRadii) {
  LinkSeed s;
  s.p1 = Eigen::Vector3d(0, 0, 0);
  s.p2 = Eigen::Vector3d(0.3, 0, 0);
  std::string why;
  EXPECT_TRUE(s.IsValid(&why)) << why;  // no keep balls
  s.keep_points = Eigen::Matrix3Xd::Random(3, 3);
  s.keep_radii = Eigen::VectorXd::Constant(3, 0.05);
  EXPECT_TRUE(s.IsValid(&why)) << why;
  s.keep_radii[1] = 0.0;
  EXPECT_TRUE(s.IsValid(&why)) << why;  // radius 0 is a point

  LinkSeed bad = s;
  bad.keep_radii = Eigen::VectorXd::Constant(2, 0.05);  // one radius short
  why.clear();
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("keep radius"), std::string::npos) << why;
  bad.keep_radii.resize(0);  // none at all
  EXPECT_FALSE(bad.IsValid(nullptr));
  bad.keep_radii = Eigen::VectorXd::Constant(4, 0.05);  // one too many
  EXPECT_FALSE(bad.IsValid(nullptr));
  bad = s;
  bad.keep_radii[2] = -1e-6;  // negative
  why.clear();
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_FALSE(why.empty());
  bad.keep_radii[2] = std::nan("");
  EXPECT_FALSE(bad.IsValid(nullptr));
  bad = s;
  bad.keep_points(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(bad.IsValid(nullptr));
  // Radii without points.
  LinkSeed radii_only;
  radii_only.p2 = Eigen::Vector3d(0.3, 0, 0);
  radii_only.keep_radii = Eigen::VectorXd::Constant(1, 0.1);
  EXPECT_FALSE(radii_only.IsValid(nullptr));

  // The builder rejects such seeds.
  bad = s;
  bad.keep_radii[0] = -0.1;
  EXPECT_THROW(MakeLocalBox(bad), std::invalid_argument);
  RegionBuilder builder{RegionOptions{}};
  EXPECT_THROW(builder.Build(KdTreeCloud(), bad), std::invalid_argument);
  std::vector<Region> out;
  EXPECT_THROW(builder.BuildAll(KdTreeCloud(), {s, bad}, &out), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// The ellipsoid builder keeps the keep hull inside the region.

// `n` cloud points around the link, each outside the box by a distance in [lo, hi).
PointCloud CloudAroundBox(std::mt19937* rng, const BoxLink& link, int n, double lo, double hi) {
  std::uniform_real_distribution<double> u(-0.7, 0.7);
  PointCloud cloud(3, n);
  int k = 0;
  while (k < n) {
    const Eigen::Vector3d x = link.centre + Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
    const double d = PointOrientedBoxDistance(x, link.centre, link.R, link.e);
    if (d >= lo && d < hi) cloud.col(k++) = x;
  }
  return cloud;
}

void ExpectNoCloudPointInside(const Region& r, const PointCloud& cloud, const std::string& what) {
  for (int k = 0; k < cloud.cols(); ++k) {
    EXPECT_GT(Violation(r, cloud.col(k)), 0.0) << what << ": cloud point " << k << " inside";
  }
}

TEST(RegionsKeepHull, ClearCloudKeepsTheWholeBoxInside) {
  std::mt19937 rng(101);
  RegionOptions options;  // ellipsoid, resolution 0.05
  RegionBuilder builder(options);
  const double shift = options.PlaneShift();
  ASSERT_GT(shift, 0.0);
  int cut_planes = 0, bare_cut = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const BoxLink link = RandomBoxLink(&rng);
    const PointCloud cloud = CloudAroundBox(&rng, link, 300, shift + 0.01, 1e9);
    const KdTreeCloud tree(cloud);
    const Region r = builder.Build(tree, link.seed);
    const std::string what = "trial " + std::to_string(trial);
    ASSERT_TRUE(r.usable()) << what << ": " << ToString(r.status) << " " << r.message;
    EXPECT_EQ(r.status, RegionStatus::kOk) << what << ": " << r.message;
    EXPECT_EQ(r.clamped_planes, 0) << what;
    for (int k = 0; k < 8; ++k) {
      EXPECT_LE(Violation(r, link.seed.keep_points.col(k)), 1e-9) << what << " corner " << k;
      EXPECT_TRUE(r.Contains(link.seed.keep_points.col(k), 1e-9)) << what << " corner " << k;
    }
    EXPECT_LE(Violation(r, link.seed.p1), 1e-9);
    EXPECT_LE(Violation(r, link.seed.p2), 1e-9);
    ExpectNoCloudPointInside(r, cloud, what);
    // Every cropped point is at least the shift away (the region is safe).
    EXPECT_GE(r.min_clearance, shift - 1e-12) << what;
    cut_planes += r.obstacle_planes;

    // Without keep balls the same cloud gives a region that need not hold the corners, but it
    // still holds the segment (sanity check of the comparison).
    LinkSeed bare = link.seed;
    bare.keep_points.resize(3, 0);
    bare.keep_radii.resize(0);
    const Region rb = builder.Build(tree, bare);
    ASSERT_TRUE(rb.usable()) << what;
    EXPECT_LE(Violation(rb, bare.p1), 1e-9);
    for (int k = 0; k < 8; ++k) {
      if (Violation(rb, link.seed.keep_points.col(k)) > 1e-9) {
        ++bare_cut;
        break;
      }
    }
  }
  EXPECT_GT(cut_planes, 0);  // the clouds actually produced obstacle planes
  // The clouds are close enough that the keep balls matter: without them some regions cut the
  // box.
  EXPECT_GT(bare_cut, 0);
}

// Mostly clear points (≥ shift + 0.01 from the box) plus `near` inside the shift band (but
// outside the box).
PointCloud BandCloud(std::mt19937* rng, const BoxLink& link, double shift, int near) {
  const PointCloud far_points = CloudAroundBox(rng, link, 250, shift + 0.01, 1e9);
  const PointCloud near_points = CloudAroundBox(rng, link, near, 0.002, shift);
  PointCloud cloud(3, far_points.cols() + near_points.cols());
  cloud << far_points, near_points;
  return cloud;
}

// 60 random box links in band clouds (seed 202): each region must be usable (or give up by its
// plane limit / as degenerate) with the segment inside; `check` sees every usable one.
void ForEachBandRegion(const RegionOptions& options, int* usable,
                       const std::function<void(const BoxLink&, const PointCloud&, const Region&,
                                                const std::string&)>& check) {
  std::mt19937 rng(202);
  RegionBuilder builder(options);
  *usable = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const BoxLink link = RandomBoxLink(&rng);
    const PointCloud cloud = BandCloud(&rng, link, options.PlaneShift(), 1 + trial % 5);
    const Region r = builder.Build(KdTreeCloud(cloud), link.seed);
    const std::string what = "trial " + std::to_string(trial);
    ASSERT_TRUE(r.usable() || r.status == RegionStatus::kPlaneLimit ||
                r.status == RegionStatus::kDegenerate)
        << what << ": " << ToString(r.status);
    if (!r.usable()) continue;
    ++*usable;
    EXPECT_LE(Violation(r, link.seed.p1), 1e-9) << what;
    EXPECT_LE(Violation(r, link.seed.p2), 1e-9) << what;
    check(link, cloud, r, what);
  }
}

// BandPolicy::kHoldAtLink: band points get planes held at the link (clamped).
TEST(RegionsKeepHull, CloudWithinTheShiftBandStillStaysOutside) {
  RegionOptions options;
  options.band = BandPolicy::kHoldAtLink;
  const double shift = options.PlaneShift();
  int clamped_regions = 0, usable = 0, corners_out = 0;
  ForEachBandRegion(options, &usable,
                    [&](const BoxLink& link, const PointCloud& cloud, const Region& r,
                        const std::string& what) {
                      ExpectNoCloudPointInside(r, cloud, what);
                      for (int k = 0; k < 8; ++k) {
                        if (Violation(r, link.seed.keep_points.col(k)) > 1e-9) ++corners_out;
                      }
                      if (r.status == RegionStatus::kClearanceClamped) {
                        ++clamped_regions;
                        EXPECT_GT(r.clamped_planes, 0) << what;
                        EXPECT_LT(r.min_clearance, shift) << what;
                      }
                    });
  EXPECT_EQ(usable, 60);
  RecordProperty("corners_outside", corners_out);
  std::printf("band clouds: %d of %d regions clamped, %d box corners outside the region\n",
              clamped_regions, usable, corners_out);
  EXPECT_GT(clamped_regions, 0);  // the band points did get clamped planes
}

// BandPolicy::kKeepShift (default): the same band clouds, but every region keeps the full
// clearance from every cloud point (so the true surfaces between samples stay outside); the
// planes of band points cut the box instead, and the segment stays inside.
TEST(RegionsKeepHull, KeepShiftKeepsTheFullClearanceInTheBand) {
  RegionOptions options;
  ASSERT_EQ(options.band, BandPolicy::kKeepShift);
  const double shift = options.PlaneShift();
  int usable = 0, cut_regions = 0;
  ForEachBandRegion(options, &usable,
                    [&](const BoxLink& link, const PointCloud& cloud, const Region& r,
                        const std::string& what) {
                      if (r.status == RegionStatus::kOk) {
                        EXPECT_EQ(r.clamped_planes, 0) << what;
                        // Euclidean distance of every point to the region (the hull of its
                        // vertices, Wolfe's minimum-norm point): the max-of-planes violation
                        // can be smaller once redundant planes are gone.
                        LinkSeed hull;
                        hull.p1 = hull.p2 = link.seed.p1;
                        hull.keep_points = r.vertices;
                        hull.keep_radii = Eigen::VectorXd::Zero(r.vertices.cols());
                        for (int k = 0; k < cloud.cols(); ++k) {
                          Eigen::Vector3d n;
                          EXPECT_GE(hull.Separation(cloud.col(k), &n), shift - 1e-7)
                              << what << ": point " << k;
                        }
                      }
                      bool cut = false;
                      for (int k = 0; k < 8; ++k) {
                        cut |= Violation(r, link.seed.keep_points.col(k)) > 1e-9;
                      }
                      cut_regions += cut ? 1 : 0;
                    });
  EXPECT_EQ(usable, 60);
  EXPECT_GT(cut_regions, 0);  // the band points did cut boxes
}

// A thin box link along x (half extents 0.2 × 0.03 × 0.03) and one cloud point beside it.
Region ThinBoxWithPoint(const Eigen::Vector3d& point, LinkSeed* seed_out,
                        BandPolicy band = BandPolicy::kHoldAtLink) {
  LinkSeed s;
  s.p1 = Eigen::Vector3d(0, 0, 0);
  s.p2 = Eigen::Vector3d(0.4, 0, 0);
  s.keep_points.resize(3, 8);
  for (int k = 0; k < 8; ++k) {
    s.keep_points.col(k) =
        Eigen::Vector3d((k & 1) ? 0.4 : 0.0, (k & 2) ? 0.03 : -0.03, (k & 4) ? 0.03 : -0.03);
  }
  s.keep_radii = Eigen::VectorXd::Zero(8);
  PointCloud cloud(3, 1);
  cloud.col(0) = point;
  *seed_out = s;
  RegionOptions options;  // shift 0.05/√2 ≈ 0.0354
  options.band = band;
  return BuildRegion(KdTreeCloud(cloud), s, options);
}

TEST(RegionsKeepHull, PointInTheShiftBandHoldsThePlaneJustOutsideTheBox) {
  // 0.02 outside the box face, 0.05 from the segment (> shift): the plane is held at the face.
  const Eigen::Vector3d x(0.2, 0.05, 0.0);
  LinkSeed s;
  const Region r = ThinBoxWithPoint(x, &s);
  ASSERT_EQ(r.status, RegionStatus::kClearanceClamped) << r.message;
  EXPECT_EQ(r.clamped_planes, 1);
  EXPECT_GT(Violation(r, x), 0.0);
  EXPECT_NEAR(Violation(r, x), 0.02, 1e-5);  // the plane lies on the face y = 0.03 (+ tol)
  for (int k = 0; k < 8; ++k) EXPECT_LE(Violation(r, s.keep_points.col(k)), 1e-9) << k;
  // 0.05 outside the face (> shift): a shifted plane, not clamped.
  const Eigen::Vector3d far(0.2, 0.08, 0.0);
  const Region f = ThinBoxWithPoint(far, &s);
  ASSERT_EQ(f.status, RegionStatus::kOk) << f.message;
  EXPECT_NEAR(Violation(f, far), RegionOptions{}.PlaneShift(), 1e-9);
  for (int k = 0; k < 8; ++k) EXPECT_LE(Violation(f, s.keep_points.col(k)), 1e-9) << k;
}

TEST(RegionsKeepHull, KeepShiftPutsTheBandPlaneAtTheShiftFromThePoint) {
  // 0.02 outside the box face, 0.05 from the segment: the plane keeps the shift from the point
  // (cutting the box by 0.0154) and the segment stays inside.
  const Eigen::Vector3d x(0.2, 0.05, 0.0);
  LinkSeed s;
  const Region r = ThinBoxWithPoint(x, &s, BandPolicy::kKeepShift);
  ASSERT_EQ(r.status, RegionStatus::kOk) << r.message;
  EXPECT_EQ(r.clamped_planes, 0);
  EXPECT_NEAR(Violation(r, x), RegionOptions{}.PlaneShift(), 1e-9);
  EXPECT_NEAR(r.min_clearance, RegionOptions{}.PlaneShift(), 1e-12);
  double worst = 0.0;
  for (int k = 0; k < 8; ++k) worst = std::max(worst, Violation(r, s.keep_points.col(k)));
  EXPECT_NEAR(worst, RegionOptions{}.PlaneShift() - 0.02, 1e-6);
  EXPECT_LE(Violation(r, s.p1), 1e-9);
  EXPECT_LE(Violation(r, s.p2), 1e-9);
}

TEST(RegionsKeepHull, BandPolicyNamesParse) {
  EXPECT_EQ(ParseBandPolicy("keep_shift"), BandPolicy::kKeepShift);
  EXPECT_EQ(ParseBandPolicy("hold_at_link"), BandPolicy::kHoldAtLink);
  EXPECT_STREQ(ToString(BandPolicy::kHoldAtLink), "hold_at_link");
  try {
    ParseBandPolicy("clamp");
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("keep_shift, hold_at_link"), std::string::npos);
  }
}

// Fails at the time of writing: a point within PlaneShift() of the *segment* (here 0.002 outside
// the box face, 0.032 from the segment) skips the keep-hull logic, and the fallback plane is
// clamped to the segment, cutting the box (corners at y = 0.03 end up outside the region).
TEST(RegionsKeepHull, PointWithinTheShiftOfTheSegmentStillKeepsTheBox) {
  const Eigen::Vector3d x(0.2, 0.032, 0.0);
  LinkSeed s;
  const Region r = ThinBoxWithPoint(x, &s);
  ASSERT_TRUE(r.usable()) << r.message;
  EXPECT_GT(Violation(r, x), 0.0);
  for (int k = 0; k < 8; ++k) EXPECT_LE(Violation(r, s.keep_points.col(k)), 1e-9) << k;
}

}  // namespace
}  // namespace spatialchain
