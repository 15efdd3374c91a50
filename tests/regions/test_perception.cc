// Perception: box surface sampling, cropping, the k-d tree, PCD / XYZ files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/obstacle_box.h"
#include "spatialchain/regions/point_cloud.h"
#include "spatialchain/regions/point_cloud_io.h"

namespace spatialchain {
namespace {

std::string TempPath(const std::string& name) {
  return std::string(SC_BINARY_DIR) + "/sc_regions_test_" + name;
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

PointCloud RandomCloud(std::mt19937* rng, int n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  PointCloud c(3, n);
  for (int i = 0; i < n; ++i) c.col(i) = Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
  return c;
}

// Random point on the surface of the box (uniform over the faces' area).
Eigen::Vector3d RandomSurfacePoint(std::mt19937* rng, const ObstacleBox& box) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d& h = box.half_extents;
  const double area[3] = {h.y() * h.z(), h.x() * h.z(), h.x() * h.y()};
  std::uniform_real_distribution<double> pick(0.0, area[0] + area[1] + area[2]);
  const double a = pick(*rng);
  const int axis = a < area[0] ? 0 : (a < area[0] + area[1] ? 1 : 2);
  Eigen::Vector3d local(u(*rng) * h.x(), u(*rng) * h.y(), u(*rng) * h.z());
  local[axis] = (u(*rng) < 0.0 ? -1.0 : 1.0) * h[axis];
  return box.center + box.Rotation() * local;
}

TEST(SampleBoxSurface, CubeCountSurfaceAndUniqueness) {
  ObstacleBox box;
  box.center = Eigen::Vector3d(1.0, -2.0, 0.5);
  box.half_extents = Eigen::Vector3d::Constant(0.1);
  box.yaw = 0.3;
  PointCloud cloud(3, 0);
  SampleBoxSurface(box, 0.05, &cloud);
  // 0.2 m at 0.05 m: 4 intervals, 5 nodes per edge, 5³ − 3³ surface nodes.
  ASSERT_EQ(cloud.cols(), 98);
  std::set<std::tuple<long, long, long>> seen;
  const Eigen::Matrix3d R = box.Rotation();
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    const Eigen::Vector3d local = R.transpose() * (cloud.col(i) - box.center);
    EXPECT_LE((local.cwiseAbs() - box.half_extents).maxCoeff(), 1e-12);
    EXPECT_NEAR((local.cwiseAbs() - box.half_extents).maxCoeff(), 0.0, 1e-12) << "not on a face";
    seen.insert(
        {std::lround(local.x() * 1e6), std::lround(local.y() * 1e6), std::lround(local.z() * 1e6)});
  }
  EXPECT_EQ(seen.size(), 98u) << "duplicate samples";
}

TEST(SampleBoxSurface, EverySurfacePointWithinCoveringRadius) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ObstacleBox box;
    box.center = Eigen::Vector3d(u(rng), u(rng), u(rng));
    box.half_extents =
        Eigen::Vector3d(0.02 + 0.3 * u(rng), 0.02 + 0.3 * u(rng), 0.02 + 0.3 * u(rng));
    box.yaw = 6.0 * u(rng);
    const double r = 0.02 + 0.08 * u(rng);
    const PointCloud cloud = SampleBoxSurfaces({box}, r);
    const KdTreeCloud tree(cloud);
    double worst = 0.0;
    std::vector<int> idx;
    std::vector<double> d2;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d x = RandomSurfacePoint(&rng, box);
      tree.Nearest(x, 1, &idx, &d2);
      worst = std::max(worst, std::sqrt(d2[0]));
    }
    EXPECT_LE(worst, SurfaceCoveringRadius(r) + 1e-12) << "trial " << trial;
    // Neighbouring samples along a face are no farther apart than the resolution.
    for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
      tree.Nearest(cloud.col(i), 2, &idx, &d2);
      EXPECT_LE(std::sqrt(d2[1]), r + 1e-12);
    }
  }
}

