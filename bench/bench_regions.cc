// Free regions per control tick: all 9 links of a mobile manipulator in the paper's forest
// (0.2 m cubes, 0.7 cubes/m² over 20 × 10 m, floating, centres z ∈ [0.1, 2.9]), cloud sampled
// on the cube surfaces at 0.05 m and cropped to a 3 m perception sphere around the base.
//
// Target (issue 5): ≤ 0.5 ms for all links. Run with --benchmark_repetitions=N and read the
// medians. The robot stands at several free spots; every iteration cycles through them.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/link_seed.h"
#include "spatialchain/regions/obstacle_box.h"
#include "spatialchain/regions/point_cloud.h"
#include "spatialchain/regions/region_builder.h"

namespace spatialchain {
namespace {

constexpr double kResolution = 0.05;
constexpr double kPerceptionRadius = 3.0;

struct Spot {
  Eigen::Vector3d base;         // base centre at z = 0.13
  std::vector<LinkSeed> seeds;  // base + 8 arm/tool segments
  PointCloud cropped;           // cloud inside the perception sphere
  std::unique_ptr<KdTreeCloud> tree;
};

// Base segment 0.7 m along x at z ≈ 0.13; a folded arm 0.1–0.4 m above the base top.
std::vector<LinkSeed> RobotSeeds(const Eigen::Vector3d& c, double yaw) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto w = [&](double x, double y, double z) {
    return Eigen::Vector3d(c + R * Eigen::Vector3d(x, y, z - c.z()));
  };
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segs = {
      {w(-0.35, 0, 0.13), w(0.35, 0, 0.13)},         // base
      {w(0.26, 0, 0.27), w(0.26, 0, 0.43)},          // shoulder link
      {w(0.26, 0, 0.43), w(0.26, 0.0, 0.56)},        // half-arm 1
      {w(0.26, 0, 0.56), w(0.02, 0, 0.62)},          // upper arm (0.25 m, folded back)
      {w(0.02, 0, 0.62), w(-0.10, 0.02, 0.55)},      // half-arm 2
      {w(-0.10, 0.02, 0.55), w(-0.10, 0.12, 0.50)},  // forearm
      {w(-0.10, 0.12, 0.50), w(0.0, 0.12, 0.45)},    // spherical wrist 1
      {w(0.0, 0.12, 0.45), w(0.10, 0.12, 0.45)},     // spherical wrist 2
      {w(0.10, 0.12, 0.45), w(0.22, 0.12, 0.45)},    // tool / gripper (0.12 m)
  };
  std::vector<LinkSeed> seeds;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    LinkSeed s;
    s.p1 = segs[i].first;
    s.p2 = segs[i].second;
    s.box = i == 0 ? BaseRegionBox() : ArmRegionBox();
    seeds.push_back(s);
  }
  return seeds;
}

double SegmentBoxDistance(const LinkSeed& s, const ObstacleBox& b) {
  double best = 1e9;
  for (int k = 0; k <= 20; ++k) {
    const Eigen::Vector3d x = s.p1 + (k / 20.0) * (s.p2 - s.p1);
    const Eigen::Vector3d l = b.Rotation().transpose() * (x - b.center);
    best = std::min(best, (l.cwiseAbs() - b.half_extents).cwiseMax(0.0).norm());
  }
  return best;
}

struct Scene {
  std::vector<ObstacleBox> boxes;
  PointCloud cloud;
  std::vector<Spot> spots;

  explicit Scene(double density) {
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> ux(0.0, 20.0), uy(0.0, 10.0), uz(0.1, 2.9);
    const int n = static_cast<int>(density * 20.0 * 10.0);
    for (int i = 0; i < n; ++i) {
      ObstacleBox b;
      b.center = Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
      b.half_extents = Eigen::Vector3d::Constant(0.1);
      boxes.push_back(b);
    }
    cloud = SampleBoxSurfaces(boxes, kResolution);
    // Free spots well inside the map: every link ≥ 0.1 m from every cube.
    std::uniform_real_distribution<double> sx(4.0, 16.0), sy(3.0, 7.0), syaw(-3.14, 3.14);
    for (int attempt = 0; attempt < 2000 && spots.size() < 10; ++attempt) {
      Spot spot;
      spot.base = Eigen::Vector3d(sx(rng), sy(rng), 0.13);
      spot.seeds = RobotSeeds(spot.base, syaw(rng));
      bool free = true;
      for (const auto& s : spot.seeds) {
        for (const auto& b : boxes) free = free && SegmentBoxDistance(s, b) > 0.1;
      }
      if (!free) continue;
      spot.cropped = CropToSphere(cloud, spot.base, kPerceptionRadius);
      spot.tree = std::make_unique<KdTreeCloud>(spot.cropped);
      spots.push_back(std::move(spot));
    }
  }
};

