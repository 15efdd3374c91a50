// Summary statistics of the reports (comparison, episodes, experiments).
#pragma once

#include <vector>

namespace spatialchain {

// The q-quantile (q ∈ [0, 1]) of v by linear interpolation between order statistics (q = 0.5:
// the median); NaN for an empty v.
double Quantile(std::vector<double> v, double q);

}  // namespace spatialchain
