// `spatialchain report`: one self-contained HTML page (three.js and Chart.js inlined from
// Debian's libjs-three and libjs-chart.js) for an episode, experiment or ablation folder.
#pragma once

#include <string>

namespace spatialchain::report {

struct ReportOptions {
  // Where Debian installs libjs-three (three/) and libjs-chart.js (chart.js/).
  std::string javascript_dir = "/usr/share/javascript";
  // Experiment reports: episode folders that have no report.html get one, so the links work.
  bool write_episode_reports = true;
  bool IsValid(std::string* why) const;
};

enum class FolderKind { kEpisode, kExperiment, kAblation };

// summary.json → episode folder, episodes.csv → experiment folder, table.json of format
// "spatialchain-ablation-table" (`spatialchain merge --out`) → ablation folder, in this order.
// Throws std::invalid_argument naming the folder and what it lacks, or naming table.json when
// it is not JSON or of another format.
FolderKind DetectFolder(const std::string& dir);

// Write the page and return its path (`out`, or DIR/report.html when `out` is empty).
// Episode folder: summary.json and steps.csv (required), replay.json (optional: without it the
// page has no 3-D replay and says so). Experiment folder: episodes.csv (required), table.md,
// rows.json and episode folders (optional; README "File formats"). Ablation folder: table.json
// (required; per group a table of the cells against the baseline and a chart). Throws
// std::invalid_argument for a malformed input and std::runtime_error naming the Debian
// package when a JavaScript library is missing.
std::string WriteEpisodeReport(const std::string& dir, const std::string& out = "",
                               const ReportOptions& options = {});
std::string WriteExperimentReport(const std::string& dir, const std::string& out = "",
                                  const ReportOptions& options = {});
std::string WriteAblationReport(const std::string& dir, const std::string& out = "",
                                const ReportOptions& options = {});
// One of the three, by DetectFolder.
std::string WriteReport(const std::string& dir, const std::string& out = "",
                        const ReportOptions& options = {});

}  // namespace spatialchain::report
