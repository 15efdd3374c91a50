// Base64 (RFC 4648, with padding) for the typed-array streams of replay.json.
#pragma once

#include <string>

namespace spatialchain::report {

std::string Base64Encode(const std::string& bytes);
// Throws std::invalid_argument on a character outside the alphabet or a bad length.
std::string Base64Decode(const std::string& text);

}  // namespace spatialchain::report
