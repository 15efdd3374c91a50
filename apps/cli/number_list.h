// Comma-separated number options of the CLI (--pose, --segment, --bounds, ...).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace spatialchain::cli {

// "a,b,c" → exactly `n` finite numbers, else a UsageError naming `option` and the expected
// `form` (e.g. "x,y,z").
std::vector<double> ParseNumberList(const std::string& text, std::size_t n,
                                    const std::string& option, const std::string& form);

}  // namespace spatialchain::cli
