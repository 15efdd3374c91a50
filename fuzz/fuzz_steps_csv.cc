// steps.csv of `audit`: ReadStepsCsv. The first byte picks the robot's joint count (0–15), the
// rest is the CSV.
#include <exception>

#include "fuzz_util.h"
#include "spatialchain/sim/audit.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const std::string path = spatialchain::fuzz::ScratchPath(".csv");
  spatialchain::fuzz::WriteFile(path, data + 1, size - 1);
  try {
    spatialchain::ReadStepsCsv(path, data[0] % 16);
  } catch (const std::exception&) {
  }
  return 0;
}
