#include "number_list.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "command.h"

namespace spatialchain::cli {

std::vector<double> ParseNumberList(const std::string& text, std::size_t n,
                                    const std::string& option, const std::string& form) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) {
      throw UsageError(option + ": expected " + std::to_string(n) + " comma-separated numbers " +
                       form + ", got '" + text + "'");
    }
    out.push_back(v);
  }
  if (out.size() != n) {
    throw UsageError(option + ": expected " + std::to_string(n) + " comma-separated numbers " +
                     form + ", got " + std::to_string(out.size()) + " in '" + text + "'");
  }
  return out;
}

}  // namespace spatialchain::cli
