#include "json_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "spatialchain/formulation/input_file.h"

namespace spatialchain::json_io {

nlohmann::json ToJson(const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

nlohmann::json ToJson(const Eigen::MatrixXd& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) j.push_back(ToJson(Eigen::VectorXd(m.row(r).transpose())));
  return j;
}

Eigen::VectorXd VectorFromJson(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array()) throw std::invalid_argument(what + ": expected an array of numbers");
  Eigen::VectorXd v(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number()) {
      throw std::invalid_argument(what + "[" + std::to_string(i) + "]: expected a number");
    }
    v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
    if (!std::isfinite(v[static_cast<Eigen::Index>(i)])) {
      throw std::invalid_argument(what + "[" + std::to_string(i) + "]: not finite");
    }
  }
  return v;
}

Eigen::MatrixXd MatrixFromJson(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array()) throw std::invalid_argument(what + ": expected an array of rows");
  if (j.empty()) return Eigen::MatrixXd(0, 0);
  const auto first = VectorFromJson(j[0], what + "[0]");
  Eigen::MatrixXd m(j.size(), first.size());
  for (std::size_t r = 0; r < j.size(); ++r) {
    const auto row = VectorFromJson(j[r], what + "[" + std::to_string(r) + "]");
    if (row.size() != first.size()) {
      throw std::invalid_argument(what + "[" + std::to_string(r) + "]: expected " +
                                  std::to_string(first.size()) + " columns, got " +
                                  std::to_string(row.size()));
    }
    m.row(static_cast<Eigen::Index>(r)) = row.transpose();
  }
  return m;
}

nlohmann::json ReadJsonFile(const std::string& path) {
  CheckInputFile(path, kMaxJsonFileBytes, "kMaxJsonFileBytes");
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(path + ": not valid JSON: " + e.what());
  }
}

}  // namespace spatialchain::json_io
