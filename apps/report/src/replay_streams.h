// Named typed arrays of replay.json, each stored as {"type", "count", "data": base64 of the
// little-endian values}. Internal to sc_report.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace spatialchain::report {

class StreamSet {
 public:
  std::vector<float>& f32(const std::string& name) { return f32_[name]; }
  std::vector<std::uint8_t>& u8(const std::string& name) { return u8_[name]; }
  std::vector<std::int16_t>& i16(const std::string& name) { return i16_[name]; }
  std::vector<std::uint16_t>& u16(const std::string& name) { return u16_[name]; }
  std::vector<std::uint32_t>& u32(const std::string& name) { return u32_[name]; }

  nlohmann::json ToJson() const;
  // Reads every stream of `streams`; throws std::invalid_argument on a bad type or count.
  static StreamSet FromJson(const nlohmann::json& streams);

 private:
  std::map<std::string, std::vector<float>> f32_;
  std::map<std::string, std::vector<std::uint8_t>> u8_;
  std::map<std::string, std::vector<std::int16_t>> i16_;
  std::map<std::string, std::vector<std::uint16_t>> u16_;
  std::map<std::string, std::vector<std::uint32_t>> u32_;
};

}  // namespace spatialchain::report
