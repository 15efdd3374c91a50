#include "spatialchain/sim/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

}  // namespace spatialchain
