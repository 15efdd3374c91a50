// DecodeReplay in two steps, for a caller that needs the parsed replay.json too (the episode
// page splits it for the page): the file is parsed once. Internal to sc_report.
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "spatialchain/report/replay.h"

namespace spatialchain::report {

// replay.json's text parsed; throws std::invalid_argument "replay.json: not JSON: ..." otherwise.
nlohmann::json ParseReplayJson(const std::string& text);

// DecodeReplay of the parsed file; `bytes`: the text's size (ReplayStats::bytes).
ReplayData DecodeReplayJson(const nlohmann::json& j, std::size_t bytes,
                            ReplayStats* stats = nullptr);

}  // namespace spatialchain::report
