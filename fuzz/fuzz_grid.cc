// Ablation grid files (`spatialchain ablate --grid`): ParseAblationGrid, without reading files.
#include <exception>

#include "fuzz_util.h"
#include "spatialchain/sim/ablation_grid.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  try {
    (void)spatialchain::ParseAblationGrid(spatialchain::fuzz::AsString(data, size), "grid.yaml");
  } catch (const std::exception&) {
  }
  return 0;
}
