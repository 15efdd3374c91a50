// JSON helpers shared by the CLI commands (nlohmann::json stays inside apps/).
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace spatialchain::json_io {

nlohmann::json ToJson(const Eigen::VectorXd& v);
nlohmann::json ToJson(const Eigen::MatrixXd& m);  // array of rows

// Reads a number array / array of rows; throws std::invalid_argument naming `what`.
Eigen::VectorXd VectorFromJson(const nlohmann::json& j, const std::string& what);
Eigen::MatrixXd MatrixFromJson(const nlohmann::json& j, const std::string& what);

// Largest JSON input file (regions, obstacle lists).
inline constexpr std::uintmax_t kMaxJsonFileBytes = 64ull << 20;  // 64 MiB

// Reads and parses a JSON file; errors name the file (a non-regular file or one beyond
// kMaxJsonFileBytes included).
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace spatialchain::json_io
