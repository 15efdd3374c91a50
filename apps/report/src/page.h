// Assembles a self-contained page: an embedded template (apps/report/assets) with the
// stylesheet, the Debian JavaScript libraries, the page's data and its script inlined. The HTML
// parser runs each script as it reaches it, so a template can draw something before the parse
// of bulky data placed after it (@SC_LATE_DATA@, @SC_LATE_SCRIPTS@).
#pragma once

#include <string>
#include <vector>

#include "spatialchain/report/report.h"

namespace spatialchain::report {

// The text of an embedded asset (file name under apps/report/assets); throws when unknown.
const std::string& Asset(const std::string& name);

// Inlined as <script type="TYPE" id="ID">TEXT</script> (TEXT made ScriptSafe).
struct DataBlock {
  std::string id, type, text;
};

struct PageParts {
  std::string template_asset;  // e.g. "episode.html"
  std::string title;
  std::string data_json;             // inlined as <script type="application/json" id="sc-data">
  std::vector<std::string> scripts;  // assets run after the libraries, in order
  std::vector<DataBlock> late_data;  // @SC_LATE_DATA@
  std::vector<std::string> late_scripts;  // @SC_LATE_SCRIPTS@: assets run after late_data
};

// Placeholders: TITLE, STYLE, GUARD, LIBS (all libraries), LIBS_3D (three.js and its examples),
// LIBS_PLOTS (Chart.js), DATA, SCRIPTS, LATE_DATA, LATE_SCRIPTS. Throws std::runtime_error naming
// the Debian package when a library file is missing.
std::string BuildPage(const PageParts& parts, const ReportOptions& options);

std::string ReadFile(const std::string& path);                     // throws std::invalid_argument
void WriteFile(const std::string& path, const std::string& text);  // throws std::runtime_error
std::string HtmlEscape(const std::string& text);
// Makes text safe inside a <script> element ("</" → "<\/", valid in JSON and JS strings).
std::string ScriptSafe(std::string text);

}  // namespace spatialchain::report
