#include "spatialchain/sim/paths.h"

#include <fstream>

#ifndef SC_SOURCE_DIR
#define SC_SOURCE_DIR "."
#endif

namespace spatialchain {

std::string DataPath(const std::string& relative) {
  const std::string local = "data/" + relative;
  if (std::ifstream(local).good()) return local;
  return std::string(SC_SOURCE_DIR) + "/data/" + relative;
}

std::string DefaultRobotPath() { return DataPath("robots/gen3_mobile.urdf"); }

}  // namespace spatialchain
