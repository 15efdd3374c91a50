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

namespace {

// The PCD header as read, before its entries are checked against each other.
struct PcdHeader {
  std::vector<std::string> fields, types;
  std::vector<long> sizes, counts;
  long width = -1, height = -1, points = -1;
  std::string data;
  int fields_line = 0, data_line = 0;
};

// Where x, y, z sit in a record: token offsets (ascii) or byte offsets (binary).
struct PcdLayout {
  int xyz[3] = {-1, -1, -1};  // field index
  long values = 0;            // tokens per ascii record
  long token_offset[3] = {0, 0, 0};
  long record = 0;  // bytes per binary record
  long byte_offset[3] = {0, 0, 0};
};

// A line reader over the file's text that keeps the line number for messages.
struct TextCursor {
  const std::string& text;
  std::size_t pos = 0;
  int line_no = 0;
  bool Next(std::string* line) {
    if (pos >= text.size()) return false;
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    *line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    return true;
  }
  std::size_t Rest() const { return pos <= text.size() ? text.size() - pos : 0; }
};

// One header entry `t` (tokens of a line) into `h`; returns false at the DATA line.
bool ReadPcdHeaderEntry(const std::vector<std::string>& t, const std::string& line,
                        const std::string& path, int line_no, PcdHeader* h) {
  const std::string& key = t[0];
  auto counts_of = [&](std::vector<long>* out, const char* what) {
    out->clear();
    for (std::size_t i = 1; i < t.size(); ++i) {
      long v;
      if (!ParseCount(t[i], &v)) {
        Error(path, line_no,
              std::string("expected non-negative integers after ") + what + ", got '" + t[i] + "'");
      }
      out->push_back(v);
    }
  };
  auto single = [&](long* out, long cap, const char* cap_name) {
    if (t.size() != 2 || !ParseCount(t[1], out)) {
      Error(path, line_no,
            "expected one non-negative integer after " + key + ", got '" + Join(t, 1) + "'");
    }
    if (*out > cap) {
      Error(path, line_no,
            "expected " + key + " <= " + std::to_string(cap) + " (" + cap_name + "), got " +
                std::to_string(*out));
    }
  };
  if (key == "VERSION" || key == "VIEWPOINT") return true;
  if (key == "FIELDS" || key == "COLUMNS") {
    if (static_cast<long>(t.size()) - 1 > kMaxPcdFields) {
      Error(path, line_no,
            "expected at most " + std::to_string(kMaxPcdFields) + " FIELDS (kMaxPcdFields), got " +
                std::to_string(t.size() - 1));
    }
    h->fields.assign(t.begin() + 1, t.end());
    h->fields_line = line_no;
  } else if (key == "SIZE") {
    counts_of(&h->sizes, "SIZE");
    for (long v : h->sizes) {
      if (v != 1 && v != 2 && v != 4 && v != 8) {
        Error(path, line_no, "expected SIZE 1, 2, 4 or 8 bytes, got " + std::to_string(v));
      }
    }
  } else if (key == "TYPE") {
    h->types.assign(t.begin() + 1, t.end());
  } else if (key == "COUNT") {
    counts_of(&h->counts, "COUNT");
    for (long v : h->counts) {
      if (v > kMaxPcdFieldCount) {
        Error(path, line_no,
              "expected COUNT <= " + std::to_string(kMaxPcdFieldCount) +
                  " (kMaxPcdFieldCount), got " + std::to_string(v));
      }
    }
  } else if (key == "WIDTH") {
    single(&h->width, kMaxCloudPoints, "kMaxCloudPoints");
  } else if (key == "HEIGHT") {
    single(&h->height, kMaxCloudPoints, "kMaxCloudPoints");
  } else if (key == "POINTS") {
    single(&h->points, kMaxCloudPoints, "kMaxCloudPoints");
  } else if (key == "DATA") {
    if (t.size() != 2) Error(path, line_no, "expected DATA ascii|binary, got '" + line + "'");
    h->data = t[1];
    h->data_line = line_no;
    return false;
  } else {
    Error(path, line_no, "unknown PCD header entry '" + key + "'");
  }
  return true;
}

PcdHeader ReadPcdHeader(const std::string& path, TextCursor* cursor) {
  PcdHeader h;
  std::string line;
  while (cursor->Next(&line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    if (!ReadPcdHeaderEntry(t, line, path, cursor->line_no, &h)) break;
  }
  if (h.data.empty()) Error(path, cursor->line_no, "missing DATA line (end of header not found)");
  return h;
}

// The header's entries against each other: DATA kind and the per-field lists.
void CheckPcdHeader(const std::string& path, PcdHeader* h) {
  const int dl = h->data_line;
  if (h->data == "binary_compressed") {
    Error(path, dl, "DATA binary_compressed is unsupported (use ascii or binary)");
  }
  if (h->data != "ascii" && h->data != "binary") {
    Error(path, dl, "expected DATA ascii or binary, got '" + h->data + "'");
  }
  if (h->fields.empty()) Error(path, dl, "missing FIELDS line");
  const std::size_t nf = h->fields.size();
  if (h->counts.empty()) h->counts.assign(nf, 1);
  if (h->counts.size() != nf) {
    Error(path, dl,
          "expected " + std::to_string(nf) + " COUNT values (one per field), got " +
              std::to_string(h->counts.size()));
  }
  if (h->data == "binary" || !h->sizes.empty() || !h->types.empty()) {
    if (h->sizes.size() != nf || h->types.size() != nf) {
      Error(path, dl,
            "expected SIZE and TYPE with " + std::to_string(nf) +
                " values each (one per field), got " + std::to_string(h->sizes.size()) + " and " +
                std::to_string(h->types.size()));
    }
  }
}

PcdLayout PcdRecordLayout(const std::string& path, const PcdHeader& h) {
  PcdLayout l;
  const std::size_t nf = h.fields.size();
  for (std::size_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (h.fields[i] == std::string(1, static_cast<char>('x' + k))) l.xyz[k] = static_cast<int>(i);
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (l.xyz[k] < 0) {
      Error(path, h.fields_line,
            std::string("expected FIELDS to contain x, y and z, got '") + Join(h.fields, 0) + "'");
    }
    const int i = l.xyz[k];
    if (h.counts[i] != 1) {
      Error(path, h.data_line,
            "expected COUNT 1 for field " + h.fields[i] + ", got " + std::to_string(h.counts[i]));
    }
    if (!h.types.empty() && (h.types[i] != "F" || (h.sizes[i] != 4 && h.sizes[i] != 8))) {
      Error(path, h.data_line,
            "expected field " + h.fields[i] + " of TYPE F with SIZE 4 or 8, got TYPE " +
                h.types[i] + " SIZE " + std::to_string(h.sizes[i]));
    }
  }
  for (long c : h.counts) l.values += c;
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < l.xyz[k]; ++i) l.token_offset[k] += h.counts[i];
  }
  for (std::size_t i = 0; h.data == "binary" && i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (static_cast<int>(i) == l.xyz[k]) l.byte_offset[k] = l.record;
    }
    l.record += h.sizes[i] * h.counts[i];
  }
  return l;
}

