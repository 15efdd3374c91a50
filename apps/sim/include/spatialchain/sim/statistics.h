// Summary statistics of the reports (comparison, episodes, experiments, ablations). Library
// sc_statistics: no dependency beyond the standard library, so that sc_sim and sc_report share
// it without a cycle.
#pragma once

#include <vector>

namespace spatialchain {

// The q-quantile (q ∈ [0, 1]) of v by linear interpolation between order statistics (q = 0.5:
// the median) of v's finite values; NaN when there are none or q is NaN.
double Quantile(std::vector<double> v, double q);

struct Interval {
  double lo = 0.0, hi = 0.0;
};

// Wilson score interval of a success rate (successes of n; n = 0 → [0, 1]); z = 1.96 is 95 %.
// Throws std::invalid_argument unless 0 <= successes <= n.
Interval WilsonInterval(int successes, int n, double z = 1.959963984540054);

// Two-sided 97.5 % quantile of Student's t with `dof` degrees of freedom (dof ≥ 1; table to 30,
// Cornish-Fisher beyond, < 1e-3 off). Throws std::invalid_argument for dof < 1.
double StudentT975(int dof);

// Mean of the finite values with its 95 % Student-t interval. n < 2: the interval is the mean
// itself (NaN when n = 0).
struct MeanCi {
  int n = 0;
  double mean = 0.0;
  Interval ci;
};
MeanCi MeanWithInterval(const std::vector<double>& values);

// Exact two-sided McNemar test of paired binary outcomes: b pairs (a wins) and c pairs (b wins)
// that disagree; p = min(1, 2·P[X ≤ min(b, c)]) for X ~ Binomial(b + c, ½); 1 when b + c = 0.
double McNemarExactP(int b, int c);

// Paired differences `treated[i] − baseline[i]` over the indices where both are finite: their
// mean with its 95 % Student-t interval. Throws std::invalid_argument for unequal lengths.
MeanCi PairedDifference(const std::vector<double>& baseline, const std::vector<double>& treated);

}  // namespace spatialchain
