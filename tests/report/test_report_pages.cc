// The pages: self-contained (libraries inlined, nothing fetched), their data, the experiment
// aggregation (intervals, failures first, links), and the errors for missing inputs.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base64.h"
#include "common/error_of.h"
#include "csv.h"
#include "page.h"
#include "report_fixture.h"
#include "spatialchain/report/experiment_rows.h"
#include "spatialchain/report/intervals.h"
#include "spatialchain/report/report.h"

namespace spatialchain::report {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sc_report_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The text of the page's <script type="TYPE" id="ID"> element; *at: where it starts.
std::string Block(const std::string& html, const std::string& type, const std::string& id,
                  std::size_t* at = nullptr) {
  const std::string open = "<script type=\"" + type + "\" id=\"" + id + "\">";
  const std::size_t a = html.find(open);
  if (at) *at = a;
  EXPECT_NE(a, std::string::npos) << id;
  if (a == std::string::npos) return "";
  const std::size_t b = html.find("</script>", a);
  std::string text = html.substr(a + open.size(), b - a - open.size());
  for (std::size_t p = text.find("<\\/"); p != std::string::npos; p = text.find("<\\/", p)) {
    text.replace(p, 3, "</");
  }
  return text;
}

// The page's embedded data (what the scripts read first).
nlohmann::json PageData(const std::string& html) {
  return nlohmann::json::parse(Block(html, "application/json", "sc-data"));
}

void ExpectSelfContained(const std::string& html) {
  EXPECT_NE(html.find("REVISION=\"111\""), std::string::npos);  // three.js inlined
  EXPECT_NE(html.find("Chart.js v3"), std::string::npos);
  EXPECT_NE(html.find("OrbitControls"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link "), std::string::npos);
  EXPECT_EQ(html.find("@SC_"), std::string::npos);
}

TEST(ReportAssets, AreEmbeddedByteForByte) {
  for (const char* name : {"episode.js", "episode_late.js", "experiment.js", "common.js",
                           "guard.js", "report.css", "episode.html", "experiment.html"}) {
    EXPECT_EQ(Asset(name), Slurp(std::string(SC_SOURCE_DIR) + "/apps/report/assets/" + name))
        << name;
  }
  EXPECT_THROW(Asset("nope.js"), std::logic_error);
}

TEST(EpisodeReport, InlinesLibrariesSummaryStepsAndReplay) {
  const fs::path dir = TempDir("episode");
  testing::FixtureOptions fo;
  fo.ticks = 50;
  testing::WriteEpisodeFolder(dir.string(), fo);
  EXPECT_EQ(DetectFolder(dir.string()), FolderKind::kEpisode);
  const std::string page = WriteReport(dir.string());
  EXPECT_EQ(page, (dir / "report.html").string());
  const std::string html = Slurp(page);
  ExpectSelfContained(html);
  const nlohmann::json data = PageData(html);
  EXPECT_EQ(data["kind"], "episode");
  EXPECT_EQ(data["summary"]["scenario"], "synthetic_line");
  const nlohmann::json steps = nlohmann::json::parse(Block(html, "application/json", "sc-steps"));
  ASSERT_EQ(steps["t"].size(), 50u);
  EXPECT_NEAR(steps["step_ms"][0].get<double>(),
              ToNumber(ReadCsv((dir / "steps.csv").string()).rows[0][15]) * 1e-3, 1e-9);
  EXPECT_NEAR(data["period_ms"].get<double>(), 50.0, 1e-9);
  EXPECT_NEAR(data["margin_m"].get<double>(), 0.02, 1e-12);
  EXPECT_EQ(data["replay"]["ticks"], 50);
  EXPECT_EQ(data["replay"]["links"].size(), 5u);
  // Without replay.json the page still has the plots.
  fs::remove(dir / "replay.json");
  const nlohmann::json plots_only =
      PageData(Slurp(WriteEpisodeReport(dir.string(), (dir / "b.html").string())));
  EXPECT_TRUE(plots_only["replay"].is_null());
  EXPECT_NEAR(plots_only["period_ms"].get<double>(), 50.0, 1e-6);  // from the steps' times
}

// The first frame does not wait for the bulk: the early data carries every stream but the cloud
// and the regions whole, those only for tick 0; the whole streams come after the viewer's script,
// byte for byte as in replay.json.
TEST(EpisodeReport, PutsTheBulkyStreamsAfterTheFirstFrame) {
  const fs::path dir = TempDir("late");
  testing::FixtureOptions fo;
  fo.ticks = 50;
  testing::WriteEpisodeFolder(dir.string(), fo);
  const std::string html = Slurp(WriteReport(dir.string()));
  const std::string replay_text = Slurp((dir / "replay.json").string());
  const nlohmann::json full = nlohmann::json::parse(replay_text);
  const nlohmann::json early = PageData(html)["replay"];
  const std::size_t viewer = html.find("SC.episodeLate = function");
  ASSERT_NE(viewer, std::string::npos);
  EXPECT_GT(html.find("Chart.js v3"), viewer);  // the plots' library after the first frame
  std::size_t data_at = 0, steps_at = 0;
  Block(html, "application/json", "sc-data", &data_at);
  Block(html, "application/json", "sc-steps", &steps_at);
  EXPECT_LT(data_at, viewer);
  EXPECT_GT(steps_at, viewer);
  EXPECT_GT(html.rfind("SC.episodeLate();"), steps_at);
  EXPECT_LT(PageData(html).dump().size(), replay_text.size() / 5);

  const std::string counts = Base64Decode(full["streams"]["cloud_count"]["data"]);
  const std::size_t tick0_cloud =
      static_cast<unsigned char>(counts[0]) | static_cast<unsigned char>(counts[1]) << 8;
  ASSERT_GT(tick0_cloud, 0u);
  for (const char* name : {"cloud", "region_vertices", "region_triangles"}) {
    SCOPED_TRACE(name);
    const nlohmann::json& whole = full["streams"][name];
    EXPECT_EQ(early["late"][name]["type"], whole["type"]);
    EXPECT_EQ(early["late"][name]["count"], whole["count"]);
    const std::string bytes = Base64Decode(whole["data"]);
    std::string chunks;
    for (int k = 0; k < early["late"][name]["chunks"].get<int>(); ++k) {
      std::size_t late_at = 0;
      const std::string id = std::string("sc-late-") + name + "-" + std::to_string(k);
      chunks += Base64Decode(Block(html, "text/plain", id, &late_at));  // each decodes alone
      EXPECT_GT(late_at, viewer);
    }
    EXPECT_EQ(chunks, bytes);
    if (std::string(name) == "cloud") {
      EXPECT_GT(early["late"][name]["chunks"].get<int>(), 1);
    }
    const std::string prefix = Base64Decode(early["streams"][name]["data"]);
    EXPECT_GT(prefix.size(), 0u);
    EXPECT_LT(prefix.size(), bytes.size() / 10);
    EXPECT_EQ(prefix, bytes.substr(0, prefix.size()));
    EXPECT_EQ(early["streams"][name]["count"].get<std::size_t>() * 2, prefix.size());
  }
  EXPECT_EQ(early["streams"]["cloud"]["count"].get<std::size_t>(), 3 * tick0_cloud);
  for (const char* name : {"t", "poses", "carrot", "clearance", "contact", "closest", "cloud_count",
                           "region_ticks", "region_counts"}) {
    EXPECT_EQ(early["streams"][name], full["streams"][name]) << name;
  }
  EXPECT_EQ(early["links"], full["links"]);
  EXPECT_EQ(early["grid"], full["grid"]);
}

TEST(EpisodeReport, NamesWhatIsMissing) {
  const fs::path dir = TempDir("missing");
  EXPECT_NE(testing_util::ErrorOf([&] { DetectFolder(dir.string()); }).find("neither an episode"),
            std::string::npos);
  testing::FixtureOptions fo;
  fo.ticks = 5;
  testing::WriteEpisodeFolder(dir.string(), fo);
  ReportOptions no_js;
  no_js.javascript_dir = (dir / "no_such_dir").string();
  try {
    WriteEpisodeReport(dir.string(), "", no_js);
    ADD_FAILURE() << "no error for a missing library";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("install the Debian package libjs-three"),
              std::string::npos);
  }
  std::ofstream(dir / "replay.json") << "{\"format\": \"spatialchain-replay\", \"version\": 1}";
  EXPECT_NE(testing_util::ErrorOf([&] { WriteEpisodeReport(dir.string()); }).find("replay.json"),
            std::string::npos);
  std::ofstream(dir / "replay.json") << "[1, 2]";  // JSON, but not an object
  const std::string array_error =
      testing_util::ErrorOf([&] { WriteEpisodeReport(dir.string()); });
  EXPECT_NE(array_error.find("replay.json: replay.json: expected a JSON object, got array"),
            std::string::npos)
      << array_error;
  fs::remove(dir / "steps.csv");
  EXPECT_NE(testing_util::ErrorOf([&] {
              WriteEpisodeReport(dir.string());
            }).find("steps.csv: cannot read"),
            std::string::npos);
}

TEST(ExperimentReport, AggregatesWithIntervalsAndLinksFailuresFirst) {
  const fs::path dir = TempDir("experiment");
  testing::WriteExperimentFolder(dir.string());
  EXPECT_EQ(DetectFolder(dir.string()), FolderKind::kExperiment);
  const std::string html = Slurp(WriteReport(dir.string()));
  ExpectSelfContained(html);
  const nlohmann::json data = PageData(html);
  ASSERT_EQ(data["groups"].size(), 4u);  // 2 backends × 2 densities
  const CsvTable csv = ReadCsv((dir / "episodes.csv").string());
  for (const auto& g : data["groups"]) {
    int n = 0, s = 0;
    for (const auto& row : csv.rows) {
      if (row[1] != g["backend"] || std::abs(ToNumber(row[2]) - g["density"].get<double>()) > 1e-9)
        continue;
      ++n;
      s += row[6] == "1";
    }
    EXPECT_EQ(g["episodes"], n);
    EXPECT_EQ(g["successes"], s);
    const Interval w = WilsonInterval(s, n);
    EXPECT_NEAR(g["success_ci"][0].get<double>(), w.lo, 1e-12);
    EXPECT_NEAR(g["success_ci"][1].get<double>(), w.hi, 1e-12);
    EXPECT_EQ(g["step_source"], "rows.json (every step)");
    EXPECT_EQ(g["step_cdf"]["x"].size(), 101u);
    EXPECT_NEAR(g["period_ms"].get<double>(), 50.0, 1e-12);
  }
  // Failures first: once a success appears, no failure follows.
  bool seen_success = false;
  int links = 0;
  for (const auto& e : data["episodes"]) {
    if (e["success"].get<bool>())
      seen_success = true;
    else
      EXPECT_FALSE(seen_success);
    if (!e["link"].is_null()) {
      ++links;
      EXPECT_TRUE(fs::exists(dir / e["link"].get<std::string>())) << e["link"];
      EXPECT_EQ(e["rep"], 0);
    }
  }
  EXPECT_EQ(links, 12);  // rep 0 of 3 pairs × 4 rows have folders
  // Without rows.json the step times come from the episode folders where all have one.
  fs::remove(dir / "rows.json");
  const nlohmann::json no_rows = PageData(Slurp(WriteExperimentReport(dir.string())));
  EXPECT_EQ(no_rows["groups"][0]["step_source"], "episodes.csv (median step of each episode)");
}

TEST(ExperimentRows, FolderNamesAndQuantiles) {
  EXPECT_EQ(EpisodeFolderName("ours", "alddp", 0.7, 1, 3), "episodes/ours-alddp-d0.7-p1-r03");
  EXPECT_EQ(EpisodeFolderName("ours", "alddp", 0.0, 0, 12), "episodes/ours-alddp-p0-r12");
  const fs::path dir = TempDir("rows");
  std::vector<double> steps;
  for (int k = 1; k <= 1000; ++k) steps.push_back(k * 0.01);
  WriteExperimentRows({{"forest", "ours", "alddp", 0.4, 50.0, steps}},
                      (dir / "rows.json").string());
  const auto j = nlohmann::json::parse(Slurp((dir / "rows.json").string()));
  const auto& q = j["rows"][0]["step_ms_quantiles"];
  ASSERT_EQ(q.size(), 101u);
  EXPECT_NEAR(q[0].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(q[50].get<double>(), QuantileOf(steps, 0.5), 1e-12);
  EXPECT_NEAR(q[100].get<double>(), 10.0, 1e-12);
}

TEST(Csv, QuotesAndFieldCounts) {
  const CsvTable t = ParseCsv("a,b,c\n1,\"x, \"\"y\"\"\",3\n\n4,5,6\n", "t.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0][1], "x, \"y\"");
  EXPECT_EQ(t.Column("c"), 2);
  EXPECT_EQ(t.Column("z"), -1);
  EXPECT_NE(testing_util::ErrorOf([] {
              ParseCsv("a,b\n1\n", "t.csv");
            }).find("t.csv:2: expected 2 fields, got 1"),
            std::string::npos);
  EXPECT_TRUE(std::isnan(ToNumber("1.5x")));
  EXPECT_EQ(ToNumber("-2.5"), -2.5);
}

}  // namespace
}  // namespace spatialchain::report
