// The ablation page (table.json of `spatialchain merge`): detection, every cell with its
// intervals and the baseline marker in the page's data, escaping of hostile names, and the
// errors for a table.json of another format or shape.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/error_of.h"
#include "page.h"
#include "report_fixture.h"
#include "spatialchain/report/report.h"

namespace spatialchain::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sc_ablation_page_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

json PageData(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"sc-data\">";
  const std::size_t a = html.find(open), b = html.find("</script>", a);
  EXPECT_NE(a, std::string::npos);
  std::string text = html.substr(a + open.size(), b - a - open.size());
  for (std::size_t p = text.find("<\\/"); p != std::string::npos; p = text.find("<\\/", p)) {
    text.replace(p, 3, "</");
  }
  return json::parse(text);
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

void ExpectSameNumberOrNull(const json& page, const json& table, const std::string& what) {
  if (table.is_number()) {
    ASSERT_TRUE(page.is_number()) << what;
    EXPECT_DOUBLE_EQ(page.get<double>(), table.get<double>()) << what;
  } else {
    EXPECT_TRUE(page.is_null()) << what << ": " << page;
  }
}

TEST(AblationReport, EveryCellWithIntervalsAndTheBaseline) {
  const fs::path dir = TempDir("page");
  testing::WriteAblationFolder(dir.string());
  EXPECT_EQ(DetectFolder(dir.string()), FolderKind::kAblation);
  const std::string page = WriteReport(dir.string());
  EXPECT_EQ(page, (dir / "report.html").string());
  const std::string html = Slurp(page);
  EXPECT_NE(html.find("Chart.js v3"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("@SC_"), std::string::npos);
  EXPECT_NE(html.find(Asset("ablation.js").substr(0, 60)), std::string::npos);
  // Title: grid name (escaped) and hash.
  EXPECT_NE(html.find("<title>spatialchain: ablation tiny&lt;/title&gt;&lt;i&gt;grid (grid "
                      "0123456789abcdef)</title>"),
            std::string::npos);
  EXPECT_EQ(html.find("tiny</title>"), std::string::npos);
  // Every cell name, JSON-escaped and script-safe; no way out of the <script> elements.
  for (const std::string& name : testing::AblationCellNames()) {
    EXPECT_NE(html.find(ScriptSafe(json(name).dump())), std::string::npos) << name;
  }
  EXPECT_EQ(html.find("</script><script>alert"), std::string::npos);
  // As many script ends as in the page of the same table with harmless names.
  json table = json::parse(Slurp(dir / "table.json"));
  json tame = table;
  tame["grid"] = "tame";
  for (auto& g : tame["groups"]) {
    for (auto& c : g["cells"]) c["cell"] = "cell";
  }
  const fs::path tame_dir = TempDir("tame");
  std::ofstream(tame_dir / "table.json") << tame.dump();
  EXPECT_EQ(Count(html, "</script"), Count(Slurp(WriteReport(tame_dir.string())), "</script"));

  const json data = PageData(html);
  EXPECT_EQ(data["kind"], "ablation");
  EXPECT_EQ(data["hash"], "0123456789abcdef");
  ASSERT_EQ(data["groups"].size(), 3u);
  for (std::size_t g = 0; g < 3; ++g) {
    const json& pg = data["groups"][g];
    const json& tg = table["groups"][g];
    EXPECT_EQ(pg["group"], tg["group"]);
    ASSERT_EQ(pg["cells"].size(), testing::AblationCellNames().size());
    for (std::size_t c = 0; c < pg["cells"].size(); ++c) {
      const json &pc = pg["cells"][c], &tc = tg["cells"][c];
      const std::string at = tg["group"].get<std::string>() + " / " + tc["cell"].get<std::string>();
      EXPECT_EQ(pc["cell"], testing::AblationCellNames()[c]);
      EXPECT_EQ(pc["baseline"], c == 0) << at;
      ASSERT_EQ(pc["success_ci"].size(), 2u);
      for (int k = 0; k < 2; ++k) {
        ASSERT_TRUE(pc["success_ci"][k].is_number()) << at;  // Wilson: always an interval
        EXPECT_DOUBLE_EQ(pc["success_ci"][k].get<double>(), tc["success_ci"][k].get<double>());
      }
      EXPECT_LE(pc["success_ci"][0].get<double>(), pc["success_ci"][1].get<double>());
      ExpectSameNumberOrNull(pc["success_rate"], tc["success_rate"], at + " success");
      ExpectSameNumberOrNull(pc["path_length_m"]["mean"], tc["path_length_m"]["mean"], at);
      ExpectSameNumberOrNull(pc["path_length_m"]["ci"][0], tc["path_length_m"]["ci"][0], at);
      ExpectSameNumberOrNull(pc["step_p99_ms"], tc.value("step_p99_ms", json()), at + " p99");
      if (c == 0) {
        EXPECT_TRUE(pc["vs_baseline"].is_null());
        continue;
      }
      const json &pv = pc["vs_baseline"], &tv = tc["vs_baseline"];
      ExpectSameNumberOrNull(pv["mcnemar_p"], tv["mcnemar_p"], at + " McNemar");
      EXPECT_EQ(pv["b"], tv["b"]);
      EXPECT_EQ(pv["c"], tv["c"]);
      ExpectSameNumberOrNull(pv["path_length_diff_m"]["ci"][1], tv["path_length_diff_m"]["ci"][1],
                             at + " paired difference");
    }
    // The cell whose episodes were all refused: no rate, no lengths (the page shows "–").
    const json& refused = pg["cells"][2];
    EXPECT_TRUE(refused["success_rate"].is_null());
    EXPECT_TRUE(refused["path_length_m"]["mean"].is_null());
    EXPECT_TRUE(refused["step_p50_ms"].is_null());
    EXPECT_TRUE(refused["vs_baseline"]["path_length_diff_m"]["mean"].is_null());
    EXPECT_GT(refused["errors"].get<int>(), 0);
  }
}

TEST(AblationReport, TableJsonOfAnotherFormatOrShapeIsNamed) {
  const fs::path dir = TempDir("formats");
  EXPECT_NE(testing_util::ErrorOf([&] { DetectFolder(dir.string()); }).find("ablation folder"),
            std::string::npos);
  const std::string table = (dir / "table.json").string();
  std::ofstream(table) << R"({"format": "spatialchain-experiment-rows", "groups": []})";
  std::string e = testing_util::ErrorOf([&] { DetectFolder(dir.string()); });
  EXPECT_NE(e.find(table + ": format is 'spatialchain-experiment-rows', expected "
                           "'spatialchain-ablation-table'"),
            std::string::npos)
      << e;
  EXPECT_NE(testing_util::ErrorOf([&] { WriteAblationReport(dir.string()); }).find(table),
            std::string::npos);
  std::ofstream(table) << "[1, 2";
  e = testing_util::ErrorOf([&] { WriteReport(dir.string()); });
  EXPECT_NE(e.find(table + ": not JSON"), std::string::npos) << e;
  std::ofstream(table) << R"({"format": "spatialchain-ablation-table",
                              "groups": [{"group": "g", "cells": [{"cell": "a"}, {"n": 1}]}]})";
  e = testing_util::ErrorOf([&] { WriteReport(dir.string()); });
  EXPECT_NE(e.find(table + ": group 0 cell 1: no cell name"), std::string::npos) << e;
  // A run folder of `ablate` (grid.json, no table.json) is told to merge first.
  fs::remove(table);
  std::ofstream(dir / "grid.json") << "{}";
  e = testing_util::ErrorOf([&] { DetectFolder(dir.string()); });
  EXPECT_NE(e.find("run `spatialchain merge"), std::string::npos) << e;
}

