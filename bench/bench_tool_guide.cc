// The tool guide on the multifaceted task (issue 16): PlanToolGuide on the bookcase and bar of
// data/scenarios/multifaceted.yaml (seed 1), the cloud as the ideal sensor sees it from a base
// 0.86 m behind the tool (3 m radius, 0.05 m samples), the tool at 24 points along the task's
// rough reference, the guide goal guide_distance (2.5 m) further along it as the reference
// tracker places it, the carrot 0.4 m along the plan. One benchmark iteration plans all 24
// cases; the counter is the time per call.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "spatialchain/control/tool_guide.h"
#include "spatialchain/regions/obstacle_box.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

struct GuideCase {
  PointCloud cloud;
  Eigen::Vector3d tool, goal;
};

Scenario Multifaceted() {
  return LoadScenario(std::string(SC_SOURCE_DIR) + "/data/scenarios/multifaceted.yaml", 1u);
}

// The point `s` metres along the polyline (clamped to its ends).
Eigen::Vector3d PointAt(const std::vector<Eigen::Vector3d>& line, double s) {
  for (std::size_t i = 1; i < line.size(); ++i) {
    const double l = (line[i] - line[i - 1]).norm();
    if (s <= l && l > 0.0) return line[i - 1] + (line[i] - line[i - 1]) * (s / l);
    s -= l;
  }
  return line.back();
}

std::vector<GuideCase> MultifacetedCases() {
  const Scenario sc = Multifaceted();
  PointCloud all(3, 0);
  for (const WorldBox& b : sc.obstacles) {
    ObstacleBox ob;
    ob.center = b.center;
    ob.half_extents = b.half_extents;
    ob.yaw = b.yaw;
    PointCloud pc(3, 0);
    SampleBoxSurface(ob, sc.perception.resolution, &pc);
    all.conservativeResize(3, all.cols() + pc.cols());
    all.rightCols(pc.cols()) = pc;
  }
  const std::vector<Eigen::Vector3d>& ref = sc.task.reference;
  double length = 0.0;
  for (std::size_t i = 1; i < ref.size(); ++i) length += (ref[i] - ref[i - 1]).norm();
  std::vector<GuideCase> cases;
  const int n = 24;
  for (int k = 0; k < n; ++k) {
    GuideCase c;
    const double s = length * (k + 0.5) / n;
    c.tool = PointAt(ref, s);
    c.goal = PointAt(ref, s + sc.controller.guide_distance);
    const Eigen::Vector3d sensor(c.tool.x() - 0.86, c.tool.y(), 0.3);
    c.cloud.resize(3, all.cols());
    int m = 0;
    for (int i = 0; i < all.cols(); ++i) {
      if ((all.col(i) - sensor).norm() <= sc.perception.radius) c.cloud.col(m++) = all.col(i);
    }
    c.cloud.conservativeResize(3, m);
    cases.push_back(std::move(c));
  }
  return cases;
}

void BM_ToolGuideMultifaceted(benchmark::State& state) {
  const std::vector<GuideCase> cases = MultifacetedCases();
  const ToolGuideOptions o;
  ToolGuideWorkspace ws;
  double cells = 0.0, points = 0.0;
  for (const GuideCase& c : cases) {
    cells += PlanToolGuide(c.cloud, c.tool, c.goal, 0.4, o, &ws).cells;
    points += c.cloud.cols();
  }
  for (auto _ : state) {
    for (const GuideCase& c : cases) {
      const ToolGuideResult r = PlanToolGuide(c.cloud, c.tool, c.goal, 0.4, o, &ws);
      benchmark::DoNotOptimize(r.carrot);
    }
  }
  const double calls = static_cast<double>(state.iterations()) * cases.size();
  state.counters["us_per_call"] =
      benchmark::Counter(calls * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["cells"] = cells / cases.size();
  state.counters["points"] = points / cases.size();
}
BENCHMARK(BM_ToolGuideMultifaceted)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace spatialchain
