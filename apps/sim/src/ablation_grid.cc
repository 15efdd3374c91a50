// Ablation grid files. Schema (README "Ablation grid files"):
//
//   name: STRING                       # default: the file name without extension
//   protocols:                         # (required) a non-empty list of
//     - forest | multifaceted | crossing | columns        # the protocol with its defaults
//     - forest: {densities: [D, ...], reps: N}
//     - crossing: {people: [K, ...], reps: N}
//     - multifaceted: {reps: N}  /  columns: {reps: N}
//     - scenario: PATH | {file: PATH, reps: N}            # any scenario file, seeds S + rep
//   reps: N                            # per protocol unit (default 20; --reps replaces)
//   seed_base: S                       # default 1 (--seed-base replaces)
//   max_steps: N                       # per episode, default the time limit (testing)
//   scenario_dir: DIR                  # the protocols' files (default data/scenarios)
//   set: {KEY: VALUE, ...}             # overrides of every cell, the baseline included
//   baseline: {name: NAME, set: {...}} # default {name: baseline, set: {}}
//   axes: {KEY: [VALUE, ...], ...}     # crossed in full: one cell per combination
//   cells: [{name: NAME, set: {...}}]  # listed cells
//
// KEY is a scenario key path (scenario.h ScenarioOverride); `controller` is short for
// controller.id and `backend` for controller.backend.
#include "spatialchain/sim/ablation_grid.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace spatialchain {
namespace {

constexpr std::size_t kMaxGridBytes = 1 << 20;
constexpr int kMaxFlowDepth = 64;

// The deepest nesting of flow collections ([ and { outside quotes and comments): yaml-cpp parses
// them recursively, and a grid is never deep.
int FlowDepth(const std::string& text) {
  int depth = 0, deepest = 0;
  char quote = 0;
  bool comment = false;
  for (char c : text) {
    if (comment) {
      comment = c != '\n';
    } else if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      comment = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

class GridReader {
 public:
  explicit GridReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& message) const {
    throw std::invalid_argument(source_ + ": " + (key.empty() ? "" : key + ": ") + message);
  }
  void Keys(const YAML::Node& n, const std::string& key, const std::set<std::string>& known) const {
    if (!n.IsMap()) Fail(key, "expected a mapping, got " + Describe(n));
    for (const auto& kv : n) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      if (!known.count(k)) {
        std::string list;
        for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
        Fail(Child(key, k), "unknown key (known: " + list + ")");
      }
    }
  }
  template <class T>
  T Scalar(const YAML::Node& n, const std::string& key, const char* what) const {
    if (!n.IsScalar()) Fail(key, std::string("expected ") + what + ", got " + Describe(n));
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      Fail(key, std::string("expected ") + what + ", got " + Describe(n));
    }
  }
  int Int(const YAML::Node& n, const std::string& key, int lo, int hi) const {
    const long v = Scalar<long>(n, key, "an integer");
    if (v < lo || v > hi) {
      Fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                    "], got " + std::to_string(v));
    }
    return static_cast<int>(v);
  }
  std::string Name(const YAML::Node& n, const std::string& key) const {
    const std::string s = Scalar<std::string>(n, key, "a name");
    if (s.empty() || s.find_first_of("|\n\r\t") != std::string::npos || s.size() > 200) {
      Fail(key,
           "expected a non-empty name of at most 200 characters without '|', tabs or "
           "line breaks, got " +
               Describe(n));
    }
    return s;
  }
  static std::string Child(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
  }
  static std::string Describe(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }

 private:
  std::string source_;
};

// A YAML value as the override text ScenarioOverride takes (flow style).
std::string ValueText(const YAML::Node& v) {
  if (v.IsScalar()) return v.Scalar();
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << v;
  return e.c_str();
}

std::string OverrideKey(const std::string& key) {
  if (key == "controller") return "controller.id";
  if (key == "backend") return "controller.backend";
  return key;
}

ScenarioOverrides SetOf(const GridReader& r, const YAML::Node& n, const std::string& key) {
  ScenarioOverrides out;
  if (!n || n.IsNull()) return out;
  if (!n.IsMap()) r.Fail(key, "expected a mapping of KEY: VALUE, got " + GridReader::Describe(n));
  for (const auto& kv : n) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (k.empty()) r.Fail(key, "expected scenario key paths as keys");
    if (!kv.second.IsDefined() || kv.second.IsNull()) r.Fail(GridReader::Child(key, k), "no value");
    out.push_back({OverrideKey(k), ValueText(kv.second)});
  }
  return out;
}

template <class T>
std::vector<T> ListOf(const GridReader& r, const YAML::Node& n, const std::string& key,
                      const char* what) {
  if (!n.IsSequence() || n.size() == 0)
    r.Fail(key, std::string("expected a non-empty list of ") + what);
  std::vector<T> v;
  for (std::size_t i = 0; i < n.size(); ++i) {
    v.push_back(r.Scalar<T>(n[i], key + "." + std::to_string(i), what));
  }
  return v;
}

