// XYZ text clouds: ReadXyz.
#include <exception>

#include "fuzz_util.h"
#include "spatialchain/regions/point_cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const std::string path = spatialchain::fuzz::ScratchPath(".xyz");
  spatialchain::fuzz::WriteFile(path, data, size);
  try {
    spatialchain::ReadXyz(path);
  } catch (const std::exception&) {
  }
  return 0;
}
