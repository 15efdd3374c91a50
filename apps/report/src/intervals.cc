#include "spatialchain/report/intervals.h"

namespace spatialchain::report {

Interval MeanInterval(const std::vector<double>& values) { return MeanWithInterval(values).ci; }

double QuantileOf(std::vector<double> values, double q) { return Quantile(std::move(values), q); }

}  // namespace spatialchain::report