TEST(SampleBoxSurface, FlatBoxAndInvalidInput) {
  ObstacleBox plate;
  plate.half_extents = Eigen::Vector3d(0.1, 0.1, 0.0);
  const PointCloud cloud = SampleBoxSurfaces({plate}, 0.05);
  EXPECT_EQ(cloud.cols(), 25);
  EXPECT_DOUBLE_EQ(cloud.row(2).cwiseAbs().maxCoeff(), 0.0);
  PointCloud out(3, 0);
  EXPECT_THROW(SampleBoxSurface(plate, 0.0, &out), std::invalid_argument);
  ObstacleBox bad;
  bad.half_extents.x() = -1.0;
  EXPECT_THROW(SampleBoxSurface(bad, 0.05, &out), std::invalid_argument);
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("half_extents"), std::string::npos);
}

TEST(PointCloud, CropToSphereMatchesBruteForce) {
  std::mt19937 rng(1);
  const PointCloud cloud = RandomCloud(&rng, 500, -2.0, 2.0);
  const Eigen::Vector3d c(0.3, -0.2, 0.1);
  const PointCloud crop = CropToSphere(cloud, c, 1.2);
  int expected = 0;
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) expected += (cloud.col(i) - c).norm() <= 1.2;
  ASSERT_EQ(crop.cols(), expected);
  for (Eigen::Index i = 0; i < crop.cols(); ++i) EXPECT_LE((crop.col(i) - c).norm(), 1.2);
  // Inclusive boundary.
  PointCloud on(3, 1);
  on.col(0) = c + Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_EQ(CropToSphere(on, c, 1.0).cols(), 1);
  EXPECT_THROW(CropToSphere(cloud, c, -1.0), std::invalid_argument);
}

TEST(KdTreeCloud, QueriesMatchBruteForce) {
  std::mt19937 rng(3);
  PointCloud cloud = RandomCloud(&rng, 800, -1.0, 1.0);
  cloud.col(10) = cloud.col(20);  // a duplicate: ties resolved by index
  const KdTreeCloud tree(cloud);
  ASSERT_EQ(tree.size(), 800);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  std::vector<int> idx;
  std::vector<double> d2;
  for (int q = 0; q < 50; ++q) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    std::vector<std::pair<double, int>> all;
    for (int i = 0; i < 800; ++i) all.emplace_back((cloud.col(i) - x).squaredNorm(), i);
    std::sort(all.begin(), all.end());
    ASSERT_EQ(tree.Nearest(x, 7, &idx, &d2), 7);
    for (int k = 0; k < 7; ++k) {
      EXPECT_EQ(idx[k], all[k].second);
      EXPECT_DOUBLE_EQ(d2[k], all[k].first);
    }
    const double r = 0.4;
    tree.RadiusSearch(x, r, &idx, &d2);
    std::vector<int> expect;
    for (const auto& a : all) {
      if (a.first <= r * r) expect.push_back(a.second);
    }
    EXPECT_EQ(idx, expect);
    // Oriented box.
    const Eigen::Matrix3d axes =
        Eigen::AngleAxisd(u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
            .toRotationMatrix();
    const Eigen::Vector3d half(0.5, 0.3, 0.2);
    tree.PointsInBox(x, axes, half, &idx);
    expect.clear();
    for (int i = 0; i < 800; ++i) {
      const Eigen::Vector3d l = axes.transpose() * (cloud.col(i) - x);
      if ((l.cwiseAbs().array() <= half.array()).all()) expect.push_back(i);
    }
    EXPECT_EQ(idx, expect);
    const Eigen::AlignedBox3d aabb(x - half, x + half);
    tree.PointsInAlignedBox(aabb, &idx);
    expect.clear();
    for (int i = 0; i < 800; ++i) {
      if (aabb.contains(cloud.col(i))) expect.push_back(i);
    }
    EXPECT_EQ(idx, expect);
  }
  tree.Nearest(cloud.col(20), 2, &idx, &d2);
  EXPECT_EQ(idx[0], 10);
  EXPECT_EQ(idx[1], 20);
}