AblationProtocol ParseProtocol(const GridReader& r, const YAML::Node& n, const std::string& key) {
  static const std::set<std::string> kinds = {"forest", "multifaceted", "crossing", "columns",
                                              "scenario"};
  AblationProtocol p;
  YAML::Node body;
  if (n.IsScalar()) {
    p.kind = n.Scalar();
  } else if (n.IsMap() && n.size() == 1) {
    p.kind = n.begin()->first.IsScalar() ? n.begin()->first.Scalar() : "";
    body = n.begin()->second;
  } else {
    r.Fail(key, "expected a protocol name or a one-key mapping {PROTOCOL: {...}}, got " +
                    GridReader::Describe(n));
  }
  if (!kinds.count(p.kind)) {
    r.Fail(key, "unknown protocol '" + p.kind +
                    "' (known: columns, crossing, forest, multifaceted, scenario)");
  }
  const std::string k = GridReader::Child(key, p.kind);
  if (p.kind == "scenario") {
    if (body.IsScalar()) {
      p.scenario = body.Scalar();
      return p;
    }
    if (!body) r.Fail(k, "expected a scenario file path or {file: PATH, reps: N}");
    r.Keys(body, k, {"file", "reps"});
    if (!body["file"]) r.Fail(k + ".file", "missing (required)");
    p.scenario = r.Scalar<std::string>(body["file"], k + ".file", "a path");
  } else if (body && !body.IsNull()) {
    std::set<std::string> known = {"reps"};
    if (p.kind == "forest") known.insert("densities");
    if (p.kind == "crossing") known.insert("people");
    r.Keys(body, k, known);
    if (body["densities"]) {
      p.densities = ListOf<double>(r, body["densities"], k + ".densities", "numbers");
      for (std::size_t i = 0; i < p.densities.size(); ++i) {
        if (!(p.densities[i] > 0.0 && p.densities[i] < 100.0)) {
          r.Fail(k + ".densities." + std::to_string(i), "expected a density in (0, 100)");
        }
      }
    }
    if (body["people"]) {
      p.people.clear();
      const YAML::Node& list = body["people"];
      if (!list.IsSequence() || list.size() == 0)
        r.Fail(k + ".people", "expected a non-empty list of integers");
      for (std::size_t i = 0; i < list.size(); ++i) {
        p.people.push_back(r.Int(list[i], k + ".people." + std::to_string(i), 0, 1000));
      }
    }
  }
  if (body && body.IsMap() && body["reps"]) p.reps = r.Int(body["reps"], k + ".reps", 1, 1000000);
  return p;
}

// The cells of `axes` crossed in full, in odometer order (the last axis fastest).
void AddAxisCells(const GridReader& r, const YAML::Node& axes, const AblationLimits& limits,
                  std::size_t episodes, AblationGrid* g) {
  if (!axes.IsMap() || axes.size() == 0)
    r.Fail("axes", "expected a non-empty mapping KEY: [VALUES]");
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> values;
  std::size_t combinations = 1;
  for (const auto& kv : axes) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "";
    const std::string where = GridReader::Child("axes", k);
    if (k.empty()) r.Fail("axes", "expected scenario key paths as keys");
    if (!kv.second.IsSequence() || kv.second.size() == 0) {
      r.Fail(where, "expected a non-empty list of values, got " + GridReader::Describe(kv.second));
    }
    keys.push_back(OverrideKey(k));
    values.emplace_back();
    for (const auto& v : kv.second) {
      if (v.IsNull()) r.Fail(where, "a value is empty");
      values.back().push_back(ValueText(v));
    }
    // Checked before the cells exist: a huge product must not be built.
    combinations *= values.back().size();
    if (combinations * std::max<std::size_t>(episodes, 1) > limits.max_runs) {
      r.Fail("axes", "the axes give more than " + std::to_string(limits.max_runs) +
                         " runs (cells x " + std::to_string(episodes) + " episodes)");
    }
  }
  std::vector<std::size_t> index(keys.size(), 0);
  for (std::size_t c = 0; c < combinations; ++c) {
    AblationCell cell;
    for (std::size_t a = 0; a < keys.size(); ++a) {
      cell.name += (a ? ", " : "") + keys[a] + "=" + values[a][index[a]];
      cell.overrides.push_back({keys[a], values[a][index[a]]});
    }
    g->cells.push_back(std::move(cell));
    for (std::size_t a = keys.size(); a-- > 0;) {
      if (++index[a] < values[a].size()) break;
      index[a] = 0;
    }
  }
}

}  // namespace

