// Assembles a self-contained page: an embedded template (apps/report/assets) with the
// stylesheet, the Debian JavaScript libraries, the page's data and its script inlined.
#pragma once

#include <string>
#include <vector>

#include "spatialchain/report/report.h"

namespace spatialchain::report {

// The text of an embedded asset (file name under apps/report/assets); throws when unknown.
const std::string& Asset(const std::string& name);

struct PageParts {
  std::string template_asset;  // e.g. "episode.html"
  std::string title;
  std::string data_json;             // inlined as <script type="application/json" id="sc-data">
  std::vector<std::string> scripts;  // assets run after the libraries, in order
};

// Throws std::runtime_error naming the Debian package when a library file is missing.
std::string BuildPage(const PageParts& parts, const ReportOptions& options);

std::string ReadFile(const std::string& path);                     // throws std::invalid_argument
void WriteFile(const std::string& path, const std::string& text);  // throws std::runtime_error
std::string HtmlEscape(const std::string& text);
// Makes text safe inside a <script> element ("</" → "<\/", valid in JSON and JS strings).
std::string ScriptSafe(std::string text);

}  // namespace spatialchain::report