// The paper's forest (0.7 cubes/m²) and a denser stress variant (2 cubes/m²).
const Scene& GetScene(int variant = 0) {
  static const Scene paper(0.7);
  if (variant == 0) return paper;
  static const Scene dense(2.0);
  return dense;
}

// Regions for all 9 links from a prebuilt tree (the per-tick region cost).
void BM_RegionsAllLinks(benchmark::State& state) {
  const Scene& scene = GetScene(static_cast<int>(state.range(2)));
  RegionOptions options;
  options.method = static_cast<RegionMethod>(state.range(0));
  options.threads = static_cast<int>(state.range(1));
  RegionBuilder builder(options);
  std::vector<Region> regions;
  std::size_t i = 0;
  double planes = 0, points = 0, usable = 0, links = 0, facets = 0, volume = 0;
  for (auto _ : state) {
    const Spot& spot = scene.spots[i++ % scene.spots.size()];
    builder.BuildAll(*spot.tree, spot.seeds, &regions);
    benchmark::DoNotOptimize(regions.data());
    for (const Region& r : regions) {
      planes += r.obstacle_planes;
      points += r.cloud_points;
      facets += static_cast<double>(r.A.rows());
      usable += r.usable();
      volume += r.volume;
      links += 1;
    }
  }
  state.counters["spots"] = static_cast<double>(scene.spots.size());
  state.counters["pts/link"] = points / links;
  state.counters["planes/link"] = planes / links;
  state.counters["facets/link"] = facets / links;
  state.counters["usable"] = usable / links;
  state.counters["m3/link"] = volume / links;
  state.SetLabel(std::string(ToString(options.method)) + ", threads " +
                 std::to_string(options.threads) +
                 (state.range(2) == 0 ? ", 0.7 cubes/m2" : ", 2 cubes/m2 (stress)"));
}
// Args: method, threads, scene (0 = paper forest, 1 = dense stress forest).
BENCHMARK(BM_RegionsAllLinks)
    ->Args({static_cast<int>(RegionMethod::kEllipsoid), 1, 0})
    ->Args({static_cast<int>(RegionMethod::kBox), 1, 0})
    ->Args({static_cast<int>(RegionMethod::kEllipsoid), 2, 0})
    ->Args({static_cast<int>(RegionMethod::kEllipsoid), 1, 1})
    ->Args({static_cast<int>(RegionMethod::kBox), 1, 1})
    ->MeasureProcessCPUTime()  // CPU of all threads (threads = 2 case)
    ->Unit(benchmark::kMicrosecond);

// Perception per tick: crop the sampled forest to the sphere and rebuild the k-d tree.
void BM_PerceptionCropAndTree(benchmark::State& state) {
  const Scene& scene = GetScene();
  KdTreeCloud tree;
  PointCloud cropped;
  std::size_t i = 0;
  double points = 0;
  for (auto _ : state) {
    const Spot& spot = scene.spots[i++ % scene.spots.size()];
    CropToSphere(scene.cloud, spot.base, kPerceptionRadius, &cropped);
    tree.Rebuild(cropped);
    benchmark::DoNotOptimize(tree.size());
    points += tree.size();
  }
  state.counters["forest_pts"] = static_cast<double>(scene.cloud.cols());
  state.counters["sphere_pts"] = points / static_cast<double>(i);
}
BENCHMARK(BM_PerceptionCropAndTree)->Unit(benchmark::kMicrosecond);

// The whole tick: crop, tree, regions for all links (ellipsoid, one thread).
void BM_TickCropTreeRegions(benchmark::State& state) {
  const Scene& scene = GetScene();
  RegionBuilder builder(RegionOptions{});
  KdTreeCloud tree;
  PointCloud cropped;
  std::vector<Region> regions;
  std::size_t i = 0;
  for (auto _ : state) {
    const Spot& spot = scene.spots[i++ % scene.spots.size()];
    CropToSphere(scene.cloud, spot.base, kPerceptionRadius, &cropped);
    tree.Rebuild(cropped);
    builder.BuildAll(tree, spot.seeds, &regions);
    benchmark::DoNotOptimize(regions.data());
  }
}
BENCHMARK(BM_TickCropTreeRegions)->Unit(benchmark::kMicrosecond);

