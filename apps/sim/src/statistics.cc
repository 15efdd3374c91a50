#include "spatialchain/sim/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace spatialchain {

double Quantile(std::vector<double> v, double q) {
  // Non-finite values carry no order (and would break the sort's ordering).
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty() || std::isnan(q)) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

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
  if (dof < 1) {
    throw std::invalid_argument("StudentT975: dof must be >= 1, got " + std::to_string(dof));
  }
  static const double kTable[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                    2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                    2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                    2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof <= 30) return kTable[dof - 1];
  // Cornish-Fisher expansion about the normal quantile.
  const double z = 1.959963984540054, g1 = (z * z * z + z) / 4.0,
               g2 = (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / 96.0;
  return z + g1 / dof + g2 / (static_cast<double>(dof) * dof);
}

MeanCi MeanWithInterval(const std::vector<double>& values) {
  MeanCi r;
  double sum = 0.0;
  for (double x : values) {
    if (!std::isfinite(x)) continue;
    sum += x;
    ++r.n;
  }
  if (r.n == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {0, nan, {nan, nan}};
  }
  r.mean = sum / r.n;
  r.ci = {r.mean, r.mean};
  if (r.n < 2) return r;
  double ss = 0.0;
  for (double x : values) {
    if (std::isfinite(x)) ss += (x - r.mean) * (x - r.mean);
  }
  const double half = StudentT975(r.n - 1) * std::sqrt(ss / (r.n - 1) / r.n);
  r.ci = {r.mean - half, r.mean + half};
  return r;
}

double McNemarExactP(int b, int c) {
  if (b < 0 || c < 0) {
    throw std::invalid_argument("McNemarExactP: expected counts >= 0, got b " + std::to_string(b) +
                                ", c " + std::to_string(c));
  }
  const int n = b + c, k = std::min(b, c);
  if (n == 0) return 1.0;
  // Σ_{i ≤ k} C(n, i) / 2^n in logs (n may be large).
  double tail = 0.0;
  for (int i = 0; i <= k; ++i) {
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                     n * std::log(2.0));
  }
  return std::min(1.0, 2.0 * tail);
}

MeanCi PairedDifference(const std::vector<double>& baseline, const std::vector<double>& treated) {
  if (baseline.size() != treated.size()) {
    throw std::invalid_argument("PairedDifference: expected equal lengths, got " +
                                std::to_string(baseline.size()) + " and " +
                                std::to_string(treated.size()));
  }
  std::vector<double> d;
  for (std::size_t i = 0; i < baseline.size(); ++i) {
    if (std::isfinite(baseline[i]) && std::isfinite(treated[i]))
      d.push_back(treated[i] - baseline[i]);
  }
  return MeanWithInterval(d);
}

}  // namespace spatialchain
