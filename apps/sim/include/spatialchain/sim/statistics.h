// Summary statistics of the reports (comparison, episodes, experiments).
#pragma once

#include <vector>

namespace spatialchain {

// The q-quantile (q ∈ [0, 1]) of v by linear interpolation between order statistics (q = 0.5:
// the median) of v's finite values; NaN when there are none or q is NaN.
double Quantile(std::vector<double> v, double q);

}  // namespace spatialchain
