// Hostile cloud files (issue 18): headers claiming more points than the caps or the data allow
// are errors naming the file and line before anything big is allocated; non-finite points are
// counted, not silently dropped.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "spatialchain/regions/limits.h"
#include "spatialchain/regions/point_cloud_io.h"

namespace spatialchain {
namespace {

std::string TempPath(const std::string& name) {
  return std::string(SC_BINARY_DIR) + "/cloud_limits_" + name;
}

// Writes `text` to a temporary `name`, reads it as PCD, returns the error ("" if none) and
// the seconds the read took.
std::string PcdError(const std::string& name, const std::string& text, double* seconds) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << text;
  std::string message;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    ReadPcd(path);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::remove(path.c_str());
  return message;
}

const std::string kHead = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

TEST(CloudLimits, HugeHeadersAreRejectedBeforeAllocating) {
  struct Case {
    std::string name, text, expect;
  };
  const Case cases[] = {
      {"points.pcd", kHead + "POINTS 1000000000000\nDATA ascii\n1 2 3\n",
       "points.pcd:5: expected POINTS <= 10000000 (kMaxCloudPoints)"},
      {"product.pcd", kHead + "WIDTH 9000000\nHEIGHT 9000000\nDATA binary\n",
       "WIDTH × HEIGHT = 81000000000000 points, more than kMaxCloudPoints"},
      {"ascii.pcd", kHead + "POINTS 5000000\nDATA ascii\n1 2 3\n",
       "expected 5000000 points (POINTS), but the 6 bytes after DATA cannot hold them"},
      {"binary.pcd", kHead + "POINTS 5000000\nDATA binary\n123456789012",
       "expected 60000000 bytes of binary data (5000000 points × 12 bytes), got 12"},
      {"size.pcd",
       "FIELDS x y z w\nSIZE 4 4 4 1000000000000\nTYPE F F F U\nPOINTS 1\nDATA binary\n",
       "expected SIZE 1, 2, 4 or 8 bytes, got 1000000000000"},
      {"count.pcd", kHead + "COUNT 1 1 1000000000000\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "expected COUNT <= 4096 (kMaxPcdFieldCount)"},
  };
  for (const Case& c : cases) {
    double seconds = 0.0;
    const std::string e = PcdError(c.name, c.text, &seconds);
    EXPECT_NE(e.find(c.name), std::string::npos) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.name << ": " << e;
    EXPECT_LT(seconds, 0.5) << c.name;
  }
}

TEST(CloudLimits, DevicesAreNotReadAsFiles) {
  for (const char* path : {"/dev/zero", "/dev/null"}) {
    std::string message;
    try {
      ReadPointCloud(path);
    } catch (const std::runtime_error& e) {
      message = e.what();
    }
    EXPECT_EQ(message, std::string(path) + ": not a regular file");
  }
}

TEST(CloudLimits, NonFinitePointsAreCounted) {
  // ASCII: a NaN and an inf row among four.
  const std::string a = TempPath("nan_a.pcd");
  std::ofstream(a) << kHead << "POINTS 4\nDATA ascii\n0 0 0\nnan 1 1\n1 inf 2\n3 4 5\n";
  CloudReadInfo info;
  PointCloud c = ReadPointCloud(a, &info);
  EXPECT_EQ(c.cols(), 2);
  EXPECT_EQ(info.points_in_file, 4);
  EXPECT_EQ(info.non_finite_dropped, 2);
  EXPECT_EQ(c(2, 1), 5.0);
  std::remove(a.c_str());
  // Binary floats: one NaN of three.
  const std::string b = TempPath("nan_b.pcd");
  {
    std::ofstream out(b, std::ios::binary);
    out << kHead << "WIDTH 3\nHEIGHT 1\nDATA binary\n";
    const float v[9] = {1, 2, 3, std::numeric_limits<float>::quiet_NaN(), 0, 0, 4, 5, 6};
    out.write(reinterpret_cast<const char*>(v), sizeof(v));
  }
  info = CloudReadInfo{};
  c = ReadPcd(b, &info);
  EXPECT_EQ(c.cols(), 2);
  EXPECT_EQ(info.points_in_file, 3);
  EXPECT_EQ(info.non_finite_dropped, 1);
  std::remove(b.c_str());
  // XYZ refuses non-finite values; a clean file reports its count and nothing dropped.
  const std::string x = TempPath("ok.xyz");
  std::ofstream(x) << "0 0 0\n1 2 3\n";
  info = CloudReadInfo{7, 7};
  EXPECT_EQ(ReadPointCloud(x, &info).cols(), 2);
  EXPECT_EQ(info.points_in_file, 2);
  EXPECT_EQ(info.non_finite_dropped, 0);
  std::remove(x.c_str());
}

}  // namespace
}  // namespace spatialchain
