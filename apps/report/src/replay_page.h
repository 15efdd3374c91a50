// How the episode page carries replay.json: the first frame must not wait for the parse of the
// whole page, so the bulky per-tick streams (cloud, region vertices and triangles: ~95 % of the
// bytes) go to the end of the document and the early part keeps only their first tick. Internal
// to sc_report; the page format is not a file format (README "File formats" is replay.json).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace spatialchain::report {

// Chunks of the late streams' base64: the page parses many short elements much faster than one
// of 10 MB (measured: ~1.5 s instead of ~2 s here). A multiple of 4: each chunk decodes alone.
constexpr std::size_t kLateChunkChars = 1u << 16;

struct LateStream {
  std::string name;                 // stream name in replay.json ("cloud", ...)
  std::vector<std::string> chunks;  // the whole stream's base64 (as in replay.json), cut
};

struct PageReplay {
  // replay.json where each late stream holds only the values tick 0 needs (its cloud, the region
  // set in force) and "late" maps each late stream to {"type", "count", "chunks"} of the whole.
  nlohmann::json early;
  std::vector<LateStream> late;
};

// `replay` must have passed DecodeReplay (consistent counts); throws std::invalid_argument
// otherwise.
PageReplay SplitReplayForPage(nlohmann::json replay);

}  // namespace spatialchain::report
