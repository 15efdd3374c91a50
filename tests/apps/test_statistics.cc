// Quantile (apps/statistics.h): interpolation between order statistics, bad values dropped.
#include <cmath>
#include <stdexcept>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "spatialchain/sim/statistics.h"

namespace spatialchain {
namespace {

TEST(Quantile, InterpolatesBetweenOrderStatistics) {
  const std::vector<double> v = {4.0, 1.0, 3.0, 2.0};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.99), 3.97);
  EXPECT_DOUBLE_EQ(Quantile({7.0}, 0.9), 7.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 2.0), 4.0);  // clamped to [0, 1]
}

TEST(Quantile, DropsNonFiniteValuesAndRefusesANanLevel) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(Quantile({nan, 3.0, inf, 1.0, -inf}, 0.5), 2.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
  EXPECT_TRUE(std::isnan(Quantile({nan}, 0.5)));
  EXPECT_TRUE(std::isnan(Quantile({1.0, 2.0}, nan)));
}

}  // namespace
}  // namespace spatialchain

// The shared intervals and paired tests (sc_statistics) against values computed by hand.
namespace spatialchain {
namespace {

TEST(Wilson, EightOfTenAndTheEdges) {
  const Interval w = WilsonInterval(8, 10);
  EXPECT_NEAR(w.lo, 0.4902, 5e-5);
  EXPECT_NEAR(w.hi, 0.9433, 5e-5);
  const Interval all = WilsonInterval(20, 20);
  EXPECT_NEAR(all.lo, 0.8389, 5e-5);  // 1 / (1 + z²/n)
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  EXPECT_DOUBLE_EQ(WilsonInterval(0, 0).lo, 0.0);
  EXPECT_DOUBLE_EQ(WilsonInterval(0, 0).hi, 1.0);
  EXPECT_THROW(WilsonInterval(3, 2), std::invalid_argument);
}

TEST(McNemar, ExactTwoSidedBinomialTail) {
  EXPECT_NEAR(McNemarExactP(1, 9), 0.021484375, 1e-12);  // 2 · 11 / 1024
  EXPECT_NEAR(McNemarExactP(9, 1), 0.021484375, 1e-12);
  EXPECT_NEAR(McNemarExactP(0, 5), 0.0625, 1e-12);       // 2 / 32
  EXPECT_DOUBLE_EQ(McNemarExactP(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(McNemarExactP(4, 4), 1.0);            // capped at 1
  EXPECT_NEAR(McNemarExactP(3, 7), 0.34375, 1e-12);      // 2 · 176 / 1024
  // Large counts stay finite and small: 10 against 90 of 100.
  EXPECT_LT(McNemarExactP(10, 90), 1e-15);
  EXPECT_GT(McNemarExactP(10, 90), 0.0);
  EXPECT_THROW(McNemarExactP(-1, 2), std::invalid_argument);
}

TEST(PairedDifference, MeanAndStudentTIntervalOverCompletePairs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Differences 1, 2, 3 (the NaN pair is left out): mean 2, s = 1, t(2) = 4.303.
  const MeanCi d = PairedDifference({1.0, 2.0, 3.0, nan}, {2.0, 4.0, 6.0, 9.0});
  EXPECT_EQ(d.n, 3);
  EXPECT_DOUBLE_EQ(d.mean, 2.0);
  EXPECT_NEAR(d.ci.lo, 2.0 - 4.303 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(d.ci.hi, 2.0 + 4.303 / std::sqrt(3.0), 1e-12);
  EXPECT_THROW(PairedDifference({1.0}, {1.0, 2.0}), std::invalid_argument);
  const MeanCi none = MeanWithInterval({nan});
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.mean));
  const MeanCi one = MeanWithInterval({4.0});
  EXPECT_DOUBLE_EQ(one.ci.lo, 4.0);
  EXPECT_NEAR(StudentT975(40), 2.0211, 1e-3);
}

}  // namespace
}  // namespace spatialchain
