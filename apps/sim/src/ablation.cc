#include "spatialchain/sim/ablation.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ablation_io.h"
#include "spatialchain/sim/paths.h"

namespace spatialchain {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A grid's relative path: beside the grid file, else from the working directory, else data/.
std::string ResolvePath(const std::string& path, const std::string& grid_source) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  const fs::path beside = fs::path(grid_source).parent_path() / path;
  if (fs::exists(beside)) return beside.lexically_normal().string();
  if (fs::exists(path)) return path;
  return DataPath(path);
}

std::string GroupOf(const EpisodeSpec& s) {
  if (s.protocol == "forest") return fmt::format("forest {}", s.density);
  if (s.protocol == "crossing") return fmt::format("crossing k={}", s.density);
  if (s.protocol == "scenario") return "scenario " + fs::path(s.scenario_file).stem().string();
  return s.protocol;
}

json CanonicalGrid(const AblationPlan& p, const std::vector<std::string>& files) {
  json protocols = json::array();
  for (const AblationProtocol& q : p.grid.protocols) {
    protocols.push_back({{"kind", q.kind},
                         {"densities", q.kind == "forest" ? json(q.densities) : json()},
                         {"people", q.kind == "crossing" ? json(q.people) : json()},
                         {"scenario", q.scenario},
                         {"reps", q.reps > 0 ? q.reps : p.grid.reps}});
  }
  json cells = json::array();
  for (const AblationCell& c : p.grid.cells) {
    json set = json::array();
    for (const ScenarioOverride& o : c.overrides) set.push_back({o.key, o.value});
    cells.push_back({{"name", c.name}, {"set", set}});
  }
  // The scenario files by name and content: a changed file is another grid.
  json scenarios = json::array();
  for (const std::string& f : files) {
    scenarios.push_back(
        {fs::path(f).filename().string(), ablation::Fnv1a64Hex(ablation::ReadText(f))});
  }
  return {{"name", p.grid.name},
          {"protocols", protocols},
          {"seed_base", p.grid.seed_base},
          {"max_steps", p.grid.max_steps},
          {"timing", p.timing},
          {"cells", cells},
          {"scenarios", scenarios},
          {"episodes", p.episodes.size()},
          {"episode_groups", p.episode_groups}};
}

}  // namespace

bool AblationOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (out.empty()) return fail("no output folder (--out DIR)");
  if (reps == 0 || reps < -1 || reps > 1000000)
    return fail("reps must be in 1..1000000, got " + std::to_string(reps));
  if (seed_base > (1ll << 30)) return fail("seed base must be at most 2^30");
  if (max_steps < -2) return fail("max steps must be >= -1");
  if (jobs < 1 || jobs > 1024) return fail("jobs must be in 1..1024, got " + std::to_string(jobs));
  if (shards < 1 || shard < 1 || shard > shards) {
    return fail(fmt::format("shard must be K/N with 1 <= K <= N, got {}/{}", shard, shards));
  }
  return true;
}

AblationPlan PlanAblation(const AblationGrid& grid, const AblationOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("ablate: " + why);
  AblationPlan p;
  p.grid = grid;
  p.timing = o.timing;
  if (o.reps > 0) {
    p.grid.reps = o.reps;
    for (auto& q : p.grid.protocols) q.reps = -1;  // --reps replaces every protocol's
  }
  if (o.seed_base >= 0) p.grid.seed_base = static_cast<unsigned>(o.seed_base);
  if (o.max_steps != -2) p.grid.max_steps = o.max_steps;
  CheckAblationSize(p.grid);
  std::vector<std::string> files;
  for (const AblationProtocol& q : p.grid.protocols) {
    ExperimentOptions eo;
    eo.protocol = q.kind;
    eo.reps = q.reps > 0 ? q.reps : p.grid.reps;
    eo.seed_base = p.grid.seed_base;
    eo.densities = q.densities;
    eo.people = q.people;
    eo.scenario_dir = ResolvePath(p.grid.scenario_dir, grid.source);
    eo.scenario_file = ResolvePath(q.scenario, grid.source);
    for (const EpisodeSpec& s : ProtocolEpisodes(eo)) {
      if (!fs::exists(s.scenario_file)) {
        throw std::invalid_argument(grid.source + ": " + s.scenario_file +
                                    ": no such scenario file");
      }
      if (std::find(files.begin(), files.end(), s.scenario_file) == files.end()) {
        files.push_back(s.scenario_file);
      }
      p.episode_groups.push_back(GroupOf(s));
      p.episode_keys.push_back(
          fmt::format("{}/p{}/r{}/s{}", p.episode_groups.back(), s.pair, s.rep, s.seed));
      p.episodes.push_back(s);
    }
  }
  std::sort(files.begin(), files.end());
  p.manifest = CanonicalGrid(p, files).dump();
  p.hash = ablation::Fnv1a64Hex(p.manifest);
  return p;
}

void ValidateAblation(const AblationPlan& p) {
  std::set<std::string> seen;
  for (const AblationCell& c : p.grid.cells) {
    seen.clear();
    for (std::size_t e = 0; e < p.episodes.size(); ++e) {
      if (!seen.insert(p.episodes[e].protocol + p.episodes[e].scenario_file).second) continue;
      try {
        EpisodeScenario(p.episodes[e], c.overrides);
      } catch (const std::invalid_argument& ex) {
        throw std::invalid_argument(p.grid.source + ": cell '" + c.name + "': " + ex.what());
      }
    }
  }
}

std::vector<std::size_t> ShardRuns(std::size_t runs, int shard, int shards) {
  std::vector<std::size_t> v;
  for (std::size_t i = static_cast<std::size_t>(shard - 1); i < runs; i += shards) v.push_back(i);
  return v;
}

}  // namespace spatialchain
