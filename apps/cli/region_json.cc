#include "region_json.h"

#include <stdexcept>

#include "json_io.h"

namespace spatialchain::json_io {

ConvexRegion ReadRegionJson(const std::string& path) {
  const nlohmann::json j = ReadJsonFile(path);  // errors name the file
  try {
    if (!j.is_object()) throw std::invalid_argument("expected a JSON object with \"A\" and \"b\"");
    if (!j.contains("A") || !j.contains("b")) {
      throw std::invalid_argument("expected keys \"A\" (rows of 3) and \"b\"");
    }
    if (j["A"].is_array() && j["A"].size() > static_cast<std::size_t>(kMaxRegionPlanes)) {
      throw std::invalid_argument("A: expected at most " + std::to_string(kMaxRegionPlanes) +
                                  " rows (kMaxRegionPlanes), got " + std::to_string(j["A"].size()));
    }
    const Eigen::MatrixXd A = MatrixFromJson(j["A"], "A");
    const Eigen::VectorXd b = VectorFromJson(j["b"], "b");
    if (A.cols() != 3) {
      throw std::invalid_argument("A: expected rows of 3 numbers, got " + std::to_string(A.cols()));
    }
    if (A.rows() != b.size()) {
      throw std::invalid_argument("expected as many entries in b as rows in A (" +
                                  std::to_string(A.rows()) + "), got " + std::to_string(b.size()));
    }
    if (j.contains("center")) {
      const Eigen::VectorXd c = VectorFromJson(j["center"], "center");
      if (c.size() != 3) throw std::invalid_argument("center: expected 3 numbers");
      return ConvexRegion::FromHalfspaces(A, b, c);
    }
    return ConvexRegion::FromHalfspaces(A, b);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

}  // namespace spatialchain::json_io
