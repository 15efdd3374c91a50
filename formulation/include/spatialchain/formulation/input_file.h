// The checks every input loader makes before reading a file: a regular file (not a device or a
// FIFO, which would never end) and no larger than the loader's cap. A missing file passes (the
// loader's own open then names it).
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace spatialchain {

// Throws std::invalid_argument "<path>: not a regular file" or "<path>: larger than N MiB
// (<cap_name>)".
inline void CheckInputFile(const std::string& path, std::uintmax_t max_bytes,
                           const std::string& cap_name) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::invalid_argument(path + ": not a regular file");
  }
  if (std::filesystem::file_size(path, ec) > max_bytes) {
    throw std::invalid_argument(path + ": larger than " + std::to_string(max_bytes >> 20) +
                                " MiB (" + cap_name + ")");
  }
}

}  // namespace spatialchain
