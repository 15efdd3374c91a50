#include "spatialchain/report/experiment_rows.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "spatialchain/report/intervals.h"

namespace spatialchain::report {

void WriteExperimentRows(const std::vector<ExperimentRowRecord>& rows, const std::string& path) {
  nlohmann::json j = {{"format", "spatialchain-experiment-rows"}, {"version", 1}};
  j["rows"] = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json q = nlohmann::json::array();
    for (int k = 0; k <= 100 && !r.step_ms.empty(); ++k)
      q.push_back(QuantileOf(r.step_ms, k / 100.0));
    j["rows"].push_back({{"protocol", r.protocol},
                         {"controller", r.controller},
                         {"backend", r.backend},
                         {"density", r.density},
                         {"period_ms", r.period_ms},
                         {"steps", r.step_ms.size()},
                         {"step_ms_quantiles", q}});
  }
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << j.dump(1) << "\n";
}

std::string EpisodeFolderName(const std::string& controller, const std::string& backend,
                              double density, int pair, int rep) {
  const std::string d = density > 0 ? fmt::format("-d{:g}", density) : "";
  return fmt::format("episodes/{}-{}{}-p{}-r{:02d}", controller, backend, d, pair, rep);
}

}  // namespace spatialchain::report
