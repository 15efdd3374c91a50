// The message of the std::invalid_argument that f throws ("" when it throws none): the tests of
// error messages that must name the file and the field.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace spatialchain::testing_util {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace spatialchain::testing_util
