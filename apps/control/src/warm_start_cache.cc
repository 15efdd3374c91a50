#include "warm_start_cache.h"

#include <algorithm>
#include <utility>

namespace spatialchain::internal {

void WarmStartCache::Reset() {
  warm_ = WarmStart{};
  has_warm_ = false;
  has_last_u_ = false;
  rows_.clear();
}

void WarmStartCache::Guess(int n, Eigen::VectorXd* guess) const {
  if (has_last_u_ && last_u_.size() == n) {
    *guess = last_u_;
  } else {
    guess->setZero(n);
  }
}

const WarmStart* WarmStartCache::Prepare(const std::vector<char>& active_rows) {
  if (!has_warm_) return nullptr;
  MapMultipliers(active_rows);
  return &warm_;
}

void WarmStartCache::Restore() {
  if (parked_.size() > 0) warm_.constraint_multipliers.swap(parked_);
}

// The constraint multipliers (of the rows rows_ of an earlier problem) onto active_rows. As when
// each tick built its problem afresh, the active rows' multipliers are taken in stacked order
// when their counts agree, and left out (parked) otherwise.
void WarmStartCache::MapMultipliers(const std::vector<char>& active_rows) {
  Eigen::VectorXd& lambda = warm_.constraint_multipliers;
  if (lambda.size() != static_cast<Eigen::Index>(rows_.size())) return;
  int count = 0;
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    if (rows_[i]) lambda[count++] = lambda[static_cast<Eigen::Index>(i)];
  }
  const int now = static_cast<int>(std::count(active_rows.begin(), active_rows.end(), 1));
  if (count != now) {
    lambda.swap(parked_);  // parked_ is empty: the backend sees no multipliers of this size
    return;
  }
  if (lambda.size() != static_cast<Eigen::Index>(active_rows.size())) {
    lambda.conservativeResize(static_cast<Eigen::Index>(active_rows.size()));  // a new build
  }
  for (Eigen::Index i = lambda.size() - 1, j = count - 1; i >= 0; --i) {
    lambda[i] = active_rows[static_cast<std::size_t>(i)] ? lambda[j--] : 0.0;
  }
  rows_ = active_rows;
}

void WarmStartCache::Keep(SolveResult* result, int n, bool cut_short_resume,
                          const std::vector<char>& active_rows) {
  SolveResult& res = *result;
  if (res.status == SolveStatus::kSolved) {
    std::swap(warm_, res.warm_start);
    last_u_ = res.us;
  } else if (cut_short_resume &&
             (res.status == SolveStatus::kIterationLimit ||
              res.status == SolveStatus::kTimeLimit) &&
             res.warm_start.us.size() == n && res.warm_start.us.allFinite()) {
    // Cut short: the next tick's solve resumes where this one stopped (its problem differs
    // only by this tick's motion). Without it a robot held still by an unfinished solve
    // would meet the same unfinished solve at every tick.
    last_u_ = res.warm_start.us;
    std::swap(warm_, res.warm_start);
  } else {
    has_warm_ = has_last_u_ = false;
    return;
  }
  has_warm_ = has_last_u_ = true;
  rows_ = active_rows;  // the rows of the new warm start's multipliers
}

}  // namespace spatialchain::internal
