// Reading and writing point clouds: PCD (ASCII and binary) and plain XYZ text.
//
// Errors (std::runtime_error) name the file and, for text, the line: "cloud.pcd:7: …".
#pragma once

#include <string>

#include "spatialchain/regions/point_cloud.h"

namespace spatialchain {

// What a reader did besides returning the points.
struct CloudReadInfo {
  long points_in_file = 0;      // records in the file
  long non_finite_dropped = 0;  // of them, points with a NaN / inf coordinate (not returned)
};

// PCD v0.7 (and the older header variants PCL reads): FIELDS must contain x, y and z (any
// position, other fields skipped); TYPE F with SIZE 4 or 8 for x/y/z, any TYPE/COUNT and SIZE 1,
// 2, 4 or 8 for the others; DATA ascii or binary. DATA binary_compressed is rejected as
// unsupported. Points with a non-finite coordinate (organised clouds) are dropped and counted in
// `info`. Caps (limits.h): at most kMaxCloudPoints points, kMaxPcdFields fields.
PointCloud ReadPcd(const std::string& path, CloudReadInfo* info = nullptr);

// One point per line: "x y z" separated by blanks (further columns, e.g. colour, are ignored);
// '#' starts a comment; blank lines are skipped. A non-finite coordinate is an error; at most
// kMaxCloudPoints points.
PointCloud ReadXyz(const std::string& path, CloudReadInfo* info = nullptr);

// By extension: ".pcd" → ReadPcd, anything else → ReadXyz.
PointCloud ReadPointCloud(const std::string& path, CloudReadInfo* info = nullptr);

enum class PcdEncoding { kAscii, kBinary };

// Writes FIELDS x y z as doubles (SIZE 8, so a round trip is exact); ASCII uses 17 significant
// digits. Throws std::runtime_error naming the file when it cannot be written.
void WritePcd(const std::string& path, const PointCloud& cloud,
              PcdEncoding encoding = PcdEncoding::kBinary);
void WriteXyz(const std::string& path, const PointCloud& cloud);

}  // namespace spatialchain
