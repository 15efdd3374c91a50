// Reading and writing point clouds: PCD (ASCII and binary) and plain XYZ text.
//
// Errors (std::runtime_error) name the file and, for text, the line: "cloud.pcd:7: …".
#pragma once

#include <string>

#include "spatialchain/regions/point_cloud.h"

namespace spatialchain {

// PCD v0.7 (and the older header variants PCL reads): FIELDS must contain x, y and z (any
// position, other fields skipped); TYPE F with SIZE 4 or 8 for x/y/z, any TYPE/SIZE/COUNT for
// the others; DATA ascii or binary. DATA binary_compressed is rejected as unsupported. Points
// with a non-finite coordinate (organised clouds) are dropped.
PointCloud ReadPcd(const std::string& path);

// One point per line: "x y z" separated by blanks (further columns, e.g. colour, are ignored);
// '#' starts a comment; blank lines are skipped.
PointCloud ReadXyz(const std::string& path);

// By extension: ".pcd" → ReadPcd, anything else → ReadXyz.
PointCloud ReadPointCloud(const std::string& path);

enum class PcdEncoding { kAscii, kBinary };

// Writes FIELDS x y z as doubles (SIZE 8, so a round trip is exact); ASCII uses 17 significant
// digits. Throws std::runtime_error naming the file when it cannot be written.
void WritePcd(const std::string& path, const PointCloud& cloud,
              PcdEncoding encoding = PcdEncoding::kBinary);
void WriteXyz(const std::string& path, const PointCloud& cloud);

}  // namespace spatialchain
