#include "report_fixture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "spatialchain/report/experiment_rows.h"
#include "spatialchain/sim/statistics.h"

namespace spatialchain::report::testing {
namespace {

// Along +x, at most 0.4 m/s, so that the run ends at the last box.
double Speed(const FixtureOptions& o) { return std::min(0.4, 11.0 / (o.ticks * o.dt)); }

ReplayPose Pose(double x, double y, double z, double yaw, double pitch = 0.0) {
  // q = Rz(yaw) * Ry(pitch)
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2), cp = std::cos(pitch / 2),
               sp = std::sin(pitch / 2);
  return {{x, y, z}, {-sy * sp, cy * sp, sy * cp, cy * cp}};
}

std::vector<ReplayLink> Links() {
  ReplayShape base{"box", {0.3, 0.22, 0.12}, 0, 0, {}, Pose(0, 0, 0.12, 0)};
  ReplayShape column{"cylinder", {}, 0.07, 0.5, {}, Pose(0, 0, 0.25, 0)};
  ReplayShape upper{"capsule", {}, 0.05, 0.45, {}, Pose(0, 0, 0.225, 0)};
  ReplayShape fore{"box", {0.04, 0.04, 0.18}, 0, 0, {}, Pose(0, 0, 0.18, 0)};
  ReplayShape tool{"polytope", {}, 0, 0, {{0, 0, 0}, {0.06, 0, 0}, {0, 0.06, 0}, {0, 0, 0.08}}, {}};
  ReplayShape hand{"sphere", {}, 0.05, 0, {}, Pose(0, 0, 0, 0)};
  return {{"base_link", {base}},
          {"torso", {column}},
          {"upper_arm", {upper}},
          {"forearm", {fore}},
          {"tool", {hand, tool}}};
}

std::vector<ReplayObstacle> Boxes() {
  std::vector<ReplayObstacle> out;
  for (int k = 0; k < 12; ++k) {
    const double side = k % 2 ? 1.0 : -1.0;
    out.push_back({{1.0 + 0.9 * k, side * (0.65 + 0.1 * (k % 3)), 0.5 + 0.4 * (k % 3)},
                   {0.15, 0.15, 0.15 + 0.1 * (k % 2)},
                   0.3 * k,
                   {0, 0, 0},
                   "cube"});
  }
  out.push_back({{6.0, 0.0, 1.9}, {0.1, 0.8, 0.05}, 0.0, {0.0, 0.05, 0.0}, "bar"});
  return out;
}

Vec3 CenterAt(const ReplayObstacle& o, double t) {
  return {o.center[0] + t * o.velocity[0], o.center[1] + t * o.velocity[1],
          o.center[2] + t * o.velocity[2]};
}

// Distance from a point to a yawed box (0 inside).
double BoxDistance(const ReplayObstacle& o, double t, const Vec3& p) {
  const Vec3 c = CenterAt(o, t);
  const double dx = p[0] - c[0], dy = p[1] - c[1], cs = std::cos(o.yaw), sn = std::sin(o.yaw);
  const double lx = cs * dx + sn * dy, ly = -sn * dx + cs * dy, lz = p[2] - c[2];
  const double ex = std::max(0.0, std::abs(lx) - o.half_extents[0]);
  const double ey = std::max(0.0, std::abs(ly) - o.half_extents[1]);
  const double ez = std::max(0.0, std::abs(lz) - o.half_extents[2]);
  return std::sqrt(ex * ex + ey * ey + ez * ez);
}

// An axis-aligned box region around p, each face pulled in towards the nearest obstacle.
ReplayPolytope BoxRegion(const Vec3& p, double clearance) {
  const double h = std::clamp(0.25 + clearance, 0.2, 0.8);
  ReplayPolytope r;
  for (int k = 0; k < 8; ++k) {
    r.vertices.push_back({p[0] + (k & 1 ? h : -h), p[1] + (k & 2 ? h : -0.8 * h),
                          std::max(0.0, p[2] + (k & 4 ? h : -h))});
  }
  r.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return r;
}

}  // namespace

