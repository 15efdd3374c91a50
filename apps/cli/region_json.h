// Reading a free region from the JSON that `spatialchain region --json` writes (CLI input of
// `alpha`; fuzzed by fuzz/fuzz_region_json.cc).
#pragma once

#include <string>

#include "spatialchain/sos/region.h"

namespace spatialchain::json_io {

// Most half-spaces a region file may hold: `region` writes at most max_planes (500) + 6 box
// planes; the centroid without "center" enumerates vertices in O(rows⁴).
inline constexpr int kMaxRegionPlanes = 1024;

// "A" (rows of 3), "b", optional "center"; other keys ("vertices", "volume", "us", …) are
// ignored. Without "center" the polytope centroid (brute-force vertex enumeration) is the
// scaling centre. Throws std::invalid_argument naming the file.
ConvexRegion ReadRegionJson(const std::string& path);

}  // namespace spatialchain::json_io
