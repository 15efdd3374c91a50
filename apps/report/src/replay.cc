#include "spatialchain/report/replay.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "base64.h"
#include "replay_streams.h"

namespace spatialchain::report {
namespace {

using nlohmann::json;

// One link's region on the int16 grid, as triangles (fans of the facets).
struct QuantRegion {
  std::vector<std::int16_t> vertices;    // 3 per vertex
  std::vector<std::uint16_t> triangles;  // 3 per triangle
  bool operator==(const QuantRegion& o) const {
    return vertices == o.vertices && triangles == o.triangles;
  }
};
using QuantRegionSet = std::vector<QuantRegion>;  // one per link; empty set: none this tick

struct Grid {
  Vec3 origin = {0.0, 0.0, 0.0};
  double quantum = 0.002;
  std::int16_t Q(double x, int axis) const {
    const double v = std::round((x - origin[axis]) / quantum);
    return static_cast<std::int16_t>(std::clamp(v, -32767.0, 32767.0));
  }
};

void Check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("replay: " + what);
}

void Validate(const ReplayData& d) {
  const std::size_t nl = d.links.size();
  Check(std::isfinite(d.dt) && d.dt > 0, "dt must be finite and > 0, got " + std::to_string(d.dt));
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    const ReplayFrame& f = d.frames[i];
    const std::string at = "frame " + std::to_string(i) + ": ";
    Check(std::isfinite(f.t), at + "t is not finite");
    Check(f.link_poses.size() == nl, at + "expected " + std::to_string(nl) + " link poses, got " +
                                         std::to_string(f.link_poses.size()));
    Check(f.regions.empty() || f.regions.size() == nl, at + "expected 0 or " + std::to_string(nl) +
                                                           " regions, got " +
                                                           std::to_string(f.regions.size()));
    Check(f.closest_link >= -1 && f.closest_link < static_cast<int>(nl),
          at + "closest_link out of range: " + std::to_string(f.closest_link));
    Check(f.closest_obstacle >= -1 && f.closest_obstacle < static_cast<int>(d.obstacles.size()),
          at + "closest_obstacle out of range: " + std::to_string(f.closest_obstacle));
    for (const ReplayPolytope& r : f.regions) {
      Check(r.vertices.size() <= 65535, at + "a region has more than 65535 vertices");
      for (const auto& face : r.faces) {
        Check(face.size() >= 3 || r.vertices.empty(), at + "a region face has < 3 vertices");
        for (int v : face) {
          Check(v >= 0 && v < static_cast<int>(r.vertices.size()),
                at + "region face index " + std::to_string(v) + " out of range [0, " +
                    std::to_string(r.vertices.size()) + ")");
        }
      }
    }
  }
}

// Grid centred on everything quantised; coarser than asked only when the scene is huge.
Grid MakeGrid(const ReplayData& d, double quantum) {
  Vec3 lo = {INFINITY, INFINITY, INFINITY}, hi = {-INFINITY, -INFINITY, -INFINITY};
  auto grow = [&](const Vec3& p) {
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(p[a])) continue;
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  };
  for (const auto& f : d.frames) {
    for (const auto& p : f.cloud) grow(p);
    for (const auto& r : f.regions) {
      for (const auto& p : r.vertices) grow(p);
    }
  }
  Grid g;
  g.quantum = quantum;
  for (int a = 0; a < 3; ++a) {
    if (lo[a] > hi[a]) continue;
    g.origin[a] = 0.5 * (lo[a] + hi[a]);
    g.quantum = std::max(g.quantum, 0.5 * (hi[a] - lo[a]) / 32000.0);
  }
  return g;
}

