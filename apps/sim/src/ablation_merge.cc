// MergeAblation: run folders of one grid → sorted episode lines and the tables.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ablation_io.h"
#include "spatialchain/report/ablation_table.h"
#include "spatialchain/sim/ablation.h"
#include "spatialchain/sim/statistics.h"

namespace spatialchain {
namespace {

namespace fs = std::filesystem;
namespace key = report::ablation_table;
using nlohmann::json;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

double Num(const json& line, const char* key) {
  const auto it = line.find(key);
  return it != line.end() && it->is_number() ? it->get<double>() : kNan;
}
bool Ok(const json& line) { return line.is_object() && line.value("error", "").empty(); }
bool Flag(const json& line, const char* key) { return Ok(line) && line.value(key, false); }

json Finite(double v) { return std::isfinite(v) ? json(v) : json(); }
json CiJson(const MeanCi& m) {
  return {
      {key::kN, m.n}, {key::kMean, Finite(m.mean)}, {key::kCi, {Finite(m.ci.lo), Finite(m.ci.hi)}}};
}

// Pooled step-time quantile of the lines' histograms (bin centres, 2.3 % bins).
double HistogramQuantile(const std::vector<const json*>& lines, double q) {
  std::map<int, long long> bins;
  long long total = 0;
  for (const json* l : lines) {
    const auto it = l->find("step_hist");
    if (it == l->end()) continue;
    for (const auto& b : *it) {
      bins[b.at(0).get<int>()] += b.at(1).get<long long>();
      total += b.at(1).get<long long>();
    }
  }
  if (total == 0) return kNan;
  const double rank = std::max(1.0, std::ceil(q * static_cast<double>(total)));
  long long seen = 0;
  for (const auto& [bin, count] : bins) {
    seen += count;
    if (static_cast<double>(seen) >= rank) return std::pow(10.0, (bin + 0.5) / 100.0) * 1e-3;
  }
  return kNan;
}

// One cell of one group: `lines[e]` null when the episode is missing.
json CellJson(const std::string& name, const std::vector<const json*>& lines,
              const std::vector<const json*>& base, bool is_baseline, bool timing) {
  int n = 0, successes = 0, contacts = 0, errors = 0;
  std::vector<double> lengths, failures, stuck, p50, base_p50, path, base_path;
  std::vector<const json*> present;
  int b = 0, c = 0, pairs = 0;
  for (std::size_t e = 0; e < lines.size(); ++e) {
    const json* l = lines[e];
    if (!l) continue;
    ++n;
    present.push_back(l);
    if (!Ok(*l)) {
      ++errors;
      continue;
    }
    successes += Flag(*l, "success");
    contacts += Flag(*l, "contact");
    if (Flag(*l, "success")) lengths.push_back(Num(*l, "path_length_m"));
    failures.push_back(Num(*l, "solve_failures"));
    stuck.push_back(Num(*l, "stuck_time_s"));
    const json* k = base[e];
    if (is_baseline || !k || !Ok(*k)) continue;
    ++pairs;
    const bool sb = Flag(*k, "success"), sc = Flag(*l, "success");
    b += sb && !sc;
    c += !sb && sc;
    path.push_back(sc && sb ? Num(*l, "path_length_m") : kNan);
    base_path.push_back(sc && sb ? Num(*k, "path_length_m") : kNan);
    p50.push_back(Num(*l, "step_p50_ms"));
    base_p50.push_back(Num(*k, "step_p50_ms"));
  }
  const Interval w = WilsonInterval(successes, n - errors);
  json j = {{key::kCell, name},
            {key::kEpisodes, n},
            {key::kExpected, lines.size()},
            {key::kErrors, errors},
            {key::kSuccesses, successes},
            {key::kSuccessRate,
             Finite(n - errors > 0 ? static_cast<double>(successes) / (n - errors) : kNan)},
            {key::kSuccessCi, {w.lo, w.hi}},
            {key::kContacts, contacts},
            {key::kPathLength, CiJson(MeanWithInterval(lengths))},
            {key::kSolveFailuresMean, Finite(MeanWithInterval(failures).mean)},
            {key::kStuckTimeMean, Finite(MeanWithInterval(stuck).mean)}};
  if (timing) {
    j[key::kStepP50] = Finite(HistogramQuantile(present, 0.5));
    j[key::kStepP99] = Finite(HistogramQuantile(present, 0.99));
  }
  if (!is_baseline) {
    json v = {{key::kPairs, pairs},
              {key::kB, b},
              {key::kC, c},
              {key::kMcnemarP, McNemarExactP(b, c)},
              {key::kPathLengthDiff, CiJson(PairedDifference(base_path, path))}};
    if (timing) v[key::kStepP50Diff] = CiJson(PairedDifference(base_p50, p50));
    j[key::kVsBaseline] = v;
  }
  return j;
}

std::string Fixed(const json& v, int digits) {
  return v.is_number() ? fmt::format("{:.{}f}", v.get<double>(), digits) : "n/a";
}
std::string MeanCiText(const json& m, int digits) {
  const json& mean = m.at(key::kMean);
  if (!mean.is_number()) return "n/a";
  if (m.at(key::kN).get<int>() < 2) return Fixed(mean, digits) + " (n=1)";
  const json& ci = m.at(key::kCi);
  const double half = (ci.at(1).get<double>() - ci.at(0).get<double>()) / 2;
  return fmt::format("{} ± {:.{}f}", Fixed(mean, digits), half, digits);
}
std::string DiffText(const json& m, int digits) {
  if (!m.at(key::kMean).is_number()) return "n/a";
  const json& ci = m.at(key::kCi);
  return fmt::format("{:+.{}f} [{}, {}] (n={})", m.at(key::kMean).get<double>(), digits,
                     Fixed(ci.at(0), digits), Fixed(ci.at(1), digits), m.at(key::kN).get<int>());
}

// One row of a group's table.
std::string CellMarkdown(const json& c, bool timing) {
  const json& ci = c.at(key::kSuccessCi);
  std::string md =
      fmt::format("| {} | {}/{} | {} [{:.2f}, {:.2f}] | {} | {} | {} |",
                  c.at(key::kCell).get<std::string>(), c.at(key::kEpisodes).get<int>(),
                  c.at(key::kExpected).get<int>(), Fixed(c.at(key::kSuccessRate), 2),
                  ci.at(0).get<double>(), ci.at(1).get<double>(), c.at(key::kContacts).get<int>(),
                  c.at(key::kErrors).get<int>(), MeanCiText(c.at(key::kPathLength), 2));
  if (timing) {
    md += fmt::format(" {} / {} |", Fixed(c.at(key::kStepP50), 2), Fixed(c.at(key::kStepP99), 2));
  }
  md += fmt::format(" {} | {} |", Fixed(c.at(key::kSolveFailuresMean), 1),
                    Fixed(c.at(key::kStuckTimeMean), 2));
  if (!c.contains(key::kVsBaseline)) return md + (timing ? " baseline | | |\n" : " baseline | |\n");
  const json& v = c.at(key::kVsBaseline);
  md +=
      fmt::format(" {} / {}, p = {:.4f} | {} |", v.at(key::kB).get<int>(), v.at(key::kC).get<int>(),
                  v.at(key::kMcnemarP).get<double>(), DiffText(v.at(key::kPathLengthDiff), 2));
  md += timing ? " " + DiffText(v.at(key::kStepP50Diff), 3) + " |\n" : "\n";
  return md;
}

std::string TableMarkdown(const json& t) {
  const bool timing = t.at(key::kTiming).get<bool>();
  std::string md = fmt::format("# Ablation `{}` (grid {})\n\n", t.at(key::kGrid).get<std::string>(),
                               t.at(key::kHash).get<std::string>());
  md += fmt::format("{} of {} runs present", t.at(key::kPresent).get<std::size_t>(),
                    t.at(key::kRuns).get<std::size_t>());
  md += t.at(key::kPresent) == t.at(key::kRuns) ? ".\n"
                                                : " — INCOMPLETE: rows count only what ran.\n";
  md +=
      "Success: 95 % Wilson interval; path length over successful episodes, mean ± 95 % "
      "Student-t half-width; vs baseline: exact McNemar on success (b = baseline only, c = "
      "cell only), paired differences (cell − baseline) with 95 % t intervals over the "
      "episodes both ran (path length: both successful).\n";
  if (!timing) md += "Timing left out of this run (--no-timing).\n";
  for (const json& g : t.at(key::kGroups)) {
    md += fmt::format("\n## {}\n\n", g.at(key::kGroup).get<std::string>());
    md += "| Cell | Episodes | Success [95 % CI] | Contacts | Errors | Path length [m] |";
    md += timing ? " Step p50 / p99 [ms] |" : "";
    md += " Solve failures / ep. | Stuck time / ep. [s] | McNemar b / c, p | Δ path [m] |";
    md += timing ? " Δ step p50 [ms] |\n" : "\n";
    md += timing ? "|---|---|---|---|---|---|---|---|---|---|---|---|\n"
                 : "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const json& c : g.at(key::kCells)) md += CellMarkdown(c, timing);
  }
  return md;
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << text;
}

}  // namespace

namespace {

// The manifest all folders share (refusing another grid).
json CommonManifest(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw std::invalid_argument("merge: no run folders");
  json manifest;
  for (const std::string& d : dirs) {
    const json m = ablation::ReadManifest(d);
    if (m.is_null()) {
      throw std::invalid_argument(d + ": no " + std::string(ablation::kManifest) +
                                  " (not an ablation run folder)");
    }
    if (manifest.is_null()) {
      manifest = m;
    } else if (m.at("hash") != manifest.at("hash")) {
      throw std::invalid_argument("merge: " + d + " holds another grid (hash " +
                                  m.at("hash").get<std::string>() + ") than " + dirs[0] +
                                  " (hash " + manifest.at("hash").get<std::string>() + ")");
    }
  }
  return manifest;
}

// (cell, episode) → line text; of duplicates the least text, whatever the folder order.
std::map<std::pair<std::size_t, std::size_t>, std::string> ChooseLines(
    const std::vector<std::string>& dirs, AblationMergeSummary* sum) {
  std::map<std::pair<std::size_t, std::size_t>, std::string> chosen;
  for (const std::string& d : dirs) {
    for (const json& line : ablation::ReadLines(d)) {
      const auto key = std::make_pair(line.at("cell_index").get<std::size_t>(),
                                      line.at("episode_index").get<std::size_t>());
      const std::string text = line.dump();
      auto [it, inserted] = chosen.emplace(key, text);
      if (inserted) continue;
      ++sum->duplicates;
      if (text != it->second) ++sum->conflicting_duplicates;
      it->second = std::min(it->second, text);
    }
  }
  return chosen;
}

// One table per group (in episode order), a row per cell against cell 0.
json GroupsJson(const json& grid, const std::vector<std::vector<json>>& table, bool timing) {
  const std::size_t cells = table.size();
  const auto groups = grid.at("episode_groups").get<std::vector<std::string>>();
  std::vector<std::string> order;
  for (const std::string& g : groups) {
    if (std::find(order.begin(), order.end(), g) == order.end()) order.push_back(g);
  }
  json out = json::array();
  for (const std::string& g : order) {
    std::vector<std::vector<const json*>> rows(cells);
    for (std::size_t c = 0; c < cells; ++c) {
      for (std::size_t e = 0; e < groups.size(); ++e) {
        if (groups[e] == g) rows[c].push_back(table[c][e].is_null() ? nullptr : &table[c][e]);
      }
    }
    json gj = {{key::kGroup, g}, {key::kCells, json::array()}};
    for (std::size_t c = 0; c < cells; ++c) {
      gj[key::kCells].push_back(
          CellJson(grid.at("cells")[c].at("name"), rows[c], rows[0], c == 0, timing));
    }
    out.push_back(gj);
  }
  return out;
}

}  // namespace

AblationMergeSummary MergeAblation(const std::vector<std::string>& dirs, const std::string& out,
                                   bool json_out) {
  const json manifest = CommonManifest(dirs);
  const json& grid = manifest.at("grid");
  AblationMergeSummary sum;
  const auto chosen = ChooseLines(dirs, &sum);
  const std::size_t cells = grid.at("cells").size(),
                    episodes = grid.at("episodes").get<std::size_t>();
  sum.runs = cells * episodes;
  sum.present = chosen.size();
  std::string lines_text;
  std::vector<std::vector<json>> table(cells, std::vector<json>(episodes));
  for (const auto& [key, text] : chosen) {
    if (key.first >= cells || key.second >= episodes) {
      throw std::invalid_argument("merge: a line names cell " + std::to_string(key.first) +
                                  " / episode " + std::to_string(key.second) + " outside the grid");
    }
    lines_text += text + "\n";
    table[key.first][key.second] = json::parse(text);
  }
  const bool timing = grid.at("timing").get<bool>();
  const json t = {{key::kFormat, key::kFormatTag},
                  {key::kVersion, key::kFormatVersion},
                  {key::kGrid, grid.at("name")},
                  {key::kHash, manifest.at("hash")},
                  {key::kTiming, timing},
                  {key::kRuns, sum.runs},
                  {key::kPresent, sum.present},
                  {key::kDuplicates, sum.duplicates},
                  {key::kConflictingDuplicates, sum.conflicting_duplicates},
                  {key::kGroups, GroupsJson(grid, table, timing)}};
  sum.table_md = TableMarkdown(t);
  sum.table_json = t.dump(1) + "\n";
  fs::create_directories(out);
  WriteFile(out + "/" + ablation::kManifest, manifest.dump(1) + "\n");
  WriteFile(out + "/episodes.jsonl", lines_text);
  WriteFile(out + "/table.md", sum.table_md);
  if (json_out) WriteFile(out + "/" + key::kTableFile, sum.table_json);
  return sum;
}

}  // namespace spatialchain
