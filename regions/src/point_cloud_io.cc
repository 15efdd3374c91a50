#include "spatialchain/regions/point_cloud_io.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "spatialchain/regions/limits.h"

namespace spatialchain {

namespace {

[[noreturn]] void Error(const std::string& path, int line, const std::string& what) {
  std::ostringstream msg;
  msg << path;
  if (line > 0) msg << ":" << line;
  msg << ": " << what;
  throw std::runtime_error(msg.str());
}

std::string ReadAll(const std::string& path) {
  {
    std::error_code ec;
    const bool exists = std::filesystem::exists(path, ec);
    if (exists && !std::filesystem::is_regular_file(path, ec)) Error(path, 0, "not a regular file");
    if (exists && std::filesystem::file_size(path, ec) > kMaxCloudFileBytes) {
      Error(
          path, 0,
          "larger than " + std::to_string(kMaxCloudFileBytes >> 20) + " MiB (kMaxCloudFileBytes)");
    }
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) Error(path, 0, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  std::string t;
  while (in >> t) out.push_back(t);
  return out;
}

bool ParseDouble(const std::string& token, double* value) {
  const char* begin = token.c_str();
  char* end = nullptr;
  *value = std::strtod(begin, &end);
  return end != begin && *end == '\0';
}

bool ParseCount(const std::string& token, long* value) {
  const char* begin = token.c_str();
  char* end = nullptr;
  const long v = std::strtol(begin, &end, 10);
  if (end == begin || *end != '\0' || v < 0) return false;
  *value = v;
  return true;
}

std::string Join(const std::vector<std::string>& t, std::size_t from) {
  std::string s;
  for (std::size_t i = from; i < t.size(); ++i) s += (i > from ? " " : "") + t[i];
  return s;
}

}  // namespace

PointCloud ReadPcd(const std::string& path, CloudReadInfo* info) {
  const std::string text = ReadAll(path);
  std::vector<std::string> fields, types;
  std::vector<long> sizes, counts;
  long width = -1, height = -1, points = -1;
  std::string data;
  int line_no = 0, data_line = 0;
  std::size_t pos = 0;
  int fields_line = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const std::string& key = t[0];
    auto counts_of = [&](std::vector<long>* out, const char* what) {
      out->clear();
      for (std::size_t i = 1; i < t.size(); ++i) {
        long v;
        if (!ParseCount(t[i], &v)) {
          Error(
              path, line_no,
              std::string("expected non-negative integers after ") + what + ", got '" + t[i] + "'");
        }
        out->push_back(v);
      }
    };
    auto single = [&](long* out) {
      if (t.size() != 2 || !ParseCount(t[1], out)) {
        Error(path, line_no,
              "expected one non-negative integer after " + key + ", got '" + Join(t, 1) + "'");
      }
    };
    auto at_most = [&](long v, long cap, const char* name) {
      if (v > cap) {
        Error(path, line_no,
              "expected " + key + " <= " + std::to_string(cap) + " (" + name + "), got " +
                  std::to_string(v));
      }
    };
    if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (static_cast<long>(t.size()) - 1 > kMaxPcdFields) {
        Error(path, line_no,
              "expected at most " + std::to_string(kMaxPcdFields) +
                  " FIELDS (kMaxPcdFields), got " + std::to_string(t.size() - 1));
      }
      fields.assign(t.begin() + 1, t.end());
      fields_line = line_no;
    } else if (key == "SIZE") {
      counts_of(&sizes, "SIZE");
      for (long v : sizes) {
        if (v != 1 && v != 2 && v != 4 && v != 8) {
          Error(path, line_no, "expected SIZE 1, 2, 4 or 8 bytes, got " + std::to_string(v));
        }
      }
    } else if (key == "TYPE") {
      types.assign(t.begin() + 1, t.end());
    } else if (key == "COUNT") {
      counts_of(&counts, "COUNT");
      for (long v : counts) at_most(v, kMaxPcdFieldCount, "kMaxPcdFieldCount");
    } else if (key == "WIDTH") {
      single(&width);
      at_most(width, kMaxCloudPoints, "kMaxCloudPoints");
    } else if (key == "HEIGHT") {
      single(&height);
      at_most(height, kMaxCloudPoints, "kMaxCloudPoints");
    } else if (key == "POINTS") {
      single(&points);
      at_most(points, kMaxCloudPoints, "kMaxCloudPoints");
    } else if (key == "DATA") {
      if (t.size() != 2) Error(path, line_no, "expected DATA ascii|binary, got '" + line + "'");
      data = t[1];
      data_line = line_no;
      break;
    } else {
      Error(path, line_no, "unknown PCD header entry '" + key + "'");
    }
  }
  if (data.empty()) Error(path, line_no, "missing DATA line (end of header not found)");
  if (data == "binary_compressed") {
    Error(path, data_line, "DATA binary_compressed is unsupported (use ascii or binary)");
  }
  if (data != "ascii" && data != "binary") {
    Error(path, data_line, "expected DATA ascii or binary, got '" + data + "'");
  }
  if (fields.empty()) Error(path, data_line, "missing FIELDS line");
  const std::size_t nf = fields.size();
  if (counts.empty()) counts.assign(nf, 1);
  if (counts.size() != nf) {
    Error(path, data_line,
          "expected " + std::to_string(nf) + " COUNT values (one per field), got " +
              std::to_string(counts.size()));
  }
  if (data == "binary" || !sizes.empty() || !types.empty()) {
    if (sizes.size() != nf || types.size() != nf) {
      Error(path, data_line,
            "expected SIZE and TYPE with " + std::to_string(nf) +
                " values each (one per field), got " + std::to_string(sizes.size()) + " and " +
                std::to_string(types.size()));
    }
  }
  int xyz[3] = {-1, -1, -1};
  for (std::size_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (fields[i] == std::string(1, static_cast<char>('x' + k))) xyz[k] = static_cast<int>(i);
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (xyz[k] < 0) {
      Error(path, fields_line,
            std::string("expected FIELDS to contain x, y and z, got '") + Join(fields, 0) + "'");
    }
    const int i = xyz[k];
    if (counts[i] != 1) {
      Error(path, data_line,
            "expected COUNT 1 for field " + fields[i] + ", got " + std::to_string(counts[i]));
    }
    if (!types.empty() && (types[i] != "F" || (sizes[i] != 4 && sizes[i] != 8))) {
      Error(path, data_line,
            "expected field " + fields[i] + " of TYPE F with SIZE 4 or 8, got TYPE " + types[i] +
                " SIZE " + std::to_string(sizes[i]));
    }
  }
  if (points < 0) {
    if (width < 0) Error(path, data_line, "missing POINTS (and WIDTH)");
    points = width * (height < 0 ? 1 : height);
    if (points > kMaxCloudPoints) {
      Error(path, data_line,
            "WIDTH × HEIGHT = " + std::to_string(points) +
                " points, more than kMaxCloudPoints = " + std::to_string(kMaxCloudPoints));
    }
  } else if (width >= 0 && height >= 0 && width * height != points) {  // both capped: no overflow
    Error(path, data_line,
          "POINTS " + std::to_string(points) +
              " != WIDTH × HEIGHT = " + std::to_string(width * height));
  }

