// A URDF and its sidecar: ParseRobotModel. The input is the URDF, optionally followed by a line
// "---sidecar---" and the sidecar YAML.
#include <exception>

#include "fuzz_util.h"
#include "spatialchain/formulation/robot_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text = spatialchain::fuzz::AsString(data, size);
  const std::string separator = "\n---sidecar---\n";
  const std::size_t cut = text.find(separator);
  const std::string urdf = text.substr(0, cut);
  const std::string sidecar = cut == std::string::npos ? "" : text.substr(cut + separator.size());
  try {
    spatialchain::ParseRobotModel(urdf, "fuzz.urdf", "", sidecar, "fuzz.sidecar.yaml");
  } catch (const std::exception&) {
  }
  return 0;
}