QuantRegionSet Quantise(const std::vector<ReplayPolytope>& regions, const Grid& g) {
  QuantRegionSet set(regions.size());
  for (std::size_t l = 0; l < regions.size(); ++l) {
    const ReplayPolytope& r = regions[l];
    for (const Vec3& p : r.vertices) {
      for (int a = 0; a < 3; ++a) set[l].vertices.push_back(g.Q(p[a], a));
    }
    for (const auto& face : r.faces) {
      for (std::size_t k = 1; k + 1 < face.size(); ++k) {
        set[l].triangles.push_back(static_cast<std::uint16_t>(face[0]));
        set[l].triangles.push_back(static_cast<std::uint16_t>(face[k]));
        set[l].triangles.push_back(static_cast<std::uint16_t>(face[k + 1]));
      }
    }
  }
  return set;
}

// Frames whose regions are stored at stride k: at least k ticks apart, and only when changed.
std::vector<int> RegionTicks(const std::vector<QuantRegionSet>& sets, int k) {
  std::vector<int> ticks;
  for (int i = 0; i < static_cast<int>(sets.size()); ++i) {
    if (sets[i].empty()) continue;
    if (!ticks.empty() && (i - ticks.back() < k || sets[i] == sets[ticks.back()])) continue;
    ticks.push_back(i);
  }
  return ticks;
}

std::size_t B64(std::size_t raw) { return (raw + 2) / 3 * 4 + 64; }  // + the stream's JSON

std::size_t EstimateBytes(const ReplayData& d, const std::vector<QuantRegionSet>& sets,
                          std::size_t header, int stride, int bound) {
  const std::size_t n = d.frames.size(), nl = d.links.size();
  std::size_t cloud = 0;
  for (const auto& f : d.frames) cloud += std::min<std::size_t>(f.cloud.size(), bound);
  std::size_t verts = 0, tris = 0;
  const std::vector<int> ticks = RegionTicks(sets, stride);
  for (int i : ticks) {
    for (const auto& r : sets[i]) {
      verts += r.vertices.size();
      tris += r.triangles.size();
    }
  }
  return header + B64(4 * n) + B64(28 * n * nl) + B64(12 * n) + B64(4 * n) + B64(n) + B64(4 * n) +
         B64(2 * n) + B64(2 * 3 * cloud) + B64(4 * ticks.size()) + B64(4 * ticks.size() * nl) +
         B64(2 * verts) + B64(2 * tris);
}

json PoseJson(const ReplayPose& p) { return {{"p", p.p}, {"q", p.q}}; }

json HeaderJson(const ReplayData& d) {
  json j = {{"format", "spatialchain-replay"},
            {"version", 1},
            {"scenario", d.scenario},
            {"robot", d.robot},
            {"dt", d.dt},
            {"margin", d.margin},
            {"ticks", d.frames.size()}};
  j["links"] = json::array();
  for (const auto& l : d.links) {
    json shapes = json::array();
    for (const auto& s : l.shapes) {
      shapes.push_back({{"kind", s.kind},
                        {"size", s.size},
                        {"radius", s.radius},
                        {"length", s.length},
                        {"vertices", s.vertices},
                        {"origin", PoseJson(s.origin)}});
    }
    j["links"].push_back({{"name", l.name}, {"shapes", shapes}});
  }
  j["obstacles"] = json::array();
  for (const auto& o : d.obstacles) {
    j["obstacles"].push_back({{"center", o.center},
                              {"half_extents", o.half_extents},
                              {"yaw", o.yaw},
                              {"velocity", o.velocity},
                              {"label", o.label}});
  }
  j["reference"] = d.reference;
  return j;
}

// Uniform subsample of at most `bound` indices of n.
template <typename F>
void Subsample(std::size_t n, int bound, F&& take) {
  const std::size_t m = std::min<std::size_t>(n, bound);
  for (std::size_t j = 0; j < m; ++j) take(j * n / m);
}

}  // namespace

bool ReplayOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (max_cloud_points < 0 || max_cloud_points > 65535) {
    return fail("max_cloud_points must be in [0, 65535], got " + std::to_string(max_cloud_points));
  }
  if (region_every < 1)
    return fail("region_every must be >= 1, got " + std::to_string(region_every));
  if (!(quantum > 0) || !std::isfinite(quantum)) {
    return fail("quantum must be finite and > 0, got " + std::to_string(quantum));
  }
  if (max_bytes < 1024) return fail("max_bytes must be >= 1024, got " + std::to_string(max_bytes));
  return true;
}

