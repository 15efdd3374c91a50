// The 95 % intervals of the experiment page.
#pragma once

#include <vector>

namespace spatialchain::report {

struct Interval {
  double lo = 0.0, hi = 0.0;
};

// Wilson score interval of a success rate (successes of n; n = 0 → [0, 1]).
Interval WilsonInterval(int successes, int n, double z = 1.959963984540054);
// Student-t interval of the mean (NaN bounds for fewer than 2 finite values).
Interval MeanInterval(const std::vector<double>& values);
// Two-sided 97.5 % quantile of Student's t with `dof` degrees of freedom (dof ≥ 1).
double StudentT975(int dof);
// Linear-interpolated quantile (q in [0, 1]) of the finite values; NaN when none.
double QuantileOf(std::vector<double> values, double q);

}  // namespace spatialchain::report
