// Shape SPEC strings of the CLI (`alpha --shape`): Shape::Parse, and Spec() of what it accepts.
#include <exception>

#include "fuzz_util.h"
#include "spatialchain/formulation/shape.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  try {
    const spatialchain::Shape s =
        spatialchain::Shape::Parse(spatialchain::fuzz::AsString(data, size));
    (void)s.Spec();
  } catch (const std::exception&) {
  }
  return 0;
}
