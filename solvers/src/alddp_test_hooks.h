// Test hooks of the alddp backend (private to solvers/ and its tests; null in normal use).
//
// They let the tests observe what the public interface cannot show: that the iteration loop
// does not allocate, and that every iterate stays inside the control box. Not thread-safe: set
// them only in single-threaded tests.
#pragma once

#include <Eigen/Core>

namespace spatialchain::internal {

struct AlddpTestHooks {
  // Called with true when the iteration loop of a solve starts (after the workspace lookup and
  // option parsing) and with false when it ends (before the result is written).
  void (*loop)(bool entering) = nullptr;
  // Called with the stacked controls of every accepted iterate (inner loop and polish).
  void (*iterate)(const Eigen::VectorXd& us) = nullptr;
};

extern AlddpTestHooks alddp_test_hooks;

}  // namespace spatialchain::internal
