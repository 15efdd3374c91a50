// Where the CLI finds the project's data when no path is given.
#pragma once

#include <string>

namespace spatialchain {

// "data/..." relative to the working directory when it exists there, else relative to the
// source tree this binary was built from.
std::string DataPath(const std::string& relative);
std::string DefaultRobotPath();  // data/robots/gen3_mobile.urdf

}  // namespace spatialchain