TEST(AblationReport, MissingNumbersAreNullAndMissingLibrariesAreNamed) {
  const fs::path dir = TempDir("sparse");
  std::ofstream(dir / "table.json") << R"({"format": "spatialchain-ablation-table", "grid": "g",
      "groups": [{"group": "forest 0.4", "cells": [
        {"cell": "base", "success_rate": null, "success_ci": [0.0, 1.0]},
        {"cell": "other", "success_rate": "x", "vs_baseline": {"b": 1}}]}]})";
  const json data = PageData(Slurp(WriteAblationReport(dir.string(), (dir / "a.html").string())));
  const json& cells = data["groups"][0]["cells"];
  EXPECT_TRUE(cells[0]["success_rate"].is_null());
  EXPECT_TRUE(cells[1]["success_rate"].is_null());
  EXPECT_TRUE(cells[1]["success_ci"][0].is_null());
  EXPECT_TRUE(cells[0]["contacts"].is_null());
  EXPECT_EQ(cells[1]["vs_baseline"]["b"], 1);
  EXPECT_TRUE(cells[1]["vs_baseline"]["mcnemar_p"].is_null());
  EXPECT_EQ(data["hash"], "?");
  ReportOptions no_js;
  no_js.javascript_dir = (dir / "no_such_dir").string();
  try {
    WriteAblationReport(dir.string(), "", no_js);
    ADD_FAILURE() << "no error for a missing library";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("install the Debian package"), std::string::npos);
  }
}

TEST(AblationReport, AssetsAreEmbedded) {
  for (const char* name : {"ablation.html", "ablation.js"}) {
    EXPECT_EQ(Asset(name), Slurp(fs::path(SC_SOURCE_DIR) / "apps/report/assets" / name)) << name;
  }
}

}  // namespace
}  // namespace spatialchain::report
