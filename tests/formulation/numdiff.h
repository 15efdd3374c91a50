// Random points and assertions for the derivative tests. The finite differences and the error
// measure are the library's (spatialchain/ocp/numdiff_check.h, the one implementation behind
// `spatialchain gradcheck`).
#pragma once

#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/finite_differences.h"
#include "spatialchain/ocp/numdiff_check.h"

namespace spatialchain::testing {

using testing_util::Matches;
using testing_util::Tolerance;

// max |a − b| relative to max(1, max |b|): the checker's row measure for a plain comparison.
inline double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  NumDiffOptions o;
  o.tolerance = 1.0;
  return CompareMatrices(a, b, o).max_rel_error;
}

// Random unit quaternion; every fourth one has w ≈ 0 (rotations near π), the hard case.
inline Eigen::Quaterniond RandomQuaternion(std::mt19937& rng, int index) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector4d v(n(rng), n(rng), n(rng), n(rng));
  if (index % 4 == 3) v[3] = 1e-4 * n(rng);
  v.normalize();
  return Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
}

inline Eigen::VectorXd RandomPose(std::mt19937& rng, int index) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd x(7);
  x.head<3>() << u(rng), u(rng), u(rng);
  x.tail<4>() = RandomQuaternion(rng, index).coeffs();
  return x;
}

}  // namespace spatialchain::testing