TEST(KdTreeCloud, EmptyRebuildAndInvalid) {
  KdTreeCloud tree;
  std::vector<int> idx;
  EXPECT_EQ(tree.Nearest(Eigen::Vector3d::Zero(), 3, &idx), 0);
  tree.RadiusSearch(Eigen::Vector3d::Zero(), 1.0, &idx);
  EXPECT_TRUE(idx.empty());
  tree.PointsInBox(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Ones(),
                   &idx);
  EXPECT_TRUE(idx.empty());
  PointCloud one(3, 1);
  one.col(0) = Eigen::Vector3d(0.1, 0.2, 0.3);
  tree.Rebuild(one);
  EXPECT_EQ(tree.Nearest(Eigen::Vector3d::Zero(), 3, &idx), 1);
  one(0, 0) = std::nan("");
  EXPECT_THROW(tree.Rebuild(one), std::invalid_argument);
}

TEST(PointCloudIo, PcdAndXyzRoundTripsAreExact) {
  std::mt19937 rng(5);
  const PointCloud cloud = RandomCloud(&rng, 257, -3.0, 3.0);
  for (PcdEncoding enc : {PcdEncoding::kAscii, PcdEncoding::kBinary}) {
    const std::string path = TempPath(enc == PcdEncoding::kAscii ? "a.pcd" : "b.pcd");
    WritePcd(path, cloud, enc);
    const PointCloud back = ReadPointCloud(path);
    ASSERT_EQ(back.cols(), cloud.cols());
    EXPECT_TRUE((back.array() == cloud.array()).all());
    std::remove(path.c_str());
  }
  const std::string path = TempPath("c.xyz");
  WriteXyz(path, cloud);
  const PointCloud back = ReadPointCloud(path);
  ASSERT_EQ(back.cols(), cloud.cols());
  EXPECT_TRUE((back.array() == cloud.array()).all());
  std::remove(path.c_str());
  // Empty clouds too.
  WritePcd(TempPath("e.pcd"), PointCloud(3, 0));
  EXPECT_EQ(ReadPcd(TempPath("e.pcd")).cols(), 0);
  std::remove(TempPath("e.pcd").c_str());
}

