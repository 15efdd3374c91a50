#include "csv.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace spatialchain::report {
namespace {

std::vector<std::string> SplitRecord(const std::string& text, std::size_t* pos) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (; *pos < text.size(); ++*pos) {
    const char c = text[*pos];
    if (quoted) {
      if (c == '"' && *pos + 1 < text.size() && text[*pos + 1] == '"') {
        fields.back() += '"';
        ++*pos;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c == '\n') {
      ++*pos;
      break;
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

}  // namespace

int CsvTable::Column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

CsvTable ParseCsv(const std::string& text, const std::string& name) {
  CsvTable t;
  std::size_t pos = 0;
  if (text.empty()) throw std::invalid_argument(name + ": empty file (expected a CSV header)");
  t.header = SplitRecord(text, &pos);
  for (int line = 2; pos < text.size(); ++line) {
    auto fields = SplitRecord(text, &pos);
    if (fields.size() == 1 && fields[0].empty()) continue;
    if (fields.size() != t.header.size()) {
      throw std::invalid_argument(name + ":" + std::to_string(line) + ": expected " +
                                  std::to_string(t.header.size()) + " fields, got " +
                                  std::to_string(fields.size()));
    }
    t.rows.push_back(std::move(fields));
  }
  return t;
}

CsvTable ReadCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseCsv(ss.str(), path);
}

double ToNumber(const std::string& field) {
  if (field.empty()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size() ? v : NAN;
}

}  // namespace spatialchain::report
