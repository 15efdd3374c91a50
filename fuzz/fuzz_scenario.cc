// Scenario YAML: ParseScenario (robot loading, validation, generators). The scenario's source
// is data/scenarios/, so relative robot paths resolve to the shipped robots.
#include <exception>

#include "fuzz_util.h"
#include "spatialchain/sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const std::string source = std::string(SC_SOURCE_DIR) + "/data/scenarios/fuzz.yaml";
  try {
    spatialchain::ParseScenario(spatialchain::fuzz::AsString(data, size), source);
  } catch (const std::exception&) {
  }
  return 0;
}
