// replay.json: round trip, the size budget, region deduplication, validation; base64; intervals.
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "base64.h"
#include "common/error_of.h"
#include "report_fixture.h"
#include "spatialchain/report/intervals.h"
#include "spatialchain/report/replay.h"

namespace spatialchain::report {
namespace {

double Dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

TEST(Base64, RoundTripsRandomBytesOfEveryLengthRemainder) {
  std::mt19937 rng(3);
  for (int n : {0, 1, 2, 3, 4, 5, 97, 1000}) {
    std::string bytes(n, '\0');
    for (char& c : bytes) c = static_cast<char>(rng() & 255);
    const std::string text = Base64Encode(bytes);
    EXPECT_EQ(text.size() % 4, 0u);
    EXPECT_EQ(Base64Decode(text), bytes) << n;
  }
  EXPECT_EQ(Base64Encode("Man"), "TWFu");
  EXPECT_EQ(Base64Encode("Ma"), "TWE=");
  EXPECT_THROW(Base64Decode("TW=u"), std::invalid_argument);
  EXPECT_THROW(Base64Decode("TWF"), std::invalid_argument);
}

TEST(Replay, RoundTripKeepsPosesExactlyAndCloudAndRegionsOnTheGrid) {
  testing::FixtureOptions fo;
  fo.ticks = 60;
  fo.cloud_points = 300;
  const ReplayData d = testing::MakeReplay(fo);
  ReplayOptions o;
  o.max_cloud_points = 100;
  ReplayStats st;
  const ReplayData back = DecodeReplay(EncodeReplay(d, o, &st), nullptr);
  ASSERT_EQ(back.frames.size(), d.frames.size());
  ASSERT_EQ(back.links.size(), d.links.size());
  EXPECT_EQ(back.obstacles.size(), d.obstacles.size());
  EXPECT_EQ(back.links[4].shapes[1].vertices, d.links[4].shapes[1].vertices);
  EXPECT_EQ(st.region_stride, 1);
  EXPECT_EQ(st.cloud_bound, 100);
  const double half_cell = 0.5 * st.quantum * std::sqrt(3.0) + 1e-9;
  int region_frames = 0;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    const ReplayFrame &a = d.frames[i], &b = back.frames[i];
    EXPECT_NEAR(a.t, b.t, 1e-6);
    for (std::size_t l = 0; l < a.link_poses.size(); ++l) {
      EXPECT_LT(Dist(a.link_poses[l].p, b.link_poses[l].p), 1e-5);
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(a.link_poses[l].q[k], b.link_poses[l].q[k], 1e-6);
    }
    EXPECT_NEAR(a.clearance, b.clearance, 1e-6);
    EXPECT_EQ(a.closest_link, b.closest_link);
    EXPECT_EQ(a.closest_obstacle, b.closest_obstacle);
    // The subsample: every 3rd of 300 (uniform), each within half a grid cell.
    ASSERT_EQ(b.cloud.size(), std::min<std::size_t>(a.cloud.size(), 100));
    for (std::size_t j = 0; j < b.cloud.size(); ++j) {
      EXPECT_LT(Dist(a.cloud[j * a.cloud.size() / b.cloud.size()], b.cloud[j]), half_cell);
    }
    if (b.regions.empty()) continue;
    ++region_frames;
    for (std::size_t l = 0; l < b.regions.size(); ++l) {
      ASSERT_EQ(b.regions[l].vertices.size(), a.regions[l].vertices.size());
      for (std::size_t v = 0; v < a.regions[l].vertices.size(); ++v) {
        EXPECT_LT(Dist(a.regions[l].vertices[v], b.regions[l].vertices[v]), half_cell);
      }
      EXPECT_EQ(b.regions[l].faces.size(), 2 * a.regions[l].faces.size());  // quads → 2 triangles
    }
  }
  EXPECT_EQ(region_frames, st.region_frames);
  EXPECT_GT(region_frames, 50);  // the fixture's regions change nearly every tick
}

TEST(Replay, UnchangedRegionsAreStoredOnce) {
  testing::FixtureOptions fo;
  fo.ticks = 30;
  ReplayData d = testing::MakeReplay(fo);
  for (auto& f : d.frames) f.regions = d.frames[0].regions;
  ReplayStats st;
  const ReplayData back = DecodeReplay(EncodeReplay(d, {}, &st));
  EXPECT_EQ(st.region_frames, 1);
  EXPECT_FALSE(back.frames[0].regions.empty());
  EXPECT_TRUE(back.frames[1].regions.empty());
}

// A 120 s run at 20 Hz with a dense cloud and regions every tick stays within 20 MB; a tight
// budget makes the regions sparser and the cloud smaller, and is met.
TEST(Replay, StaysWithinTheByteBudget) {
  testing::FixtureOptions fo;
  fo.ticks = 2400;
  fo.cloud_points = 600;
  const ReplayData d = testing::MakeReplay(fo);
  ReplayStats st;
  const std::string text = EncodeReplay(d, {}, &st);
  EXPECT_LE(text.size(), 20u << 20);
  EXPECT_EQ(st.bytes, text.size());
  ReplayOptions tight;
  tight.max_bytes = 3u << 20;
  ReplayStats ts;
  const std::string small = EncodeReplay(d, tight, &ts);
  EXPECT_LE(small.size(), tight.max_bytes);
  EXPECT_GT(ts.region_stride, 1);
  EXPECT_LT(ts.cloud_bound, tight.max_cloud_points);
  ReplayStats read;
  const ReplayData back = DecodeReplay(small, &read);
  EXPECT_EQ(read.region_stride, ts.region_stride);
  EXPECT_EQ(read.region_frames, ts.region_frames);
  for (std::size_t i = 1; i < back.frames.size(); ++i) {
    EXPECT_LE(back.frames[i].cloud.size(), static_cast<std::size_t>(ts.cloud_bound));
  }
  ReplayOptions impossible;
  impossible.max_bytes = 4096;
  EXPECT_THROW(EncodeReplay(d, impossible), std::runtime_error);
}

TEST(Replay, RejectsInconsistentData) {
  testing::FixtureOptions fo;
  fo.ticks = 5;
  ReplayData d = testing::MakeReplay(fo);
  ReplayData missing = d;
  missing.frames[3].link_poses.pop_back();
  EXPECT_NE(testing_util::ErrorOf([&] {
              EncodeReplay(missing);
            }).find("frame 3: expected 5 link poses, got 4"),
            std::string::npos);
  ReplayData bad_face = d;
  bad_face.frames[2].regions[1].faces[0][0] = 8;
  EXPECT_NE(
      testing_util::ErrorOf([&] { EncodeReplay(bad_face); }).find("index 8 out of range [0, 8)"),
      std::string::npos);
  ReplayData bad_closest = d;
  bad_closest.frames[0].closest_obstacle = 99;
  EXPECT_THROW(EncodeReplay(bad_closest), std::invalid_argument);
  ReplayOptions o;
  o.region_every = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("region_every"), std::string::npos);
  EXPECT_THROW(EncodeReplay(d, o), std::invalid_argument);
  EXPECT_THROW(DecodeReplay("{\"format\": \"other\"}"), std::invalid_argument);
  EXPECT_THROW(DecodeReplay("not json"), std::invalid_argument);
}