ReplayData MakeReplay(const FixtureOptions& o) {
  ReplayData d;
  d.scenario = "synthetic_line";
  d.robot = "synthetic_arm";
  d.dt = o.dt;
  d.margin = 0.02;
  d.links = Links();
  d.obstacles = Boxes();
  d.reference = {{0, 0, 0}, {12, 0, 0}};
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < o.ticks; ++i) {
    ReplayFrame f;
    f.t = i * o.dt;
    const double x = Speed(o) * f.t, wave = 0.6 * std::sin(0.8 * f.t),
                 yaw = 0.1 * std::sin(0.3 * f.t);
    f.link_poses = {Pose(x, 0, 0, yaw), Pose(x, 0, 0.24, yaw), Pose(x, 0, 0.74, yaw, wave),
                    Pose(x + 0.45 * std::sin(wave), 0, 0.74 + 0.45 * std::cos(wave), yaw, 2 * wave),
                    Pose(x + 0.45 * std::sin(wave) + 0.36 * std::sin(2 * wave), 0,
                         0.74 + 0.45 * std::cos(wave) + 0.36 * std::cos(2 * wave), yaw)};
    f.carrot = {x + 0.6, 0, 0};
    f.clearance = INFINITY;
    for (std::size_t l = 0; l < f.link_poses.size(); ++l) {
      for (std::size_t b = 0; b < d.obstacles.size(); ++b) {
        const double c = BoxDistance(d.obstacles[b], f.t, f.link_poses[l].p) - 0.12;
        if (c < f.clearance) {
          f.clearance = c;
          f.closest_link = static_cast<int>(l);
          f.closest_obstacle = static_cast<int>(b);
        }
      }
    }
    f.contact = f.clearance <= 0;
    // The cloud: points on the surfaces of the boxes within 3 m of the base.
    std::vector<const ReplayObstacle*> near;
    for (const ReplayObstacle& b : d.obstacles) {
      const Vec3 c = CenterAt(b, f.t);
      if (std::hypot(c[0] - x, c[1]) < 3.0) near.push_back(&b);
    }
    for (int k = 0; k < o.cloud_points && !near.empty(); ++k) {
      const ReplayObstacle& b = *near[k % near.size()];
      const Vec3 c = CenterAt(b, f.t);
      Vec3 p = {u(rng), u(rng), u(rng)};
      p[k % 3] = p[k % 3] > 0 ? 1.0 : -1.0;
      const double cs = std::cos(b.yaw), sn = std::sin(b.yaw);
      const double lx = p[0] * b.half_extents[0], ly = p[1] * b.half_extents[1];
      f.cloud.push_back(
          {c[0] + cs * lx - sn * ly, c[1] + sn * lx + cs * ly, c[2] + p[2] * b.half_extents[2]});
    }
    for (const ReplayPose& p : f.link_poses) f.regions.push_back(BoxRegion(p.p, f.clearance));
    d.frames.push_back(std::move(f));
  }
  return d;
}

void WriteEpisodeFolder(const std::string& dir, const FixtureOptions& o) {
  std::filesystem::create_directories(dir);
  const ReplayData d = MakeReplay(o);
  WriteReplay(d, dir + "/replay.json");
  std::ofstream csv(dir + "/steps.csv");
  csv << "t,x,y,yaw,q1,q2,u0,u1,u2,u3,u4,stopped,scale,status,iterations,step_us,solve_us,"
         "regions_us,perception_us,clearance,stage,relaxed_links,cloud_points,clamped_planes,"
         "region_clearance,detour_deg\n";
  std::mt19937 rng(o.seed + 1);
  std::exponential_distribution<double> jitter(1.0);
  double min_clearance = INFINITY;
  std::vector<double> step_ms;
  for (const ReplayFrame& f : d.frames) {
    const int i = static_cast<int>(step_ms.size());
    const bool hard = f.clearance < 0.25;
    const double step_us = 600 + 250 * jitter(rng) + (hard ? 3000 : 0);
    step_ms.push_back(step_us * 1e-3);
    min_clearance = std::min(min_clearance, f.clearance);
    const std::string status = hard && i % 7 == 0 ? "max iterations" : "solved";
    csv << fmt::format(
        "{:.4f},{:.6f},0,0,{:.6f},{:.6f},{},0,0,0,0,0,1.000,\"{}\",{},{:.1f},{:.1f},40,50,{:.5f},"
        "{},0,{},0,0.05,0\n",
        f.t, f.link_poses[0].p[0], 0.6 * std::sin(0.8 * f.t), 1.2 * std::sin(0.8 * f.t), Speed(o),
        status, hard ? 25 : 3 + i % 5, step_us, 0.7 * step_us, f.clearance,
        f.t > 0.5 * d.frames.back().t ? 1 : 0, f.cloud.size());
  }
  std::sort(step_ms.begin(), step_ms.end());
  nlohmann::json s = {{"scenario", d.scenario},
                      {"backend", "alddp"},
                      {"success", true},
                      {"contact", false},
                      {"termination", "goal reached"},
                      {"time_s", d.frames.back().t},
                      {"path_length_m", Speed(o) * d.frames.back().t},
                      {"min_clearance_m", min_clearance},
                      {"step_p50_ms", step_ms[step_ms.size() / 2]},
                      {"step_p99_ms", step_ms[step_ms.size() * 99 / 100]},
                      {"solve_p50_ms", 0.4},
                      {"steps", d.frames.size()},
                      {"solve_failures", 0},
                      {"stops", 0},
                      {"stages_reached", 1}};
  std::ofstream(dir + "/summary.json") << s.dump(2) << "\n";
}

