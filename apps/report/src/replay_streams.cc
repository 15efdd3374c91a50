#include "replay_streams.h"

#include <cstring>
#include <stdexcept>

#include "base64.h"

namespace spatialchain::report {
namespace {

template <typename T>
std::string LittleEndian(const std::vector<T>& v) {
  std::string bytes(v.size() * sizeof(T), '\0');
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v[i], sizeof(T));
    for (std::size_t b = 0; b < sizeof(T); ++b) {
      bytes[i * sizeof(T) + b] = static_cast<char>((bits >> (8 * b)) & 0xff);
    }
  }
  return bytes;
}

template <typename T>
std::vector<T> FromLittleEndian(const std::string& bytes, std::size_t count) {
  if (bytes.size() != count * sizeof(T)) {
    throw std::invalid_argument("replay stream: expected " + std::to_string(count * sizeof(T)) +
                                " bytes, got " + std::to_string(bytes.size()));
  }
  std::vector<T> v(count);
  for (std::size_t i = 0; i < count; ++i) {
    std::uint32_t bits = 0;
    for (std::size_t b = 0; b < sizeof(T); ++b) {
      bits |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i * sizeof(T) + b]))
              << (8 * b);
    }
    std::memcpy(&v[i], &bits, sizeof(T));
  }
  return v;
}

template <typename T>
void Put(nlohmann::json* j, const char* type, const std::map<std::string, std::vector<T>>& m) {
  for (const auto& [name, v] : m) {
    (*j)[name] = {{"type", type}, {"count", v.size()}, {"data", Base64Encode(LittleEndian(v))}};
  }
}

}  // namespace

nlohmann::json StreamSet::ToJson() const {
  nlohmann::json j = nlohmann::json::object();
  Put(&j, "f32", f32_);
  Put(&j, "u8", u8_);
  Put(&j, "i16", i16_);
  Put(&j, "u16", u16_);
  Put(&j, "u32", u32_);
  return j;
}

StreamSet StreamSet::FromJson(const nlohmann::json& streams) {
  StreamSet s;
  for (const auto& [name, st] : streams.items()) {
    const std::string type = st.at("type").get<std::string>();
    const std::size_t count = st.at("count").get<std::size_t>();
    const std::string bytes = Base64Decode(st.at("data").get<std::string>());
    if (type == "f32") {
      s.f32_[name] = FromLittleEndian<float>(bytes, count);
    } else if (type == "u8") {
      s.u8_[name] = FromLittleEndian<std::uint8_t>(bytes, count);
    } else if (type == "i16") {
      s.i16_[name] = FromLittleEndian<std::int16_t>(bytes, count);
    } else if (type == "u16") {
      s.u16_[name] = FromLittleEndian<std::uint16_t>(bytes, count);
    } else if (type == "u32") {
      s.u32_[name] = FromLittleEndian<std::uint32_t>(bytes, count);
    } else {
      throw std::invalid_argument("replay stream '" + name + "': unknown type '" + type + "'");
    }
  }
  return s;
}

}  // namespace spatialchain::report
