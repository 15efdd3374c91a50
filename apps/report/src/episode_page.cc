// The episode page: summary.json (table), steps.csv (plots), replay.json (3-D replay).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "ablation_page.h"
#include "csv.h"
#include "page.h"
#include "replay_decode.h"
#include "replay_page.h"
#include "spatialchain/report/intervals.h"
#include "spatialchain/report/replay.h"
#include "spatialchain/report/report.h"

namespace spatialchain::report {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json Finite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// The plotted columns of steps.csv (README "File formats"), as numbers; times in ms.
json StepsJson(const CsvTable& t, const std::string& path) {
  const std::map<std::string, std::pair<std::string, double>> numeric = {
      {"t", {"t", 1.0}},
      {"x", {"x", 1.0}},
      {"y", {"y", 1.0}},
      {"clearance", {"clearance", 1.0}},
      {"step_us", {"step_ms", 1e-3}},
      {"solve_us", {"solve_ms", 1e-3}},
      {"iterations", {"iterations", 1.0}},
      {"stage", {"stage", 1.0}},
      {"scale", {"scale", 1.0}},
      {"stopped", {"stopped", 1.0}},
      {"region_clearance", {"region_clearance", 1.0}}};
  for (const char* required : {"t", "clearance", "step_us", "iterations", "status", "stage"}) {
    if (t.Column(required) < 0) {
      throw std::invalid_argument(path + ": no column '" + required + "'");
    }
  }
  json j = json::object();
  for (const auto& [column, target] : numeric) {
    const int c = t.Column(column);
    if (c < 0) continue;
    json values = json::array();
    for (const auto& row : t.rows) values.push_back(Finite(ToNumber(row[c]) * target.second));
    j[target.first] = std::move(values);
  }
  // Status strings as indices into a list of the distinct ones (first seen first).
  std::vector<std::string> names;
  json index = json::array();
  const int c = t.Column("status");
  for (const auto& row : t.rows) {
    auto it = std::find(names.begin(), names.end(), row[c]);
    if (it == names.end()) it = names.insert(names.end(), row[c]);
    index.push_back(it - names.begin());
  }
  j["status"] = index;
  j["statuses"] = names;
  return j;
}

double MedianStep(const CsvTable& t) {
  const int c = t.Column("t");
  std::vector<double> dt;
  for (std::size_t i = 1; i < t.rows.size(); ++i) {
    dt.push_back(ToNumber(t.rows[i][c]) - ToNumber(t.rows[i - 1][c]));
  }
  return QuantileOf(dt, 0.5);
}

}  // namespace

std::string WriteEpisodeReport(const std::string& dir, const std::string& out,
                               const ReportOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("report options: " + why);
  const std::string summary_path = dir + "/summary.json", steps_path = dir + "/steps.csv";
  json summary;
  try {
    summary = json::parse(ReadFile(summary_path));
  } catch (const json::exception& e) {
    throw std::invalid_argument(summary_path + ": not JSON: " + e.what());
  }
  if (!summary.is_object()) throw std::invalid_argument(summary_path + ": expected a JSON object");
  const CsvTable steps = ReadCsv(steps_path);

  json data = {{"kind", "episode"}, {"summary", summary}, {"replay", nullptr}};
  double period_s = MedianStep(steps);
  PageParts parts;
  const std::string replay_path = dir + "/replay.json";
  if (fs::exists(replay_path)) {
    const std::string replay_text = ReadFile(replay_path);
    json replay_json;
    ReplayData replay;
    try {
      replay_json = ParseReplayJson(replay_text);  // once: checked here, split below
      replay = DecodeReplayJson(replay_json, replay_text.size());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(replay_path + ": " + e.what());
    }
    period_s = replay.dt;
    data["margin_m"] = replay.margin;
    // Validated above, so the split cannot meet a malformed stream.
    PageReplay split = SplitReplayForPage(std::move(replay_json));
    data["replay"] = std::move(split.early);
    for (LateStream& s : split.late) {
      for (std::size_t k = 0; k < s.chunks.size(); ++k) {
        parts.late_data.push_back(
            {"sc-late-" + s.name + "-" + std::to_string(k), "text/plain", std::move(s.chunks[k])});
      }
    }
  }
  data["period_ms"] = Finite(1e3 * period_s);
  const std::string scenario = summary.value("scenario", std::string("episode"));
  const std::string backend = summary.value("backend", std::string(""));
  data["title"] = scenario + (backend.empty() ? "" : " with " + backend);

  // Early: what the first frame needs; late (after the first frame): the plots' data and the
  // bulky replay streams (replay_page.h).
  parts.template_asset = "episode.html";
  parts.title = "spatialchain: " + data["title"].get<std::string>();
  parts.data_json = data.dump();
  parts.scripts = {"common.js", "episode.js"};
  parts.late_data.push_back({"sc-steps", "application/json", StepsJson(steps, steps_path).dump()});
  parts.late_scripts = {"episode_late.js"};
  const std::string path = out.empty() ? dir + "/report.html" : out;
  WriteFile(path, BuildPage(parts, options));
  return path;
}

bool ReportOptions::IsValid(std::string* why) const {
  if (javascript_dir.empty()) {
    if (why) *why = "javascript_dir is empty (expected e.g. /usr/share/javascript)";
    return false;
  }
  return true;
}

FolderKind DetectFolder(const std::string& dir) {
  if (!fs::is_directory(dir)) throw std::invalid_argument(dir + ": not a folder");
  if (fs::exists(dir + "/summary.json")) return FolderKind::kEpisode;
  if (fs::exists(dir + "/episodes.csv")) return FolderKind::kExperiment;
  if (IsAblationFolder(dir)) return FolderKind::kAblation;
  throw std::invalid_argument(NotAReportFolder(dir));
}

std::string WriteReport(const std::string& dir, const std::string& out,
                        const ReportOptions& options) {
  switch (DetectFolder(dir)) {
    case FolderKind::kEpisode:
      return WriteEpisodeReport(dir, out, options);
    case FolderKind::kExperiment:
      return WriteExperimentReport(dir, out, options);
    case FolderKind::kAblation:
      break;
  }
  return WriteAblationReport(dir, out, options);
}

}  // namespace spatialchain::report
