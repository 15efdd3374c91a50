// spatialchain region: the convex free region around one skeleton segment, from a point cloud
// file (PCD / XYZ) or from box obstacles sampled on their surfaces.
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "json_io.h"
#include "number_list.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/link_seed.h"
#include "spatialchain/regions/obstacle_box.h"
#include "spatialchain/regions/point_cloud_io.h"
#include "spatialchain/regions/region_builder.h"

namespace spatialchain::cli {
namespace {

struct RegionArgs {
  std::string cloud;
  std::string obstacles;
  std::string segment;
  std::string box = "0.4,0.3,0.3";
  std::string method = "ellipsoid";
  std::string bounds;
  double margin = 0.0;
  double resolution = 0.05;
  int max_planes = RegionOptions{}.max_planes;
  bool json = false;
};

// [{"center": [x, y, z], "size": [sx, sy, sz] | "half_extents": [hx, hy, hz], "yaw": θ}, …]
// (or {"boxes": [...]}).
std::vector<ObstacleBox> ReadObstacles(const std::string& path) {
  nlohmann::json j;
  try {
    j = json_io::ReadJsonFile(path);
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
  if (j.is_object() && j.contains("boxes")) j = j["boxes"];
  if (!j.is_array())
    throw UsageError(path + ": expected a JSON array of boxes (or {\"boxes\": [...]})");
  std::vector<ObstacleBox> boxes;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string where = path + ": boxes[" + std::to_string(i) + "]";
    const nlohmann::json& e = j[i];
    if (!e.is_object()) throw UsageError(where + ": expected an object");
    try {
      ObstacleBox box;
      if (!e.contains("center")) throw UsageError(where + ": missing \"center\"");
      const Eigen::VectorXd c = json_io::VectorFromJson(e["center"], where + ".center");
      if (c.size() != 3) throw UsageError(where + ".center: expected 3 numbers");
      box.center = c;
      Eigen::VectorXd h;
      if (e.contains("size")) {
        h = 0.5 * json_io::VectorFromJson(e["size"], where + ".size");
      } else if (e.contains("half_extents")) {
        h = json_io::VectorFromJson(e["half_extents"], where + ".half_extents");
      } else {
        throw UsageError(where + ": missing \"size\" (or \"half_extents\")");
      }
      if (h.size() != 3) throw UsageError(where + ".size: expected 3 numbers");
      box.half_extents = h;
      if (e.contains("yaw")) {
        if (!e["yaw"].is_number()) throw UsageError(where + ".yaw: expected a number");
        box.yaw = e["yaw"].get<double>();
      }
      std::string why;
      if (!box.IsValid(&why)) throw UsageError(where + ": " + why);
      boxes.push_back(box);
    } catch (const std::invalid_argument& ex) {
      throw UsageError(ex.what());
    }
  }
  return boxes;
}

LinkSeed SeedFromArgs(const RegionArgs& a) {
  const std::vector<double> seg = ParseNumberList(a.segment, 6, "--segment", "x1,y1,z1,x2,y2,z2");
  const std::vector<double> abc = ParseNumberList(a.box, 3, "--box", "a,b,c");
  LinkSeed seed;
  seed.p1 = Eigen::Vector3d(seg[0], seg[1], seg[2]);
  seed.p2 = Eigen::Vector3d(seg[3], seg[4], seg[5]);
  seed.box = Eigen::Vector3d(abc[0], abc[1], abc[2]);
  std::string why;
  if (!seed.IsValid(&why)) throw UsageError("--segment/--box: " + why);
  return seed;
}

RegionOptions OptionsFromArgs(const RegionArgs& a) {
  RegionOptions options;
  try {
    options.method = ParseRegionMethod(a.method);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--method: ") + e.what());
  }
  options.margin = a.margin;
  options.resolution = a.resolution;
  options.max_planes = a.max_planes;
  if (!a.bounds.empty()) {
    const auto v = ParseNumberList(a.bounds, 6, "--bounds", "xmin,ymin,zmin,xmax,ymax,zmax");
    options.use_bounds = true;
    options.bounds =
        Eigen::AlignedBox3d(Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5]));
  }
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(why);
  return options;
}

// The cloud of --cloud (read) or of --obstacles (sampled); `source` says which for the report.
PointCloud CloudFromArgs(const RegionArgs& a, CloudReadInfo* read, std::string* source) {
  if (!a.cloud.empty()) {
    PointCloud cloud;
    try {
      cloud = ReadPointCloud(a.cloud, read);  // errors name the file and line
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());
    }
    *source = a.cloud;
    if (read->non_finite_dropped > 0) {
      std::cerr << fmt::format(
          "spatialchain: warning: {}: dropped {} of {} points with a non-finite coordinate\n",
          a.cloud, read->non_finite_dropped, read->points_in_file);
    }
    return cloud;
  }
  if (!(a.resolution > 0.0)) throw UsageError("--resolution: expected > 0 to sample --obstacles");
  const std::vector<ObstacleBox> boxes = ReadObstacles(a.obstacles);
  *source = fmt::format("{} ({} boxes sampled at {} m)", a.obstacles, boxes.size(), a.resolution);
  return SampleBoxSurfaces(boxes, a.resolution);
}

