// The 95 % intervals of the experiment page (the shared ones of sc_statistics).
#pragma once

#include <vector>

#include "spatialchain/sim/statistics.h"

namespace spatialchain::report {

using ::spatialchain::Interval;
using ::spatialchain::StudentT975;
using ::spatialchain::WilsonInterval;

// Student-t interval of the mean (NaN bounds for no finite value; the value itself for one).
Interval MeanInterval(const std::vector<double>& values);
// Linear-interpolated quantile (q in [0, 1]) of the finite values; NaN when none.
double QuantileOf(std::vector<double> values, double q);

}  // namespace spatialchain::report