void WriteExperimentFolder(const std::string& dir, unsigned seed) {
  std::filesystem::create_directories(dir);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::ofstream csv(dir + "/episodes.csv");
  csv << "protocol,backend,density,pair,rep,seed,success,contact,time_s,path_length_m,"
         "min_clearance_m,step_p50_ms,step_p99_ms,solve_failures,stops,stages_reached,"
         "termination,error\n";
  std::vector<ExperimentRowRecord> rows;
  for (const std::string backend : {"alddp", "ipopt"}) {
    for (double density : {0.4, 0.7}) {
      ExperimentRowRecord row{"forest", "ours", backend, density, 50.0, {}};
      const double hard = (backend == "ipopt" ? 0.25 : 0.1) + (density > 0.5 ? 0.15 : 0.0);
      for (int pair = 0; pair < 3; ++pair) {
        for (int rep = 0; rep < 3; ++rep) {
          const bool contact = u(rng) < 0.3 * hard, success = !contact && u(rng) > hard;
          const double length = 20.0 + 2.0 * u(rng) + 3 * density;
          const double p50 = (backend == "ipopt" ? 6.0 : 0.8) * (0.8 + 0.4 * u(rng));
          for (int k = 0; k < 200; ++k)
            row.step_ms.push_back(p50 * (0.5 + std::pow(u(rng), 3) * 4));
          csv << fmt::format(
              "forest,{},{},{},{},{},{},{},{:.2f},{:.3f},{:.4f},{:.3f},{:.3f},0,0,0,"
              "\"{}\",\"\"\n",
              backend, density, pair, rep, 1 + 1000 * pair + rep, success ? 1 : 0, contact ? 1 : 0,
              40 + 10 * u(rng), length, contact ? 0.0 : 0.01 + 0.1 * u(rng), p50, 3 * p50,
              contact ? "contact base_link / cube" : (success ? "goal reached" : "time limit"));
          // Episode folders for the first repetition of every pair (the others have none).
          if (rep == 0) {
            FixtureOptions fo;
            fo.ticks = 40;
            fo.seed = 100 + pair;
            WriteEpisodeFolder(dir + "/" + EpisodeFolderName("ours", backend, density, pair, rep),
                               fo);
          }
        }
      }
      rows.push_back(std::move(row));
    }
  }
  WriteExperimentRows(rows, dir + "/rows.json");
  std::ofstream(dir + "/table.md")
      << "| Algorithm | Density | Success Rate |\n|---|---|---|\n| ours (alddp) | 0.4 | 0.89 |\n"
         "\nPaper (Table I): ours 0.9 / 26.24 m.\n";
}

}  // namespace spatialchain::report::testing

namespace spatialchain::report::testing {
namespace {

nlohmann::json CiJson(const MeanCi& m) {
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"mean", num(m.mean)}, {"ci", {num(m.ci.lo), num(m.ci.hi)}}, {"n", m.n}};
}

struct SyntheticEpisode {
  bool refused = false, success = false, contact = false;
  double path = 0.0, p50 = 0.0, failures = 0.0, stuck = 0.0;
};

std::vector<SyntheticEpisode> SyntheticEpisodes(std::size_t cell, int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<SyntheticEpisode> out(n);
  for (auto& e : out) {
    e.refused = cell == 2;
    e.success = u(*rng) < (cell == 0 ? 0.9 : 0.55);
    e.contact = !e.success && u(*rng) < 0.3;
    e.path = 20.0 + 5.0 * u(*rng);
    e.p50 = 0.3 + 0.4 * u(*rng);
    e.failures = std::floor(20.0 * u(*rng) * static_cast<double>(cell));
    e.stuck = e.success ? 0.0 : 30.0 * u(*rng);
  }
  return out;
}

