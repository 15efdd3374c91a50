#include "ablation_io.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace spatialchain::ablation {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Fnv1a64Hex(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<nlohmann::json> ReadLines(const std::string& dir) {
  std::vector<std::string> files;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && name.rfind("episodes", 0) == 0 &&
          e.path().extension() == ".jsonl") {
        files.push_back(e.path().string());
      }
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<nlohmann::json> lines;
  for (const std::string& f : files) {
    const std::string text = ReadText(f);
    std::size_t begin = 0, number = 1;
    for (std::size_t nl = text.find('\n'); nl != std::string::npos;
         begin = nl + 1, nl = text.find('\n', begin), ++number) {
      if (nl == begin) continue;
      nlohmann::json j =
          nlohmann::json::parse(text.begin() + begin, text.begin() + nl, nullptr, false);
      const auto is = [&](const char* key, bool (json::*test)() const) {
        return j.is_object() && j.contains(key) && (j.at(key).*test)();
      };
      if (j.is_discarded() || !is("cell_index", &json::is_number_unsigned) ||
          !is("episode_index", &json::is_number_unsigned) || !is("cell", &json::is_string) ||
          !is("episode", &json::is_string)) {
        throw std::invalid_argument(f + ":" + std::to_string(number) +
                                    ": not an episode line of an ablation run");
      }
      lines.push_back(std::move(j));
    }
  }
  return lines;
}

void TruncatePartialLine(const std::string& path) {
  if (!fs::exists(path)) return;
  const std::string text = ReadText(path);
  const std::size_t nl = text.rfind('\n');
  const std::size_t keep = nl == std::string::npos ? 0 : nl + 1;
  if (keep != text.size()) fs::resize_file(path, keep);
}

nlohmann::json ReadManifest(const std::string& dir) {
  const std::string path = dir + "/" + kManifest;
  if (!fs::exists(path)) return nullptr;
  nlohmann::json j = nlohmann::json::parse(ReadText(path), nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != kFormat ||
      !j.contains("hash") || !j.contains("grid")) {
    throw std::invalid_argument(path + ": not the grid record of an ablation run");
  }
  return j;
}

}  // namespace spatialchain::ablation
