// A synthetic but realistic episode (a mobile manipulator driving along a line past boxes,
// waving its arm) and experiment, written in the formats `simulate --out` and
// `experiment --out` use, for the report tests and the browser test.
#pragma once

#include <string>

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

}  // namespace spatialchain::report::testing
