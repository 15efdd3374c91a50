// Counts (and, with SolverOptions::profile, times) the evaluations of the problem that a
// backend asks for, so that every SolveResult reports the same measures whatever the backend.
//
// Solver::Solve installs one EvalProfile per solve on its thread; each backend wraps its calls
// into the problem (rollouts, cost/constraint values, their derivatives) in an EvalScope.
// Every scope counts its evaluations; nested scopes are timed once, by the outermost one.
#pragma once

#include <chrono>

namespace spatialchain::internal {

struct EvalProfile {
  bool timed = false;  // take clock readings (SolverOptions::profile)
  int function_evaluations = 0;
  int derivative_evaluations = 0;
  double callback_time_s = 0.0;
  int depth = 0;
};

// The profile of the solve running on this thread (null outside Solver::Solve).
EvalProfile*& ActiveEvalProfile();

class EvalScope {
 public:
  // `values`: the scope evaluates the problem's values at a point; `derivatives`: its first
  // derivatives there (both for an evaluation that does both).
  EvalScope(bool values, bool derivatives) : p_(ActiveEvalProfile()) {
    if (!p_) return;
    p_->function_evaluations += values ? 1 : 0;
    p_->derivative_evaluations += derivatives ? 1 : 0;
    if (p_->depth++ == 0 && p_->timed) t0_ = std::chrono::steady_clock::now();
  }
  ~EvalScope() {
    if (!p_ || --p_->depth > 0 || !p_->timed) return;
    p_->callback_time_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  EvalScope(const EvalScope&) = delete;
  EvalScope& operator=(const EvalScope&) = delete;

 private:
  EvalProfile* p_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace spatialchain::internal
