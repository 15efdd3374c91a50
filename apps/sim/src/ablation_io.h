// Internal: the files of an ablation folder (grid.json, episodes*.jsonl) and the line format.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "spatialchain/report/ablation_table.h"

namespace spatialchain::ablation {

constexpr const char* kManifest = report::ablation_table::kGridFile;
constexpr const char* kFormat = "spatialchain-ablation";

std::string Fnv1a64Hex(const std::string& text);
std::string ReadText(const std::string& path);

// The complete lines of every episodes*.jsonl in `dir` (sorted by file name). A last line
// without its newline (a run killed while writing) is left out; a complete line that is not
// a JSON object is an error naming file and line.
std::vector<nlohmann::json> ReadLines(const std::string& dir);
// Drops a trailing line without newline from `path` (before appending to it).
void TruncatePartialLine(const std::string& path);

// The manifest of `dir` (null when there is none).
nlohmann::json ReadManifest(const std::string& dir);

}  // namespace spatialchain::ablation
