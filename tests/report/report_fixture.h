// A synthetic but realistic episode (a mobile manipulator driving along a line past boxes,
// waving its arm) and experiment, written in the formats `simulate --out` and
// `experiment --out` use, for the report tests and the browser test.
#pragma once

#include <string>
#include <vector>

#include "spatialchain/report/replay.h"

namespace spatialchain::report::testing {

struct FixtureOptions {
  int ticks = 200;
  double dt = 0.05;
  int cloud_points = 600;  // perceived points per tick before the writer's subsample
  unsigned seed = 7;
};

// The replay of the synthetic episode (links, boxes, reference, per-tick poses, cloud, regions).
ReplayData MakeReplay(const FixtureOptions& options);
// Writes DIR/summary.json, DIR/steps.csv (the simulate columns) and DIR/replay.json.
void WriteEpisodeFolder(const std::string& dir, const FixtureOptions& options);
// Writes DIR/episodes.csv, table.md, rows.json and episode folders for some of the episodes.
void WriteExperimentFolder(const std::string& dir, unsigned seed = 11);

// The cell names of the synthetic ablation: the baseline first, one name that tries to break
// out of the page's <script> and markup, and a cell whose episodes were all refused.
std::vector<std::string> AblationCellNames();
// Writes DIR/table.json in the format of `spatialchain merge` (three groups, the cells above,
// seeded outcomes through the merge's statistics: Wilson, McNemar, paired t) and DIR/grid.json.
void WriteAblationFolder(const std::string& dir, unsigned seed = 5);

}  // namespace spatialchain::report::testing
