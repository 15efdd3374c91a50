// JSON helpers shared by the CLI commands (nlohmann::json stays inside apps/).
#pragma once

#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace spatialchain::json_io {

nlohmann::json ToJson(const Eigen::VectorXd& v);
nlohmann::json ToJson(const Eigen::MatrixXd& m);  // array of rows

// Reads a number array / array of rows; throws std::invalid_argument naming `what`.
Eigen::VectorXd VectorFromJson(const nlohmann::json& j, const std::string& what);
Eigen::MatrixXd MatrixFromJson(const nlohmann::json& j, const std::string& what);

// Reads and parses a JSON file; errors name the file.
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace spatialchain::json_io
