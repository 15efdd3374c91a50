// Test hooks of the spatial-chain controller (private to control/ and its tests; null in normal
// use). They let a test count what each phase of a control step allocates. Not thread-safe: set
// them only in single-threaded tests.
#pragma once

namespace spatialchain::internal {

// The phases of SpatialChainController's step, in order; kDone ends the last one.
enum class StepPhase { kCommand, kPerception, kRegions, kGuide, kProblem, kSolve, kSafety, kDone };
constexpr int kNumStepPhases = static_cast<int>(StepPhase::kDone);
const char* ToString(StepPhase phase);

struct SpatialChainTestHooks {
  // Called when each phase of a step starts, and with kDone when the step returns.
  void (*phase)(StepPhase phase) = nullptr;
  // Called when a step builds its problem afresh instead of updating the last one in place.
  void (*problem_built)() = nullptr;
  // ≥ 0: a new collision constraint gets this many face slots beyond its region's faces
  // (instead of the controller's own margin), e.g. 0 to make the capacity overflow.
  int face_slack = -1;
};

extern SpatialChainTestHooks spatial_chain_test_hooks;

}  // namespace spatialchain::internal
