// Size caps of the point-cloud readers (point_cloud_io.h): a file claiming more is an error
// naming the file and the field, before anything is allocated. README "File formats".
#pragma once

#include <cstdint>

namespace spatialchain {

// Points of one cloud file (PCD POINTS / WIDTH × HEIGHT, XYZ lines): 10 million points are
// 240 MB as doubles.
inline constexpr long kMaxCloudPoints = 10'000'000;
// Bytes of one cloud file (10⁷ ASCII points with colour fit); devices and FIFOs are refused.
inline constexpr std::uintmax_t kMaxCloudFileBytes = 1ull << 30;  // 1 GiB
// Fields of one PCD point record (FIELDS), and COUNT of one field.
inline constexpr long kMaxPcdFields = 256;
inline constexpr long kMaxPcdFieldCount = 4096;

}  // namespace spatialchain
