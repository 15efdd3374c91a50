// The ablation page: table.json of `spatialchain merge` → per group a table of the cells against
// the baseline (Wilson, McNemar, paired differences) and a bar chart of the success rates.
#include "ablation_page.h"

#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "page.h"
#include "spatialchain/report/ablation_table.h"
#include "spatialchain/report/report.h"

namespace spatialchain::report {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
namespace key = ablation_table;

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
json MeanCi(const json& j, const char* name) {
  const json m = j.is_object() && j.contains(name) ? j.at(name) : json();
  return {{key::kMean, Number(m, key::kMean)},
          {key::kCi, Pair(m, key::kCi)},
          {key::kN, Number(m, key::kN)}};
}

// The page's cell keeps the table's names (ablation.js reads them) and adds "baseline".
json CellJson(const json& c, const std::string& where) {
  if (!c.is_object() || !c.contains(key::kCell) || !c.at(key::kCell).is_string()) {
    throw std::invalid_argument(where + ": no cell name (\"" + key::kCell + "\")");
  }
  json out = {{key::kCell, c.at(key::kCell)}, {"baseline", !c.contains(key::kVsBaseline)}};
  for (const char* k : {key::kEpisodes, key::kExpected, key::kErrors, key::kSuccesses,
                        key::kSuccessRate, key::kContacts, key::kStepP50, key::kStepP99,
                        key::kSolveFailuresMean, key::kStuckTimeMean}) {
    out[k] = Number(c, k);
  }
  out[key::kSuccessCi] = Pair(c, key::kSuccessCi);
  out[key::kPathLength] = MeanCi(c, key::kPathLength);
  out[key::kVsBaseline] = nullptr;
  if (c.contains(key::kVsBaseline)) {
    const json& v = c.at(key::kVsBaseline);
    out[key::kVsBaseline] = {{key::kPairs, Number(v, key::kPairs)},
                             {key::kB, Number(v, key::kB)},
                             {key::kC, Number(v, key::kC)},
                             {key::kMcnemarP, Number(v, key::kMcnemarP)},
                             {key::kPathLengthDiff, MeanCi(v, key::kPathLengthDiff)},
                             {key::kStepP50Diff, MeanCi(v, key::kStepP50Diff)}};
  }
  return out;
}

json GroupsJson(const json& table, const std::string& path) {
  if (!table.contains(key::kGroups) || !table.at(key::kGroups).is_array()) {
    throw std::invalid_argument(path + ": no \"" + key::kGroups + "\" array");
  }
  json groups = json::array();
  for (std::size_t g = 0; g < table.at(key::kGroups).size(); ++g) {
    const json& in = table.at(key::kGroups)[g];
    const std::string where = path + ": group " + std::to_string(g);
    if (!in.is_object() || !in.contains(key::kCells) || !in.at(key::kCells).is_array()) {
      throw std::invalid_argument(where + ": no \"" + key::kCells + "\" array");
    }
    json cells = json::array();
    for (std::size_t c = 0; c < in.at(key::kCells).size(); ++c) {
      cells.push_back(CellJson(in.at(key::kCells)[c], where + " cell " + std::to_string(c)));
    }
    const json name = in.value(key::kGroup, json());
    groups.push_back(
        {{key::kGroup, name.is_string() ? name : json("group " + std::to_string(g + 1))},
         {key::kCells, cells}});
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
  const std::string format = table.is_object() ? Text(table, key::kFormat, "") : "";
  if (format != key::kFormatTag) {
    throw std::invalid_argument(path + ": format is '" + format + "', expected '" +
                                key::kFormatTag + "' (spatialchain merge)");
  }
  return table;
}

}  // namespace

bool IsAblationFolder(const std::string& dir) {
  const std::string path = dir + "/" + key::kTableFile;
  if (!fs::exists(path)) return false;
  ReadAblationTable(path);
  return true;
}

std::string NotAReportFolder(const std::string& dir) {
  const std::string table = key::kTableFile;
  if (fs::exists(dir + "/" + key::kGridFile)) {
    return dir + ": an ablation folder without " + table + ": run `spatialchain merge " + dir +
           " --out OUT` (it writes OUT/" + table + " and OUT/report.html)";
  }
  return dir +
         ": neither an episode folder (summary.json, steps.csv) nor an experiment folder "
         "(episodes.csv) nor an ablation folder (" +
         table + " of spatialchain merge)";
}

std::string WriteAblationReport(const std::string& dir, const std::string& out,
                                const ReportOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("report options: " + why);
  const std::string table_path = dir + "/" + key::kTableFile;
  const json table = ReadAblationTable(table_path);  // "cannot read" when absent
  const std::string grid = Text(table, key::kGrid, "?"), hash = Text(table, key::kHash, "?");
  // The page's data keeps the table's names (ablation.js reads them).
  json data = {{"kind", "ablation"},
               {"title", "ablation " + grid + " (grid " + hash + ")"},
               {key::kGrid, grid},
               {key::kHash, hash},
               {key::kTiming, !table.contains(key::kTiming) || table.at(key::kTiming) != false},
               {key::kRuns, Number(table, key::kRuns)},
               {key::kPresent, Number(table, key::kPresent)},
               {key::kDuplicates, Number(table, key::kDuplicates)},
               {key::kConflictingDuplicates, Number(table, key::kConflictingDuplicates)},
               {key::kGroups, GroupsJson(table, table_path)}};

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
