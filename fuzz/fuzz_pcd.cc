// PCD clouds (ASCII and binary headers and data): ReadPcd.
#include <exception>

#include "fuzz_util.h"
#include "spatialchain/regions/point_cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const std::string path = spatialchain::fuzz::ScratchPath(".pcd");
  spatialchain::fuzz::WriteFile(path, data, size);
  try {
    spatialchain::ReadPcd(path);
  } catch (const std::exception&) {
  }
  return 0;
}