TEST(PointCloudIo, PcdWithExtraFieldsFloatBinaryAndNaN) {
  // ASCII, rgb before x, NaN point dropped.
  const std::string a = TempPath("extra_a.pcd");
  WriteText(a,
            "# comment\nVERSION .7\nFIELDS rgb x y z\nSIZE 4 4 4 4\nTYPE F F F F\n"
            "COUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
            "4.2e6 1 2 3\n0 nan nan nan\n1 -1.5 0.25 7\n");
  PointCloud c = ReadPcd(a);
  ASSERT_EQ(c.cols(), 2);
  EXPECT_EQ(c.col(0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(c.col(1), Eigen::Vector3d(-1.5, 0.25, 7));
  std::remove(a.c_str());
  // Binary with float x y z, a 2-count uint8 field in between and organised 2×1.
  const std::string b = TempPath("extra_b.pcd");
  {
    std::ofstream out(b, std::ios::binary);
    out << "VERSION 0.7\nFIELDS x label y z\nSIZE 4 1 4 4\nTYPE F U F F\nCOUNT 1 2 1 1\n"
           "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n";
    const float p[2][3] = {{0.5f, -1.25f, 2.0f}, {3.0f, 4.0f, -5.5f}};
    for (const auto& q : p) {
      const unsigned char label[2] = {7, 9};
      out.write(reinterpret_cast<const char*>(&q[0]), 4);
      out.write(reinterpret_cast<const char*>(label), 2);
      out.write(reinterpret_cast<const char*>(&q[1]), 4);
      out.write(reinterpret_cast<const char*>(&q[2]), 4);
    }
  }
  c = ReadPcd(b);
  ASSERT_EQ(c.cols(), 2);
  EXPECT_EQ(c.col(0), Eigen::Vector3d(0.5, -1.25, 2.0));
  EXPECT_EQ(c.col(1), Eigen::Vector3d(3.0, 4.0, -5.5));
  std::remove(b.c_str());
}

// Runs the reader on `text` and returns the error message ("" when it did not throw).
std::string ReadError(const std::string& name, const std::string& text, bool pcd = true) {
  const std::string path = TempPath(name);
  WriteText(path, text);
  std::string message;
  try {
    if (pcd) {
      ReadPcd(path);
    } else {
      ReadXyz(path);
    }
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  std::remove(path.c_str());
  return message;
}

TEST(PointCloudIo, MalformedFilesGiveErrorsNamingFileAndLine) {
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  std::string e = ReadError("m1.pcd", "VERSION 0.7\nFIELDS x y\nPOINTS 1\nDATA ascii\n1 2\n");
  EXPECT_NE(e.find("m1.pcd:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("x, y and z"), std::string::npos) << e;
  e = ReadError("m2.pcd", head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n1 2 x\n");
  EXPECT_NE(e.find("m2.pcd:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("'x'"), std::string::npos) << e;
  e = ReadError("m3.pcd", head + "POINTS 3\nDATA ascii\n1 2 3\n");
  EXPECT_NE(e.find("expected 3 points"), std::string::npos) << e;
  e = ReadError("m4.pcd", head + "POINTS 1\nDATA ascii\n1 2 3 4\n");
  EXPECT_NE(e.find("m4.pcd:8:"), std::string::npos) << e;
  e = ReadError("m5.pcd", head + "POINTS 2\nDATA binary\n" + std::string(12, '\0'));
  EXPECT_NE(e.find("24 bytes"), std::string::npos) << e;
  e = ReadError("m6.pcd", head + "POINTS 2\nDATA binary_compressed\n");
  EXPECT_NE(e.find("m6.pcd:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("unsupported"), std::string::npos) << e;
  e = ReadError("m7.pcd", head + "POINTS 1\n");
  EXPECT_NE(e.find("missing DATA"), std::string::npos) << e;
  e = ReadError("m8.pcd",
                "FIELDS x y z\nSIZE 4 4 4\nTYPE I F F\nPOINTS 1\nDATA binary\nxxxxyyyyzzzz");
  EXPECT_NE(e.find("TYPE F"), std::string::npos) << e;
  e = ReadError("m9.pcd", head + "WIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n");
  EXPECT_NE(e.find("WIDTH"), std::string::npos) << e;
  e = ReadError("m10.pcd", head + "BOGUS 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_NE(e.find("m10.pcd:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("BOGUS"), std::string::npos) << e;

  e = ReadError("x1.xyz", "# header\n1 2 3\n\n4 5\n", false);
  EXPECT_NE(e.find("x1.xyz:4:"), std::string::npos) << e;
  e = ReadError("x2.xyz", "1 2 3 # fine\n1 two 3\n", false);
  EXPECT_NE(e.find("x2.xyz:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("'two'"), std::string::npos) << e;
  try {
    ReadPointCloud(TempPath("does_not_exist.pcd"));
    ADD_FAILURE() << "no error for a missing file";
  } catch (const std::runtime_error& ex) {
    EXPECT_NE(std::string(ex.what()).find("does_not_exist.pcd"), std::string::npos);
  }
}

TEST(PointCloudIo, XyzCommentsAndExtraColumns) {
  const std::string path = TempPath("ok.xyz");
  WriteText(path, "# x y z r g b\n\n1 2 3 255 0 0\n  -4.5\t5e-1 6 # trailing\n");
  const PointCloud c = ReadXyz(path);
  ASSERT_EQ(c.cols(), 2);
  EXPECT_EQ(c.col(0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(c.col(1), Eigen::Vector3d(-4.5, 0.5, 6));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace spatialchain
