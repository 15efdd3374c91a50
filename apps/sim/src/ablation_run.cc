// RunAblation: a shard's episodes, appended one line each to the run folder.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ablation_io.h"
#include "spatialchain/sim/ablation.h"
#include "spatialchain/sim/statistics.h"

namespace spatialchain {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Writes grid.json (and grid.yaml, the text as given) or checks that the folder holds this grid.
void PrepareFolder(const AblationPlan& p, const std::string& grid_text, const std::string& dir) {
  fs::create_directories(dir);
  const json existing = ablation::ReadManifest(dir);
  if (!existing.is_null()) {
    if (existing.at("hash") != p.hash) {
      throw std::invalid_argument(dir + " holds the runs of another grid (hash " +
                                  existing.at("hash").get<std::string>() + ", this grid " + p.hash +
                                  ": other cells, protocols, reps, seeds, step limit, timing or "
                                  "scenario files); use another --out");
    }
    return;
  }
  const json manifest = {{"format", ablation::kFormat},
                         {"version", 1},
                         {"hash", p.hash},
                         {"grid", json::parse(p.manifest)}};
  // Written aside and renamed: shards starting together in one folder never see half a file.
  const std::string tmp = dir + "/.grid.json." + std::to_string(::getpid());
  std::ofstream(tmp) << manifest.dump(1) << "\n";
  fs::rename(tmp, dir + "/" + ablation::kManifest);
  std::ofstream(dir + "/grid.yaml") << grid_text;
}

// Step times on log bins of 10^(1/100) (2.3 %): pooled quantiles of a cell from its lines.
json StepHistogram(const EpisodeResult& r) {
  std::map<int, int> bins;
  for (const StepRecord& s : r.log) {
    const double us = std::max(1.0, s.timing.total_us);
    ++bins[static_cast<int>(std::floor(100.0 * std::log10(us)))];
  }
  json h = json::array();
  for (const auto& [bin, count] : bins) h.push_back({bin, count});
  return h;
}

json EpisodeLine(const AblationPlan& p, std::size_t cell, std::size_t e, const Scenario* sc,
                 const EpisodeResult& r, const std::string& error, double wall_s) {
  const EpisodeSpec& s = p.episodes[e];
  json j = {{"cell", p.grid.cells[cell].name},
            {"cell_index", cell},
            {"episode", p.episode_keys[e]},
            {"episode_index", e},
            {"group", p.episode_groups[e]},
            {"protocol", s.protocol},
            {"density", s.density},
            {"pair", s.pair},
            {"rep", s.rep},
            {"seed", s.seed},
            {"controller", sc ? sc->controller.id : ""},
            {"backend", sc ? sc->controller.backend : ""},
            {"error", error}};
  if (p.timing) j["wall_s"] = wall_s;  // the whole run of the episode, loading included
  if (!error.empty()) return j;
  j.update({{"success", r.success},
            {"contact", r.contact},
            {"contact_kind", r.contact_kind},
            {"contact_link", r.contact_link},
            {"contact_obstacle", r.contact_obstacle},
            {"termination", r.termination},
            {"time_s", r.time},
            {"path_length_m", r.path_length},
            {"goal_distance_m", r.goal_distance},
            {"min_clearance_m", std::isfinite(r.min_clearance) ? json(r.min_clearance) : json()},
            {"steps", r.steps},
            {"solve_failures", r.solve_failures},
            {"stops", r.stops},
            {"stages_reached", r.stages_reached},
            {"stuck_events", r.stuck_events},
            {"stuck_time_s", r.stuck_time},
            {"slack_ticks", r.slack_ticks},
            {"max_plan_slack_m", r.max_plan_slack}});
  if (p.timing) {
    j.update({{"step_p50_ms", r.step_p50_ms},
              {"step_p99_ms", r.step_p99_ms},
              {"solve_p50_ms", r.solve_p50_ms},
              {"planning_ms", r.planning_ms},
              {"ground_truth_ms", r.ground_truth_ms},
              {"overruns", r.overruns},
              {"step_hist", StepHistogram(r)}});
  }
  return j;
}

// Appends whole lines, each flushed to the disk before the next episode counts as done.
class LineWriter {
 public:
  explicit LineWriter(const std::string& path) : path_(path) {
    ablation::TruncatePartialLine(path);
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd_ < 0) throw std::runtime_error(path + ": cannot open for appending");
  }
  ~LineWriter() { ::close(fd_); }
  void Append(const json& line) {
    const std::string text = line.dump() + "\n";
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
      if (n < 0) throw std::runtime_error(path_ + ": write failed");
      done += static_cast<std::size_t>(n);
    }
    ::fsync(fd_);
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mutex_;
};

// The run indices the folder's lines hold (checked against the plan's cells and episodes).
std::set<std::size_t> HeldRuns(const AblationPlan& p, const std::string& dir) {
  std::set<std::size_t> held;
  for (const json& line : ablation::ReadLines(dir)) {
    const auto c = line.at("cell_index").get<std::size_t>(),
               e = line.at("episode_index").get<std::size_t>();
    if (c >= p.grid.cells.size() || e >= p.episodes.size() ||
        line.at("cell") != p.grid.cells[c].name || line.at("episode") != p.episode_keys[e]) {
      throw std::invalid_argument(dir + ": a line does not belong to this grid (cell " +
                                  line.at("cell").get<std::string>() + ", episode " +
                                  line.at("episode").get<std::string>() + ")");
    }
    held.insert(c * p.episodes.size() + e);
  }
  return held;
}

}  // namespace

AblationRunSummary RunAblation(const AblationPlan& p, const std::string& grid_text,
                               const AblationOptions& o,
                               const std::function<void(std::size_t, std::size_t)>& progress) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("ablate: " + why);
  PrepareFolder(p, grid_text, o.out);
  AblationRunSummary sum;
  sum.lines_file = fmt::format("{}/episodes-{}-of-{}.jsonl", o.out, o.shard, o.shards);
  LineWriter writer(sum.lines_file);  // drops our own half-written last line first
  const std::set<std::size_t> held = HeldRuns(p, o.out);
  std::vector<std::size_t> todo;
  for (std::size_t i : ShardRuns(p.runs(), o.shard, o.shards)) {
    ++sum.shard_runs;
    if (held.count(i))
      ++sum.skipped;
    else
      todo.push_back(i);
  }
  std::atomic<std::size_t> next{0}, done{0}, errors{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;  // a write that failed: stop and rethrow
  auto worker = [&]() {
    for (std::size_t t = next++; t < todo.size(); t = next++) {
      const std::size_t cell = todo[t] / p.episodes.size(), e = todo[t] % p.episodes.size();
      std::optional<Scenario> sc;
      EpisodeResult r;
      std::string error;
      const auto start = std::chrono::steady_clock::now();
      try {
        sc = EpisodeScenario(p.episodes[e], p.grid.cells[cell].overrides);
        EpisodeOptions eo;
        eo.max_steps = p.grid.max_steps;
        r = RunEpisode(*sc, eo);
      } catch (const std::exception& ex) {
        error = ex.what();
        ++errors;
      }
      try {
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        writer.Append(EpisodeLine(p, cell, e, sc ? &*sc : nullptr, r, error, wall));
      } catch (...) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (!failure) failure = std::current_exception();
        next = todo.size();
        return;
      }
      const std::size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, todo.size());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::min<int>(o.jobs, static_cast<int>(todo.size())); ++t)
    threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  sum.ran = done;
  sum.errors = errors;
  return sum;
}

}  // namespace spatialchain
