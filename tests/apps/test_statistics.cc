// Quantile (apps/statistics.h): interpolation between order statistics, bad values dropped.
#include <cmath>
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
