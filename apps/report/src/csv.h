// A small CSV reader (RFC 4180 quoting) for steps.csv and episodes.csv. Internal.
#pragma once

#include <string>
#include <vector>

namespace spatialchain::report {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // each as long as the header
  int Column(const std::string& name) const;   // -1 when absent
};

// Throws std::invalid_argument naming the file and line of a row with the wrong field count.
CsvTable ReadCsv(const std::string& path);
CsvTable ParseCsv(const std::string& text, const std::string& name);
// The field as a number; NaN when empty or not a number.
double ToNumber(const std::string& field);

}  // namespace spatialchain::report
