// The ablation page: table.json of `spatialchain merge` → per group a table of the cells against
// the baseline (Wilson, McNemar, paired differences) and a bar chart of the success rates.
#include "ablation_page.h"

#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "page.h"
#include "spatialchain/report/report.h"

namespace spatialchain::report {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json ParseTable(const std::string& path) {
  try {
    return json::parse(ReadFile(path));
  } catch (const json::exception& e) {
    throw std::invalid_argument(path + ": not JSON: " + e.what());
  }
}

// A number of the table, or null (missing, null, or not a number: the page shows "–").
json Number(const json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it != j.end() && it->is_number() ? *it : json(nullptr);
}

json Pair(const json& j, const char* key) {
  auto it = j.is_object() ? j.find(key) : j.end();
  if (it == j.end() || !it->is_array() || it->size() != 2) return {nullptr, nullptr};
  return {(*it)[0].is_number() ? (*it)[0] : json(nullptr),
          (*it)[1].is_number() ? (*it)[1] : json(nullptr)};
}

// {mean, ci: [lo, hi], n} (the merge's mean-with-interval), each part null when absent.
json MeanCi(const json& j, const char* key) {
  const json m = j.is_object() && j.contains(key) ? j.at(key) : json();
  return {{"mean", Number(m, "mean")}, {"ci", Pair(m, "ci")}, {"n", Number(m, "n")}};
}

json CellJson(const json& c, const std::string& where) {
  if (!c.is_object() || !c.contains("cell") || !c.at("cell").is_string()) {
    throw std::invalid_argument(where + ": no cell name (\"cell\")");
  }
  json out = {{"cell", c.at("cell")}, {"baseline", !c.contains("vs_baseline")}};
  for (const char* k : {"episodes", "expected", "errors", "successes", "success_rate", "contacts",
                        "step_p50_ms", "step_p99_ms", "solve_failures_mean", "stuck_time_mean_s"}) {
    out[k] = Number(c, k);
  }
  out["success_ci"] = Pair(c, "success_ci");
  out["path_length_m"] = MeanCi(c, "path_length_m");
  out["vs_baseline"] = nullptr;
  if (c.contains("vs_baseline")) {
    const json& v = c.at("vs_baseline");
    out["vs_baseline"] = {{"pairs", Number(v, "pairs")},
                          {"b", Number(v, "b")},
                          {"c", Number(v, "c")},
                          {"mcnemar_p", Number(v, "mcnemar_p")},
                          {"path_length_diff_m", MeanCi(v, "path_length_diff_m")},
                          {"step_p50_diff_ms", MeanCi(v, "step_p50_diff_ms")}};
  }
  return out;
}

json GroupsJson(const json& table, const std::string& path) {
  if (!table.contains("groups") || !table.at("groups").is_array()) {
    throw std::invalid_argument(path + ": no \"groups\" array");
  }
  json groups = json::array();
  for (std::size_t g = 0; g < table.at("groups").size(); ++g) {
    const json& in = table.at("groups")[g];
    const std::string where = path + ": group " + std::to_string(g);
    if (!in.is_object() || !in.contains("cells") || !in.at("cells").is_array()) {
      throw std::invalid_argument(where + ": no \"cells\" array");
    }
    json cells = json::array();
    for (std::size_t c = 0; c < in.at("cells").size(); ++c) {
      cells.push_back(CellJson(in.at("cells")[c], where + " cell " + std::to_string(c)));
    }
    const json name = in.value("group", json());
    groups.push_back({{"group", name.is_string() ? name : json("group " + std::to_string(g + 1))},
                      {"cells", cells}});
  }
  return groups;
}

std::string Text(const json& j, const char* key, const std::string& fallback) {
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : fallback;
}

// table.json parsed, or an error naming it when it is not JSON or of another format.
json ReadAblationTable(const std::string& path) {
  const json table = ParseTable(path);
  const std::string format = table.is_object() ? Text(table, "format", "") : "";
  if (format != kAblationTableFormat) {
    throw std::invalid_argument(path + ": format is '" + format + "', expected '" +
                                kAblationTableFormat + "' (spatialchain merge)");
  }
  return table;
}

}  // namespace

bool IsAblationFolder(const std::string& dir) {
  const std::string path = dir + "/table.json";
  if (!fs::exists(path)) return false;
  ReadAblationTable(path);
  return true;
}

std::string NotAReportFolder(const std::string& dir) {
  if (fs::exists(dir + "/grid.json")) {
    return dir + ": an ablation folder without table.json: run `spatialchain merge " + dir +
           " --out OUT` (it writes OUT/table.json and OUT/report.html)";
  }
  return dir +
         ": neither an episode folder (summary.json, steps.csv) nor an experiment folder "
         "(episodes.csv) nor an ablation folder (table.json of spatialchain merge)";
}

std::string WriteAblationReport(const std::string& dir, const std::string& out,
                                const ReportOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("report options: " + why);
  const std::string table_path = dir + "/table.json";
  const json table = ReadAblationTable(table_path);  // "cannot read" when absent
  const std::string grid = Text(table, "grid", "?"), hash = Text(table, "hash", "?");
  json data = {{"kind", "ablation"},
               {"title", "ablation " + grid + " (grid " + hash + ")"},
               {"grid", grid},
               {"hash", hash},
               {"timing", !table.contains("timing") || table.at("timing") != false},
               {"runs", Number(table, "runs")},
               {"present", Number(table, "present")},
               {"duplicates", Number(table, "duplicates")},
               {"conflicting_duplicates", Number(table, "conflicting_duplicates")},
               {"groups", GroupsJson(table, table_path)}};

  PageParts parts;
  parts.template_asset = "ablation.html";
  parts.title = "spatialchain: " + data["title"].get<std::string>();
  parts.data_json = data.dump();
  parts.scripts = {"common.js", "ablation.js"};
  const std::string path = out.empty() ? dir + "/report.html" : out;
  WriteFile(path, BuildPage(parts, options));
  return path;
}

}  // namespace spatialchain::report