  long values = 0;
  for (long c : counts) values += c;
  // ASCII: a record is `values` tokens and separators, at least 2 bytes each; no allocation for
  // more points than the file can hold.
  const std::size_t rest = pos <= text.size() ? text.size() - pos : 0;
  if (data == "ascii" && static_cast<double>(points) * 2.0 * static_cast<double>(values) >
                             static_cast<double>(rest) + 1.0) {
    Error(path, data_line,
          "expected " + std::to_string(points) + " points (POINTS), but the " +
              std::to_string(rest) + " bytes after DATA cannot hold them");
  }
  // Binary: the record layout, and exactly points × record bytes (the caps keep the product
  // far below overflow).
  long record = 0, field_offset[3] = {0, 0, 0};
  for (std::size_t i = 0; data == "binary" && i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (static_cast<int>(i) == xyz[k]) field_offset[k] = record;
    }
    record += sizes[i] * counts[i];
  }
  if (data == "binary") {
    const std::size_t need = static_cast<std::size_t>(points) * static_cast<std::size_t>(record);
    if (rest != need) {
      Error(path, data_line,
            "expected " + std::to_string(need) + " bytes of binary data (" +
                std::to_string(points) + " points × " + std::to_string(record) + " bytes), got " +
                std::to_string(rest));
    }
  }
  PointCloud cloud(3, points);
  if (data == "ascii") {
    // Token offset of x, y, z within a record.
    long offset[3];
    for (int k = 0; k < 3; ++k) {
      offset[k] = 0;
      for (int i = 0; i < xyz[k]; ++i) offset[k] += counts[i];
    }
    long n = 0;
    while (pos < text.size()) {
      std::size_t eol = text.find('\n', pos);
      if (eol == std::string::npos) eol = text.size();
      const std::string line = text.substr(pos, eol - pos);
      pos = eol + 1;
      ++line_no;
      const std::vector<std::string> t = Tokens(line);
      if (t.empty()) continue;
      if (n >= points) {
        Error(path, line_no, "expected " + std::to_string(points) + " points (POINTS), got more");
      }
      if (static_cast<long>(t.size()) != values) {
        Error(path, line_no,
              "expected " + std::to_string(values) + " values per point, got " +
                  std::to_string(t.size()));
      }
      for (int k = 0; k < 3; ++k) {
        double v;
        if (!ParseDouble(t[offset[k]], &v)) {
          Error(path, line_no,
                "expected a number for " + fields[xyz[k]] + ", got '" + t[offset[k]] + "'");
        }
        cloud(k, n) = v;
      }
      ++n;
    }
    if (n != points) {
      Error(path, line_no,
            "expected " + std::to_string(points) + " points (POINTS), got " + std::to_string(n));
    }
  } else {
    const char* base = text.data() + pos;
    for (long n = 0; n < points; ++n) {
      for (int k = 0; k < 3; ++k) {
        const char* p = base + n * record + field_offset[k];
        if (sizes[xyz[k]] == 4) {
          float f;
          std::memcpy(&f, p, 4);
          cloud(k, n) = f;
        } else {
          double d;
          std::memcpy(&d, p, 8);
          cloud(k, n) = d;
        }
      }
    }
  }
  const long before = static_cast<long>(cloud.cols());
  RemoveNonFinite(&cloud);
  if (info != nullptr) {
    info->points_in_file = before;
    info->non_finite_dropped = before - static_cast<long>(cloud.cols());
  }
  return cloud;
}

