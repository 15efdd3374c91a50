// Shared by the fuzz targets: the loaders read files, so each input is written to a scratch
// file of this process first. Expected errors (std::exception) are the loaders' answer to bad
// input; anything else — a crash, a sanitizer report, a hang, a memory blow-up — is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace spatialchain::fuzz {

// A path in $TMPDIR (default /tmp) unique to this process, ending in `suffix`.
inline std::string ScratchPath(const std::string& suffix) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/sc_fuzz_" +
         std::to_string(getpid()) + suffix;
}

inline void WriteFile(const std::string& path, const uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();  // the scratch folder must be writable
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

inline std::string AsString(const uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace spatialchain::fuzz