// POINTS, else WIDTH × HEIGHT; both given must agree.
void ResolvePcdPoints(const std::string& path, PcdHeader* h) {
  const int dl = h->data_line;
  if (h->points < 0) {
    if (h->width < 0) Error(path, dl, "missing POINTS (and WIDTH)");
    h->points = h->width * (h->height < 0 ? 1 : h->height);
    if (h->points > kMaxCloudPoints) {
      Error(path, dl,
            "WIDTH × HEIGHT = " + std::to_string(h->points) +
                " points, more than kMaxCloudPoints = " + std::to_string(kMaxCloudPoints));
    }
  } else if (h->width >= 0 && h->height >= 0 &&
             h->width * h->height != h->points) {  // both capped: no overflow
    Error(path, dl,
          "POINTS " + std::to_string(h->points) +
              " != WIDTH × HEIGHT = " + std::to_string(h->width * h->height));
  }
}

void ReadPcdAscii(const std::string& path, const PcdHeader& h, const PcdLayout& l,
                  TextCursor* cursor, PointCloud* cloud) {
  // A record is `values` tokens and separators, at least 2 bytes each; no allocation for more
  // points than the file can hold.
  if (static_cast<double>(h.points) * 2.0 * static_cast<double>(l.values) >
      static_cast<double>(cursor->Rest()) + 1.0) {
    Error(path, h.data_line,
          "expected " + std::to_string(h.points) + " points (POINTS), but the " +
              std::to_string(cursor->Rest()) + " bytes after DATA cannot hold them");
  }
  cloud->resize(3, h.points);
  long n = 0;
  std::string line;
  while (cursor->Next(&line)) {
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const int line_no = cursor->line_no;
    if (n >= h.points) {
      Error(path, line_no, "expected " + std::to_string(h.points) + " points (POINTS), got more");
    }
    if (static_cast<long>(t.size()) != l.values) {
      Error(path, line_no,
            "expected " + std::to_string(l.values) + " values per point, got " +
                std::to_string(t.size()));
    }
    for (int k = 0; k < 3; ++k) {
      const std::string& token = t[l.token_offset[k]];
      double v;
      if (!ParseDouble(token, &v)) {
        Error(path, line_no,
              "expected a number for " + h.fields[l.xyz[k]] + ", got '" + token + "'");
      }
      (*cloud)(k, n) = v;
    }
    ++n;
  }
  if (n != h.points) {
    Error(path, cursor->line_no,
          "expected " + std::to_string(h.points) + " points (POINTS), got " + std::to_string(n));
  }
}

void ReadPcdBinary(const std::string& path, const PcdHeader& h, const PcdLayout& l,
                   const TextCursor& cursor, PointCloud* cloud) {
  // Exactly points × record bytes (the caps keep the product far below overflow).
  const std::size_t need = static_cast<std::size_t>(h.points) * static_cast<std::size_t>(l.record);
  if (cursor.Rest() != need) {
    Error(path, h.data_line,
          "expected " + std::to_string(need) + " bytes of binary data (" +
              std::to_string(h.points) + " points × " + std::to_string(l.record) + " bytes), got " +
              std::to_string(cursor.Rest()));
  }
  cloud->resize(3, h.points);
  const char* base = cursor.text.data() + cursor.pos;
  for (long n = 0; n < h.points; ++n) {
    for (int k = 0; k < 3; ++k) {
      const char* p = base + n * l.record + l.byte_offset[k];
      if (h.sizes[l.xyz[k]] == 4) {
        float f;
        std::memcpy(&f, p, 4);
        (*cloud)(k, n) = f;
      } else {
        double d;
        std::memcpy(&d, p, 8);
        (*cloud)(k, n) = d;
      }
    }
  }
}

}  // namespace

PointCloud ReadPcd(const std::string& path, CloudReadInfo* info) {
  const std::string text = ReadAll(path);
  TextCursor cursor{text};
  PcdHeader header = ReadPcdHeader(path, &cursor);
  CheckPcdHeader(path, &header);
  const PcdLayout layout = PcdRecordLayout(path, header);
  ResolvePcdPoints(path, &header);
  PointCloud cloud;
  if (header.data == "ascii") {
    ReadPcdAscii(path, header, layout, &cursor, &cloud);
  } else {
    ReadPcdBinary(path, header, layout, cursor, &cloud);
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