PointCloud ReadXyz(const std::string& path, CloudReadInfo* info) {
  const std::string text = ReadAll(path);
  std::vector<Eigen::Vector3d> pts;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    if (t.size() < 3) Error(path, line_no, "expected 'x y z', got '" + Join(t, 0) + "'");
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      if (!ParseDouble(t[k], &p[k]) || !std::isfinite(p[k])) {
        Error(path, line_no,
              std::string("expected a finite number for ") + static_cast<char>('x' + k) +
                  ", got '" + t[k] + "'");
      }
    }
    if (static_cast<long>(pts.size()) >= kMaxCloudPoints) {
      Error(path, line_no,
            "more than kMaxCloudPoints = " + std::to_string(kMaxCloudPoints) + " points");
    }
    pts.push_back(p);
  }
  if (info != nullptr) *info = CloudReadInfo{static_cast<long>(pts.size()), 0};
  PointCloud cloud(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) cloud.col(static_cast<Eigen::Index>(i)) = pts[i];
  return cloud;
}

PointCloud ReadPointCloud(const std::string& path, CloudReadInfo* info) {
  const std::size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == "pcd" ? ReadPcd(path, info) : ReadXyz(path, info);
}

void WritePcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding) {
  std::ofstream out(path, std::ios::binary);
  if (!out) Error(path, 0, "cannot open file for writing");
  const long n = static_cast<long>(cloud.cols());
  out << "# .PCD v0.7 - Point Cloud Data file format (spatialchain)\n"
      << "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\n"
      << "WIDTH " << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\n";
  if (encoding == PcdEncoding::kAscii) {
    out << "DATA ascii\n" << std::setprecision(17);
    for (long i = 0; i < n; ++i) {
      out << cloud(0, i) << " " << cloud(1, i) << " " << cloud(2, i) << "\n";
    }
  } else {
    out << "DATA binary\n";
    // Matrix3Xd is column-major: the points are already packed x y z doubles.
    out.write(reinterpret_cast<const char*>(cloud.data()),
              static_cast<std::streamsize>(sizeof(double) * 3 * n));
  }
  if (!out) Error(path, 0, "write failed");
}

void WriteXyz(const std::string& path, const PointCloud& cloud) {
  std::ofstream out(path);
  if (!out) Error(path, 0, "cannot open file for writing");
  out << std::setprecision(17);
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    out << cloud(0, i) << " " << cloud(1, i) << " " << cloud(2, i) << "\n";
  }
  if (!out) Error(path, 0, "write failed");
}

}  // namespace spatialchain
