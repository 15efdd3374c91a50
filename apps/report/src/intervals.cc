#include "spatialchain/report/intervals.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spatialchain::report {

Interval WilsonInterval(int successes, int n, double z) {
  if (n < 0 || successes < 0 || successes > n) {
    throw std::invalid_argument("WilsonInterval: expected 0 <= successes <= n, got " +
                                std::to_string(successes) + " of " + std::to_string(n));
  }
  if (n == 0) return {0.0, 1.0};
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double StudentT975(int dof) {
  if (dof < 1)
    throw std::invalid_argument("StudentT975: dof must be >= 1, got " + std::to_string(dof));
  static const double kTable[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                    2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                    2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                    2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof <= 30) return kTable[dof - 1];
  // Cornish-Fisher expansion about the normal quantile; < 1e-3 off for dof > 30.
  const double z = 1.959963984540054, g1 = (z * z * z + z) / 4.0,
               g2 = (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / 96.0;
  return z + g1 / dof + g2 / (static_cast<double>(dof) * dof);
}

Interval MeanInterval(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  if (v.size() < 2) {
    const double m = v.empty() ? NAN : v[0];
    return {v.empty() ? NAN : m, v.empty() ? NAN : m};
  }
  double mean = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double se = std::sqrt(ss / (v.size() - 1) / v.size());
  const double h = StudentT975(static_cast<int>(v.size()) - 1) * se;
  return {mean - h, mean + h};
}

double QuantileOf(std::vector<double> values, double q) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double x) { return !std::isfinite(x); }),
      values.end());
  if (values.empty()) return NAN;
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(q, 0.0, 1.0) * (values.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  if (i + 1 >= values.size()) return values.back();
  return values[i] + (pos - i) * (values[i + 1] - values[i]);
}

}  // namespace spatialchain::report
