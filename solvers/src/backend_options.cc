#include "backend_options.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace spatialchain::internal {

void RejectUnknownOptions(const SolverOptions& options, const std::string& id,
                          const char* const* known, std::size_t count) {
  const std::string prefix = id + ".";
  for (const auto& [key, value] : options.backend) {
    if (key.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string name = key.substr(prefix.size());
    bool found = false;
    for (std::size_t i = 0; i < count; ++i) found = found || name == known[i];
    if (!found) {
      std::string list;
      for (std::size_t i = 0; i < count; ++i) list += (i == 0 ? "" : ", ") + prefix + known[i];
      throw std::invalid_argument("unknown option '" + key + "' for backend '" + id +
                                  "' (known: " + list + ")");
    }
  }
}

double FiniteNumberOption(const SolverOptions& options, const std::string& id, const char* name,
                          double fallback, double min, bool inclusive) {
  const double v = options.BackendOption(id, name, fallback);
  const bool in_range = inclusive ? v >= min : v > min;
  if (!in_range || !std::isfinite(v)) {
    std::ostringstream os;
    os << "option '" << id << "." << name << "': expected a finite number "
       << (inclusive ? ">= " : "> ") << min << ", got " << v;
    throw std::invalid_argument(os.str());
  }
  return v;
}

}  // namespace spatialchain::internal