// One row of table.json as merge writes it (cell 0 is the baseline).
nlohmann::json AblationCell(const std::string& name, const std::vector<SyntheticEpisode>& eps,
                            const std::vector<SyntheticEpisode>& base, bool baseline) {
  int ran = 0, successes = 0, contacts = 0, errors = 0, b = 0, c = 0;
  std::vector<double> lengths, failures, stuck, path, base_path, p50, base_p50;
  for (std::size_t i = 0; i < eps.size(); ++i) {
    const SyntheticEpisode& e = eps[i];
    if (e.refused) {
      ++errors;
      continue;
    }
    ++ran;
    successes += e.success;
    contacts += e.contact;
    if (e.success) lengths.push_back(e.path);
    failures.push_back(e.failures);
    stuck.push_back(e.stuck);
    b += base[i].success && !e.success;
    c += !base[i].success && e.success;
    const bool both = base[i].success && e.success;
    path.push_back(both ? e.path : NAN);
    base_path.push_back(both ? base[i].path : NAN);
    p50.push_back(e.p50);
    base_p50.push_back(base[i].p50);
  }
  const Interval w = WilsonInterval(successes, ran);
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json j = {{"cell", name},
                      {"episodes", eps.size()},
                      {"expected", eps.size()},
                      {"errors", errors},
                      {"successes", successes},
                      {"success_rate", ran ? num(static_cast<double>(successes) / ran) : nullptr},
                      {"success_ci", {w.lo, w.hi}},
                      {"contacts", contacts},
                      {"path_length_m", CiJson(MeanWithInterval(lengths))},
                      {"solve_failures_mean", num(MeanWithInterval(failures).mean)},
                      {"stuck_time_mean_s", num(MeanWithInterval(stuck).mean)}};
  if (ran) {  // the step quantiles come from the episodes that ran
    std::vector<double> steps;
    for (const auto& e : eps) steps.push_back(e.p50);
    j["step_p50_ms"] = Quantile(steps, 0.5);
    j["step_p99_ms"] = Quantile(steps, 0.99) * 20.0;
  }
  if (!baseline) {
    j["vs_baseline"] = {{"pairs", ran},
                        {"b", b},
                        {"c", c},
                        {"mcnemar_p", McNemarExactP(b, c)},
                        {"path_length_diff_m", CiJson(PairedDifference(base_path, path))},
                        {"step_p50_diff_ms", CiJson(PairedDifference(base_p50, p50))}};
  }
  return j;
}

}  // namespace

std::vector<std::string> AblationCellNames() {
  return {"shipped", "collision_form=alpha", "refused & <all>",
          "x</script><script>alert(\"pwn\")</script><b>&amp;"};
}

void WriteAblationFolder(const std::string& dir, unsigned seed) {
  std::mt19937 rng(seed);
  const std::vector<std::string> names = AblationCellNames();
  nlohmann::json groups = nlohmann::json::array();
  for (const std::string group : {"forest 0.4", "forest 0.7", "multifaceted"}) {
    std::vector<std::vector<SyntheticEpisode>> cells;
    for (std::size_t c = 0; c < names.size(); ++c) cells.push_back(SyntheticEpisodes(c, 12, &rng));
    nlohmann::json g = {{"group", group}, {"cells", nlohmann::json::array()}};
    for (std::size_t c = 0; c < names.size(); ++c)
      g["cells"].push_back(AblationCell(names[c], cells[c], cells[0], c == 0));
    groups.push_back(g);
  }
  const int runs = static_cast<int>(3 * 12 * names.size());
  const nlohmann::json table = {{"format", "spatialchain-ablation-table"},
                                {"version", 1},
                                {"grid", "tiny</title><i>grid"},
                                {"hash", "0123456789abcdef"},
                                {"timing", true},
                                {"runs", runs},
                                {"present", runs},
                                {"duplicates", 0},
                                {"conflicting_duplicates", 0},
                                {"groups", groups}};
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/table.json") << table.dump(1) << "\n";
  std::ofstream(dir + "/grid.json")
      << nlohmann::json({{"format", "spatialchain-ablation"}, {"hash", "0123456789abcdef"}}).dump()
      << "\n";
}

}  // namespace spatialchain::report::testing
