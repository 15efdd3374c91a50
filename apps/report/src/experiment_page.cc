// The experiment page: episodes.csv (+ rows.json, table.md, episode folders) → table with
// intervals, bar charts, step-time CDFs, links to the episode replays (failures first).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "csv.h"
#include "page.h"
#include "spatialchain/report/experiment_rows.h"
#include "spatialchain/report/intervals.h"
#include "spatialchain/report/report.h"

namespace spatialchain::report {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json Finite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

struct Episode {
  std::string controller, backend, termination, error, folder, link;
  double density = 0.0, path_length = NAN, min_clearance = NAN, time = NAN, p50 = NAN, p99 = NAN;
  int pair = 0, rep = 0;
  bool success = false, contact = false;
  std::vector<double> step_ms;  // from the folder's steps.csv, when there
  double period_ms = NAN;
};

struct Group {
  std::string controller, backend;
  double density = 0.0;
  std::vector<const Episode*> episodes;
  json rows_entry;  // the matching rows.json row, or null
};

std::string Field(const CsvTable& t, const std::vector<std::string>& row, const char* name,
                  const std::string& fallback = "") {
  const int c = t.Column(name);
  return c < 0 ? fallback : row[c];
}

std::vector<Episode> ReadEpisodes(const std::string& dir) {
  const std::string path = dir + "/episodes.csv";
  const CsvTable t = ReadCsv(path);
  for (const char* required : {"backend", "success", "contact", "path_length_m"}) {
    if (t.Column(required) < 0)
      throw std::invalid_argument(path + ": no column '" + required + "'");
  }
  std::vector<Episode> out;
  for (const auto& row : t.rows) {
    Episode e;
    e.controller = Field(t, row, "controller", "ours");
    e.backend = Field(t, row, "backend");
    e.density = ToNumber(Field(t, row, "density", "0"));
    if (!std::isfinite(e.density)) e.density = 0.0;
    e.pair = static_cast<int>(ToNumber(Field(t, row, "pair", "0")));
    e.rep = static_cast<int>(ToNumber(Field(t, row, "rep", "0")));
    e.success = Field(t, row, "success") == "1";
    e.contact = Field(t, row, "contact") == "1";
    e.path_length = ToNumber(Field(t, row, "path_length_m"));
    e.min_clearance = ToNumber(Field(t, row, "min_clearance_m"));
    e.time = ToNumber(Field(t, row, "time_s"));
    e.p50 = ToNumber(Field(t, row, "step_p50_ms"));
    e.p99 = ToNumber(Field(t, row, "step_p99_ms"));
    e.termination = Field(t, row, "termination");
    e.error = Field(t, row, "error");
    e.folder = Field(t, row, "folder");
    if (e.folder.empty())
      e.folder = EpisodeFolderName(e.controller, e.backend, e.density, e.pair, e.rep);
    out.push_back(std::move(e));
  }
  return out;
}

// Step times and period from an episode folder's steps.csv; the link to its page.
void ReadEpisodeFolder(const std::string& dir, const std::string& out_dir, const ReportOptions& o,
                       Episode* e) {
  const fs::path folder = fs::path(dir) / e->folder;
  if (!fs::exists(folder / "summary.json") || !fs::exists(folder / "steps.csv")) return;
  const CsvTable steps = ReadCsv((folder / "steps.csv").string());
  const int c = steps.Column("step_us"), ct = steps.Column("t");
  std::vector<double> dt;
  for (std::size_t i = 0; i < steps.rows.size(); ++i) {
    if (c >= 0) e->step_ms.push_back(1e-3 * ToNumber(steps.rows[i][c]));
    if (ct >= 0 && i > 0)
      dt.push_back(ToNumber(steps.rows[i][ct]) - ToNumber(steps.rows[i - 1][ct]));
  }
  e->period_ms = 1e3 * QuantileOf(dt, 0.5);
  const fs::path page = folder / "report.html";
  if (!fs::exists(page) && o.write_episode_reports) WriteEpisodeReport(folder.string(), "", o);
  if (fs::exists(page)) e->link = fs::relative(page, out_dir).generic_string();
}

json Cdf(const std::vector<double>& quantiles) {
  json x = json::array(), p = json::array();
  for (std::size_t k = 0; k < quantiles.size(); ++k) {
    x.push_back(Finite(quantiles[k]));
    p.push_back(quantiles.size() > 1 ? static_cast<double>(k) / (quantiles.size() - 1) : 1.0);
  }
  return {{"x", x}, {"p", p}};
}

json GroupJson(const Group& g) {
  int successes = 0, contacts = 0, errors = 0;
  std::vector<double> lengths, steps, p50s, periods;
  bool all_steps = true;
  for (const Episode* e : g.episodes) {
    successes += e->success;
    contacts += e->contact;
    errors += !e->error.empty();
    if (e->success) lengths.push_back(e->path_length);
    p50s.push_back(e->p50);
    all_steps = all_steps && !e->step_ms.empty();
    steps.insert(steps.end(), e->step_ms.begin(), e->step_ms.end());
    periods.push_back(e->period_ms);
  }
  const int n = static_cast<int>(g.episodes.size());
  const Interval s = WilsonInterval(successes, n), l = MeanInterval(lengths);
  double mean = NAN;
  if (!lengths.empty()) {
    mean = 0;
    for (double v : lengths) mean += v / lengths.size();
  }
  std::vector<double> q;
  std::string source;
  double period = QuantileOf(periods, 0.5);
  if (!g.rows_entry.is_null()) {
    for (const auto& v : g.rows_entry.at("step_ms_quantiles"))
      q.push_back(v.is_number() ? v.get<double>() : NAN);
    period = g.rows_entry.value("period_ms", period);
    source = "rows.json (every step)";
  } else if (all_steps && !steps.empty()) {
    for (int k = 0; k <= 100; ++k) q.push_back(QuantileOf(steps, k / 100.0));
    source = "episode steps.csv (every step)";
  } else {
    for (int k = 0; k <= 100; ++k) q.push_back(QuantileOf(p50s, k / 100.0));
    source = "episodes.csv (median step of each episode)";
  }
  const bool exact = q.size() == 101 && source.rfind("episodes.csv", 0) != 0;
  return {{"controller", g.controller},
          {"backend", g.backend},
          {"density", g.density},
          {"episodes", n},
          {"successes", successes},
          {"success_rate", n ? static_cast<double>(successes) / n : 0.0},
          {"success_ci", {s.lo, s.hi}},
          {"contacts", contacts},
          {"errors", errors},
          {"path_length", Finite(mean)},
          {"path_length_ci", {Finite(l.lo), Finite(l.hi)}},
          {"step_p50_ms", Finite(exact ? q[50] : NAN)},
          {"step_p99_ms", Finite(exact ? q[99] : NAN)},
          {"period_ms", Finite(period)},
          {"step_source", source},
          {"step_cdf", Cdf(q)}};
}

json RowsJson(const std::string& dir) {
  const std::string path = dir + "/rows.json";
  if (!fs::exists(path)) return json();
  try {
    json j = json::parse(ReadFile(path));
    if (j.value("format", "") != "spatialchain-experiment-rows") {
      throw std::invalid_argument("format is not spatialchain-experiment-rows");
    }
    return j.at("rows");
  } catch (const json::exception& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

}  // namespace

std::string WriteExperimentReport(const std::string& dir, const std::string& out,
                                  const ReportOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("report options: " + why);
  const std::string path = out.empty() ? dir + "/report.html" : out;
  const fs::path out_dir = fs::absolute(path).parent_path();
  std::vector<Episode> episodes = ReadEpisodes(dir);
  for (Episode& e : episodes) ReadEpisodeFolder(dir, out_dir.string(), options, &e);
  const json rows = RowsJson(dir);

  std::vector<Group> groups;
  for (const Episode& e : episodes) {
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
      return g.controller == e.controller && g.backend == e.backend && g.density == e.density;
    });
    if (it == groups.end()) {
      Group g{e.controller, e.backend, e.density, {}, json()};
      for (const auto& r : rows) {
        if (r.value("controller", "ours") == e.controller && r.value("backend", "") == e.backend &&
            std::abs(r.value("density", 0.0) - e.density) < 1e-9) {
          g.rows_entry = r;
        }
      }
      it = groups.insert(groups.end(), g);
    }
    it->episodes.push_back(&e);
  }
  json data = {{"kind", "experiment"}, {"groups", json::array()}, {"episodes", json::array()}};
  for (const Group& g : groups) data["groups"].push_back(GroupJson(g));
  // Failures first (contacts before other failures), then the closest calls.
  std::vector<const Episode*> order;
  for (const Episode& e : episodes) order.push_back(&e);
  std::stable_sort(order.begin(), order.end(), [](const Episode* a, const Episode* b) {
    const int ra = a->contact ? 0 : (a->success ? 2 : 1),
              rb = b->contact ? 0 : (b->success ? 2 : 1);
    if (ra != rb) return ra < rb;
    const double ca = std::isfinite(a->min_clearance) ? a->min_clearance : INFINITY;
    const double cb = std::isfinite(b->min_clearance) ? b->min_clearance : INFINITY;
    return ca < cb;
  });
  for (const Episode* e : order) {
    data["episodes"].push_back({{"controller", e->controller},
                                {"backend", e->backend},
                                {"density", e->density},
                                {"pair", e->pair},
                                {"rep", e->rep},
                                {"success", e->success},
                                {"contact", e->contact},
                                {"path_length", Finite(e->path_length)},
                                {"min_clearance", Finite(e->min_clearance)},
                                {"time", Finite(e->time)},
                                {"termination", e->termination},
                                {"error", e->error},
                                {"link", e->link.empty() ? json(nullptr) : json(e->link)}});
  }
  data["table_md"] = fs::exists(dir + "/table.md") ? ReadFile(dir + "/table.md") : "";
  fs::path name = fs::absolute(dir).lexically_normal();
  if (name.filename().empty()) name = name.parent_path();
  data["title"] = "experiment " + name.filename().string();

  PageParts parts;
  parts.template_asset = "experiment.html";
  parts.title = "spatialchain: " + data["title"].get<std::string>();
  parts.data_json = data.dump();
  parts.scripts = {"common.js", "experiment.js"};
  WriteFile(path, BuildPage(parts, options));
  return path;
}

}  // namespace spatialchain::report