// One link: the base (largest box) and a mid-arm link.
void BM_RegionOneLink(benchmark::State& state) {
  const Scene& scene = GetScene();
  RegionBuilder builder(RegionOptions{});
  const std::size_t link = static_cast<std::size_t>(state.range(0));
  std::size_t i = 0;
  for (auto _ : state) {
    const Spot& spot = scene.spots[i++ % scene.spots.size()];
    Region r = builder.Build(*spot.tree, spot.seeds[link]);
    const double volume_copy =
        r.volume;  // a const copy: libbenchmark 1.7.1 + GCC 12 can clobber a non-const double
    benchmark::DoNotOptimize(volume_copy);
  }
  state.SetLabel(link == 0 ? "base" : "arm link " + std::to_string(link));
}
BENCHMARK(BM_RegionOneLink)->Arg(0)->Arg(4)->Unit(benchmark::kMicrosecond);

// One region on a dense cloud (issue 16): a 0.4 m segment, box (0.4, 0.3, 0.3), 11 760 points
// uniform in a 2.4 x 1.2 x 1.2 m block around it except within 0.1 m of the segment (so every
// point is beyond the shift); about 1 500–1 700 of them fall in the grown local box. Warm:
// one builder, the tree built once. Target ≤ 100 µs per region.
struct DenseCase {
  LinkSeed seed;
  PointCloud cloud;
  std::unique_ptr<KdTreeCloud> tree;

  DenseCase() {
    seed.p1 = Eigen::Vector3d(-0.2, 0.0, 1.0);
    seed.p2 = Eigen::Vector3d(0.2, 0.0, 1.0);
    seed.box = ArmRegionBox();
    std::mt19937 rng(16);
    std::uniform_real_distribution<double> ux(-1.2, 1.2), uyz(-0.6, 0.6);
    std::vector<Eigen::Vector3d> points;
    while (points.size() < 11760) {
      const Eigen::Vector3d l(ux(rng), uyz(rng), uyz(rng));
      const Eigen::Vector3d on(std::clamp(l.x(), -0.2, 0.2), 0.0, 0.0);
      if ((l - on).norm() > 0.1) points.push_back(l + Eigen::Vector3d(0.0, 0.0, 1.0));
    }
    cloud.resize(3, static_cast<Eigen::Index>(points.size()));
    for (std::size_t i = 0; i < points.size(); ++i)
      cloud.col(static_cast<Eigen::Index>(i)) = points[i];
    tree = std::make_unique<KdTreeCloud>(cloud);
  }
};

void BM_RegionDenseCloud(benchmark::State& state) {
  static const DenseCase dense;
  RegionOptions options;
  options.method = static_cast<RegionMethod>(state.range(0));
  options.resolution = state.range(1) == 0 ? 0.0 : 0.05;
  RegionBuilder builder(options);
  Region r = builder.Build(*dense.tree, dense.seed);
  for (auto _ : state) {
    r = builder.Build(*dense.tree, dense.seed);
    const double volume_copy =
        r.volume;  // a const copy: libbenchmark 1.7.1 + GCC 12 can clobber a non-const double
    benchmark::DoNotOptimize(volume_copy);
  }
  state.counters["cloud_pts"] = static_cast<double>(dense.cloud.cols());
  state.counters["box_pts"] = r.cloud_points;
  state.counters["planes"] = r.obstacle_planes;
  state.counters["facets"] = static_cast<double>(r.A.rows());
  state.counters["m3"] = r.volume;
  state.counters["build_us"] = r.build_time_us;
  state.SetLabel(std::string(ToString(options.method)) + ", resolution " +
                 (state.range(1) == 0 ? "0" : "0.05") + ", " + ToString(r.status));
}
// Args: method, resolution (0 = points are the obstacles, 1 = 0.05 m).
BENCHMARK(BM_RegionDenseCloud)
    ->Args({static_cast<int>(RegionMethod::kEllipsoid), 1})
    ->Args({static_cast<int>(RegionMethod::kEllipsoid), 0})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace spatialchain
