// The warm start a controller carries from one solve to the next (private to control/).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "spatialchain/solvers/solver.h"

namespace spatialchain::internal {

// The last usable solve's warm start and controls, and which stacked rows of its problem its
// constraint multipliers belong to, so that they can be carried onto a problem whose rows
// differ (the collision constraints' active rows change from tick to tick).
class WarmStartCache {
 public:
  // Forgets every earlier solve (a new episode); the storage is kept.
  void Reset();
  // The initial guess of the next solve: the kept controls when they have n values, else zeros.
  void Guess(int n, Eigen::VectorXd* guess) const;
  // The warm start of a solve of the problem whose stacked rows are `active_rows` (RowActive
  // per row), or null when none is kept. Multipliers that do not fit its rows are set aside
  // (the backend sees none) until Restore().
  const WarmStart* Prepare(const std::vector<char>& active_rows);
  // After the solve: the multipliers Prepare set aside, back for a later problem they fit.
  void Restore();
  // Keeps the result's warm start when it solved, or when it was cut short and
  // cut_short_resume, else forgets it. Swapped: the result keeps the old buffers for its next
  // solve. active_rows: of the problem it solved.
  void Keep(SolveResult* result, int n, bool cut_short_resume,
            const std::vector<char>& active_rows);

 private:
  void MapMultipliers(const std::vector<char>& active_rows);

  WarmStart warm_;
  bool has_warm_ = false;
  Eigen::VectorXd last_u_;
  bool has_last_u_ = false;
  std::vector<char> rows_;  // RowActive of the rows of warm_.constraint_multipliers
  Eigen::VectorXd parked_;  // multipliers set aside by Prepare (empty otherwise)
};

}  // namespace spatialchain::internal