void PrintJson(const Region& r, long cloud_points, const CloudReadInfo& read) {
  auto rows = [](const Eigen::MatrixXd& m) {
    std::vector<std::vector<double>> out(static_cast<std::size_t>(m.rows()));
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index k = 0; k < m.cols(); ++k) out[i].push_back(m(i, k) + 0.0);  // no -0
    }
    return out;
  };
  nlohmann::ordered_json j;
  j["A"] = rows(r.A);
  j["b"] = std::vector<double>(r.b.data(), r.b.data() + r.b.size());
  j["vertices"] = rows(r.vertices.transpose());
  j["volume"] = r.volume;
  j["center"] = {r.center.x(), r.center.y(), r.center.z()};
  j["us"] = r.build_time_us;
  j["cloud_points"] = cloud_points;
  j["non_finite_dropped"] = read.non_finite_dropped;
  std::cout << j.dump() << "\n";
}

struct RegionReport {
  long cloud_points = 0;
  std::string source;
  CloudReadInfo read;
  double tree_us = 0.0;
  double plane_shift = 0.0;
};

void PrintText(const Region& r, const RegionReport& rep) {
  std::cout << fmt::format("region: {} ({}), {} half-spaces, {} vertices\n", ToString(r.status),
                           ToString(r.method), r.A.rows(), r.vertices.cols());
  std::cout << fmt::format("  cloud: {} points from {}; {} in the local box\n", rep.cloud_points,
                           rep.source, r.cloud_points);
  if (rep.read.non_finite_dropped > 0) {
    std::cout << fmt::format("  dropped {} non-finite points\n", rep.read.non_finite_dropped);
  }
  std::cout << fmt::format(
      "  k-d tree {:.1f} us, region {:.1f} us (one cold call; per-tick figures: sc_bench)\n",
      rep.tree_us, r.build_time_us);
  std::cout << fmt::format("  volume {:.6g} m^3, center ({:.6f}, {:.6f}, {:.6f})\n", r.volume,
                           r.center.x(), r.center.y(), r.center.z());
  std::cout << fmt::format(
      "  plane shift {:.4f} m (resolution/sqrt2 + margin), min clearance {:.4f} m, "
      "{} obstacle planes, {} clamped\n",
      rep.plane_shift, r.min_clearance, r.obstacle_planes, r.clamped_planes);
  std::cout << "half-spaces (A x <= b):\n";
  for (Eigen::Index i = 0; i < r.A.rows(); ++i) {
    std::cout << fmt::format("  [{:+.6f} {:+.6f} {:+.6f}] x <= {:+.6f}\n", r.A(i, 0) + 0.0,
                             r.A(i, 1) + 0.0, r.A(i, 2) + 0.0, r.b[i]);
  }
  std::cout << "vertices:\n";
  for (Eigen::Index v = 0; v < r.vertices.cols(); ++v) {
    std::cout << fmt::format("  ({:+.6f}, {:+.6f}, {:+.6f})\n", r.vertices(0, v), r.vertices(1, v),
                             r.vertices(2, v));
  }
}

void Run(const RegionArgs& a) {
  if (a.cloud.empty() == a.obstacles.empty()) {
    throw UsageError("expected exactly one of --cloud FILE or --obstacles FILE");
  }
  const LinkSeed seed = SeedFromArgs(a);
  const RegionOptions options = OptionsFromArgs(a);
  RegionReport rep;
  PointCloud cloud = CloudFromArgs(a, &rep.read, &rep.source);
  const auto t0 = std::chrono::steady_clock::now();
  const KdTreeCloud tree(std::move(cloud));
  rep.tree_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  rep.cloud_points = static_cast<long>(tree.size());
  rep.plane_shift = options.PlaneShift();
  RegionBuilder builder(options);
  const Region r = builder.Build(tree, seed);
  if (!r.usable()) {
    throw std::runtime_error(fmt::format("no region ({}): {}", ToString(r.status), r.message));
  }
  if (!r.safe()) std::cerr << "spatialchain: warning: " << r.message << "\n";
  if (a.json) {
    PrintJson(r, rep.cloud_points, rep.read);
  } else {
    PrintText(r, rep);
  }
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<RegionArgs>();
  CLI::App* cmd = top.add_subcommand(
      "region",
      "Convex free region {x : A x <= b} around a skeleton segment (Liu et al. 2017 ellipsoid "
      "decomposition, planes shifted by resolution/sqrt2 + margin, clipped by the local box)");
  cmd->add_option("--cloud", args->cloud,
                  "Obstacle point cloud: .pcd (ascii/binary) or x y z text");
  cmd->add_option("--obstacles", args->obstacles,
                  "JSON list of boxes [{\"center\": [x,y,z], \"size\": [sx,sy,sz], \"yaw\": rad}] "
                  "sampled on their surfaces at --resolution (instead of --cloud)");
  cmd->add_option("--segment", args->segment, "Seed segment x1,y1,z1,x2,y2,z2 (world, m)")
      ->required();
  cmd->add_option("--box", args->box,
                  "Local box a,b,c: a beyond each end along the segment, +-b and +-c across")
      ->capture_default_str();
  cmd->add_option("--method", args->method, "ellipsoid | box")->capture_default_str();
  cmd->add_option("--margin", args->margin, "Extra clearance to the obstacle surfaces (m)")
      ->capture_default_str();
  cmd->add_option("--resolution", args->resolution,
                  "Surface sampling resolution of the cloud (m); 0 = the points are the obstacles")
      ->capture_default_str();
  cmd->add_option("--max-planes", args->max_planes, "Obstacle half-spaces before giving up")
      ->capture_default_str();
  cmd->add_option("--bounds", args->bounds, "Global box xmin,ymin,zmin,xmax,ymax,zmax (optional)");
  cmd->add_flag("--json", args->json,
                "Print {\"A\", \"b\", \"vertices\", \"volume\", \"center\", \"us\"} only");
  cmd->callback([args] { Run(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(region, "region", Setup);

}  // namespace spatialchain::cli
