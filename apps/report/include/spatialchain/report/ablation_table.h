// The ablation table, OUT/table.json of `spatialchain merge`: its file names, format tag and
// keys, written once for the writer (sc_sim, MergeAblation) and the reader (the ablation page).
#pragma once

namespace spatialchain::report::ablation_table {

inline constexpr const char* kTableFile = "table.json";
inline constexpr const char* kGridFile = "grid.json";  // the grid record of every run folder
inline constexpr const char* kFormatTag = "spatialchain-ablation-table";
inline constexpr int kFormatVersion = 1;

// The table: {format, version, grid, hash, timing, runs, present, duplicates,
// conflicting_duplicates, groups: [{group, cells: [cell...]}]}.
inline constexpr const char* kFormat = "format";
inline constexpr const char* kVersion = "version";
inline constexpr const char* kGrid = "grid";
inline constexpr const char* kHash = "hash";
inline constexpr const char* kTiming = "timing";
inline constexpr const char* kRuns = "runs";
inline constexpr const char* kPresent = "present";
inline constexpr const char* kDuplicates = "duplicates";
inline constexpr const char* kConflictingDuplicates = "conflicting_duplicates";
inline constexpr const char* kGroups = "groups";
inline constexpr const char* kGroup = "group";
inline constexpr const char* kCells = "cells";

// A cell; numbers may be null (no value). The timing keys only when the table has timing,
// vs_baseline on every cell but the baseline (cell 0).
inline constexpr const char* kCell = "cell";
inline constexpr const char* kEpisodes = "episodes";
inline constexpr const char* kExpected = "expected";
inline constexpr const char* kErrors = "errors";
inline constexpr const char* kSuccesses = "successes";
inline constexpr const char* kSuccessRate = "success_rate";
inline constexpr const char* kSuccessCi = "success_ci";  // [lo, hi]
inline constexpr const char* kContacts = "contacts";
inline constexpr const char* kPathLength = "path_length_m";  // mean with interval
inline constexpr const char* kSolveFailuresMean = "solve_failures_mean";
inline constexpr const char* kStuckTimeMean = "stuck_time_mean_s";
inline constexpr const char* kStepP50 = "step_p50_ms";
inline constexpr const char* kStepP99 = "step_p99_ms";
inline constexpr const char* kVsBaseline = "vs_baseline";

// vs_baseline: McNemar's discordant pairs and p, paired differences (cell − baseline).
inline constexpr const char* kPairs = "pairs";
inline constexpr const char* kB = "b";
inline constexpr const char* kC = "c";
inline constexpr const char* kMcnemarP = "mcnemar_p";
inline constexpr const char* kPathLengthDiff = "path_length_diff_m";  // mean with interval
inline constexpr const char* kStepP50Diff = "step_p50_diff_ms";       // mean with interval

// A mean with its 95 % interval: {n, mean, ci: [lo, hi]}.
inline constexpr const char* kN = "n";
inline constexpr const char* kMean = "mean";
inline constexpr const char* kCi = "ci";

}  // namespace spatialchain::report::ablation_table
