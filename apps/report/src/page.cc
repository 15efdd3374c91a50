#include "page.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "assets.h"

namespace spatialchain::report {
namespace {

struct Library {
  const char* package;
  const char* path;  // under ReportOptions::javascript_dir
  bool plots;        // Chart.js (else three.js)
};

// three r111 (Debian 12): the classic examples/js builds attach to the global THREE.
const Library kLibraries[] = {
    {"libjs-three", "three/build/three.min.js", false},
    {"libjs-three", "three/examples/js/controls/OrbitControls.js", false},
    {"libjs-three", "three/examples/js/math/ConvexHull.js", false},
    {"libjs-three", "three/examples/js/geometries/ConvexGeometry.js", false},
    {"libjs-chart.js", "chart.js/chart.min.js", true},
};

// The <script> elements of the three.js libraries (plots false) or of Chart.js (plots true).
std::string LibraryScripts(const ReportOptions& o, bool plots) {
  std::string out;
  for (const Library& lib : kLibraries) {
    if (lib.plots != plots) continue;
    const std::string path = o.javascript_dir + "/" + lib.path;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      throw std::runtime_error("report: " + path + " not found: install the Debian package " +
                               lib.package + " (scripts/install-deps.sh)");
    }
    std::stringstream ss;
    ss << in.rdbuf();
    out += "<script>/* " + std::string(lib.path) + " (Debian " + lib.package + ") */\n" +
           ScriptSafe(ss.str()) + "\n</script>\n";
  }
  return out;
}

}  // namespace

const std::string& Asset(const std::string& name) {
  static const std::map<std::string, std::string> assets = [] {
    std::map<std::string, std::string> m;
    for (const EmbeddedAsset* a = EmbeddedAssets(); a->name != nullptr; ++a) m[a->name] = a->text;
    return m;
  }();
  auto it = assets.find(name);
  if (it == assets.end()) throw std::logic_error("report: no embedded asset '" + name + "'");
  return it->second;
}

namespace {

std::string ScriptAssets(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& s : names) out += "<script>\n" + ScriptSafe(Asset(s)) + "\n</script>\n";
  return out;
}

std::string DataScript(const DataBlock& b) {
  return "<script type=\"" + b.type + "\" id=\"" + b.id + "\">" + ScriptSafe(b.text) +
         "</script>\n";
}

}  // namespace

std::string BuildPage(const PageParts& parts, const ReportOptions& options) {
  std::string late_data;
  for (const DataBlock& b : parts.late_data) late_data += DataScript(b);
  const std::string three = LibraryScripts(options, false), chart = LibraryScripts(options, true);
  const std::map<std::string, std::string> values = {
      {"TITLE", HtmlEscape(parts.title)},
      {"STYLE", Asset("report.css")},
      {"GUARD", "<script>\n" + ScriptSafe(Asset("guard.js")) + "\n</script>"},
      {"LIBS", three + chart},
      {"LIBS_3D", three},
      {"LIBS_PLOTS", chart},
      {"DATA", DataScript({"sc-data", "application/json", parts.data_json})},
      {"SCRIPTS", ScriptAssets(parts.scripts)},
      {"LATE_DATA", late_data},
      {"LATE_SCRIPTS", ScriptAssets(parts.late_scripts)}};
  // One pass over the template: inserted text is never searched for placeholders.
  const std::string& t = Asset(parts.template_asset);
  std::string out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t a = t.find("@SC_", pos);
    const std::size_t b = a == std::string::npos ? a : t.find('@', a + 4);
    if (b == std::string::npos) break;
    auto it = values.find(t.substr(a + 4, b - a - 4));
    if (it == values.end())
      throw std::logic_error("report: unknown placeholder in " + parts.template_asset);
    out.append(t, pos, a - pos);
    out += it->second;
    pos = b + 1;
  }
  out.append(t, pos, std::string::npos);
  return out;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << text;
  if (!out) throw std::runtime_error(path + ": write failed");
}

std::string HtmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string ScriptSafe(std::string text) {
  for (std::size_t p = text.find("</"); p != std::string::npos; p = text.find("</", p + 3)) {
    text.replace(p, 2, "<\\/");
  }
  return text;
}

}  // namespace spatialchain::report
