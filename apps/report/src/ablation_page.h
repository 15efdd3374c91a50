// The ablation folder (`spatialchain merge --out`): how DetectFolder recognises it. Internal.
#pragma once

#include <string>

namespace spatialchain::report {

// True when DIR/table.json has format ablation_table::kFormatTag; false when there is no
// table.json.
// Throws std::invalid_argument naming DIR/table.json when it is not JSON or of another format.
bool IsAblationFolder(const std::string& dir);

// What DetectFolder says of a folder that is none of the kinds (an ablation run folder, or a
// merge without table.json, gets told to run merge).
std::string NotAReportFolder(const std::string& dir);

}  // namespace spatialchain::report