TEST(Intervals, WilsonMatchesTheFormulaAndKnownValues) {
  const Interval a = WilsonInterval(9, 10);
  EXPECT_NEAR(a.lo, 0.5958, 1e-4);
  EXPECT_NEAR(a.hi, 0.9821, 1e-4);
  const Interval all = WilsonInterval(20, 20);
  EXPECT_NEAR(all.hi, 1.0, 1e-12);
  EXPECT_NEAR(all.lo, 0.8389, 1e-4);
  const Interval none = WilsonInterval(0, 0);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_EQ(none.hi, 1.0);
  EXPECT_THROW(WilsonInterval(3, 2), std::invalid_argument);
}

TEST(Intervals, MeanIntervalIsStudentT) {
  const Interval m = MeanInterval({1.0, 2.0, 3.0, 4.0, NAN});
  // mean 2.5, s = 1.29099, se = 0.645497, t(3) = 3.182
  EXPECT_NEAR(m.lo, 2.5 - 3.182 * 0.645497, 1e-5);
  EXPECT_NEAR(m.hi, 2.5 + 3.182 * 0.645497, 1e-5);
  EXPECT_TRUE(std::isnan(MeanInterval({1.0}).lo) == false);
  EXPECT_TRUE(std::isnan(MeanInterval({}).lo));
  EXPECT_NEAR(StudentT975(1000), 1.9623, 1e-3);
  EXPECT_NEAR(StudentT975(40), 2.0211, 1e-3);
  EXPECT_NEAR(QuantileOf({3.0, 1.0, 2.0, NAN}, 0.5), 2.0, 1e-12);
  EXPECT_NEAR(QuantileOf({1.0, 2.0}, 0.25), 1.25, 1e-12);
}

}  // namespace
}  // namespace spatialchain::report