std::size_t ProtocolEpisodeCount(const AblationProtocol& p, int reps) {
  const std::size_t n = static_cast<std::size_t>(p.reps > 0 ? p.reps : std::max(reps, 0));
  if (p.kind == "forest") return p.densities.size() * 3 * n;
  if (p.kind == "crossing") return p.people.size() * n;
  if (p.kind == "columns") return 3 * n;
  return n;
}

void CheckAblationSize(const AblationGrid& g, const AblationLimits& limits) {
  std::size_t episodes = 0;
  for (const auto& p : g.protocols) episodes += ProtocolEpisodeCount(p, g.reps);
  if (g.cells.size() * episodes > limits.max_runs) {
    throw std::invalid_argument(g.source + ": " + std::to_string(g.cells.size()) + " cells x " +
                                std::to_string(episodes) +
                                " episodes = " + std::to_string(g.cells.size() * episodes) +
                                " runs, more than " + std::to_string(limits.max_runs));
  }
}

AblationGrid ParseAblationGrid(const std::string& text, const std::string& source,
                               const AblationLimits& limits) {
  const GridReader r(source);
  if (text.size() > kMaxGridBytes) {
    r.Fail("", "a grid file is at most " + std::to_string(kMaxGridBytes) + " bytes, got " +
                   std::to_string(text.size()));
  }
  if (FlowDepth(text) > kMaxFlowDepth) {
    r.Fail("",
           "lists and mappings nested deeper than " + std::to_string(kMaxFlowDepth) + " levels");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    r.Fail("", "YAML syntax error: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  r.Keys(root, "",
         {"name", "protocols", "reps", "seed_base", "max_steps", "scenario_dir", "set", "baseline",
          "axes", "cells"});
  AblationGrid g;
  g.source = source;
  g.name =
      root["name"] ? r.Name(root["name"], "name") : std::filesystem::path(source).stem().string();
  if (root["reps"]) g.reps = r.Int(root["reps"], "reps", 1, 1000000);
  if (root["seed_base"])
    g.seed_base = static_cast<unsigned>(r.Int(root["seed_base"], "seed_base", 0, 1 << 30));
  if (root["max_steps"]) g.max_steps = r.Int(root["max_steps"], "max_steps", -1, 100000000);
  if (root["scenario_dir"])
    g.scenario_dir = r.Scalar<std::string>(root["scenario_dir"], "scenario_dir", "a path");
  const YAML::Node protocols = root["protocols"];
  if (!protocols || !protocols.IsSequence() || protocols.size() == 0) {
    r.Fail("protocols", "expected a non-empty list of protocols");
  }
  std::size_t episodes = 0;
  for (std::size_t i = 0; i < protocols.size(); ++i) {
    g.protocols.push_back(ParseProtocol(r, protocols[i], "protocols." + std::to_string(i)));
    episodes += ProtocolEpisodeCount(g.protocols.back(), g.reps);
  }
  if (episodes > limits.max_runs) {
    r.Fail("protocols", "more than " + std::to_string(limits.max_runs) + " episodes");
  }
  const ScenarioOverrides common = SetOf(r, root["set"], "set");

  AblationCell baseline{"baseline", {}};
  if (const YAML::Node b = root["baseline"]) {
    r.Keys(b, "baseline", {"name", "set"});
    if (b["name"]) baseline.name = r.Name(b["name"], "baseline.name");
    baseline.overrides = SetOf(r, b["set"], "baseline.set");
  }
  g.cells.push_back(baseline);
  if (const YAML::Node axes = root["axes"]) AddAxisCells(r, axes, limits, episodes, &g);
  if (const YAML::Node cells = root["cells"]) {
    if (!cells.IsSequence()) r.Fail("cells", "expected a list of {name, set}");
    if (cells.size() * std::max<std::size_t>(episodes, 1) > limits.max_runs) {
      r.Fail("cells", "more than " + std::to_string(limits.max_runs) + " runs");
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string k = "cells." + std::to_string(i);
      r.Keys(cells[i], k, {"name", "set"});
      if (!cells[i]["name"]) r.Fail(k + ".name", "missing (required)");
      g.cells.push_back(
          {r.Name(cells[i]["name"], k + ".name"), SetOf(r, cells[i]["set"], k + ".set")});
    }
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < g.cells.size(); ++i) {
    if (!names.insert(g.cells[i].name).second) {
      r.Fail(i == 0 ? "baseline.name" : "cells", "duplicate cell name '" + g.cells[i].name + "'");
    }
    g.cells[i].overrides.insert(g.cells[i].overrides.begin(), common.begin(), common.end());
  }
  CheckAblationSize(g, limits);
  return g;
}

AblationGrid LoadAblationGrid(const std::string& path, const AblationLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the grid file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseAblationGrid(text.str(), path, limits);
}

}  // namespace spatialchain
