// Region JSON (input of `alpha --region`): ReadRegionJson, including the vertex enumeration
// without "center".
#include <exception>

#include "fuzz_util.h"
#include "region_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const std::string path = spatialchain::fuzz::ScratchPath(".json");
  spatialchain::fuzz::WriteFile(path, data, size);
  try {
    spatialchain::json_io::ReadRegionJson(path);
  } catch (const std::exception&) {
  }
  return 0;
}