std::string EncodeReplay(const ReplayData& d, const ReplayOptions& o, ReplayStats* stats) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("replay options: " + why);
  Validate(d);
  const Grid grid = MakeGrid(d, o.quantum);
  std::vector<QuantRegionSet> sets(d.frames.size());
  for (std::size_t i = 0; i < d.frames.size(); ++i) sets[i] = Quantise(d.frames[i].regions, grid);
  json header = HeaderJson(d);
  const std::size_t header_bytes = header.dump().size() + 512;

  // Regions first get sparser (up to 16× the asked stride), then the cloud bound halves.
  int stride = 0, bound = o.max_cloud_points;
  for (;; bound /= 2) {
    for (int k = o.region_every; k <= 16 * o.region_every; k *= 2) {
      if (EstimateBytes(d, sets, header_bytes, k, bound) <= o.max_bytes) {
        stride = k;
        break;
      }
    }
    if (stride > 0 || bound == 0) break;
  }
  if (stride == 0) {
    throw std::runtime_error("replay: " + std::to_string(d.frames.size()) +
                             " ticks do not fit in " + std::to_string(o.max_bytes) +
                             " bytes even without cloud and with sparse regions");
  }

  StreamSet s;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    const ReplayFrame& f = d.frames[i];
    s.f32("t").push_back(static_cast<float>(f.t));
    for (const ReplayPose& p : f.link_poses) {
      for (double v : p.p) s.f32("poses").push_back(static_cast<float>(v));
      for (double v : p.q) s.f32("poses").push_back(static_cast<float>(v));
    }
    for (double v : f.carrot) s.f32("carrot").push_back(static_cast<float>(v));
    s.f32("clearance").push_back(static_cast<float>(f.clearance));
    s.u8("contact").push_back(f.contact ? 1 : 0);
    s.i16("closest").push_back(static_cast<std::int16_t>(f.closest_link));
    s.i16("closest").push_back(static_cast<std::int16_t>(f.closest_obstacle));
    int kept = 0;
    Subsample(f.cloud.size(), bound, [&](std::size_t j) {
      for (int a = 0; a < 3; ++a) s.i16("cloud").push_back(grid.Q(f.cloud[j][a], a));
      ++kept;
    });
    s.u16("cloud_count").push_back(static_cast<std::uint16_t>(kept));
  }
  const std::vector<int> ticks = RegionTicks(sets, stride);
  for (int i : ticks) {
    s.u32("region_ticks").push_back(static_cast<std::uint32_t>(i));
    for (const QuantRegion& r : sets[i]) {
      s.u16("region_counts").push_back(static_cast<std::uint16_t>(r.vertices.size() / 3));
      s.u16("region_counts").push_back(static_cast<std::uint16_t>(r.triangles.size() / 3));
      auto& v = s.i16("region_vertices");
      v.insert(v.end(), r.vertices.begin(), r.vertices.end());
      auto& t = s.u16("region_triangles");
      t.insert(t.end(), r.triangles.begin(), r.triangles.end());
    }
  }
  header["grid"] = {{"origin", grid.origin}, {"quantum", grid.quantum}};
  header["cloud_bound"] = bound;
  header["region_stride"] = stride;
  header["streams"] = s.ToJson();
  std::string text = header.dump();
  if (stats) {
    stats->bytes = text.size();
    stats->region_stride = stride;
    stats->cloud_bound = bound;
    stats->region_frames = static_cast<int>(ticks.size());
    stats->quantum = grid.quantum;
  }
  return text;
}

ReplayStats WriteReplay(const ReplayData& data, const std::string& path,
                        const ReplayOptions& options) {
  ReplayStats stats;
  const std::string text = EncodeReplay(data, options, &stats);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << text << "\n";
  if (!out) throw std::runtime_error(path + ": write failed");
  return stats;
}

}  // namespace spatialchain::report
