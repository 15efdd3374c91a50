// Scenario generators (SPEC §5): the random forest of paper Table I and the multifaceted task of
// paper Table II. Deterministic per seed on every platform: std::mt19937_64 is fully specified by
// the standard and the uniform mapping below is ours (the standard distributions are not).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "spatialchain/sim/limits.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

class Uniform {
 public:
  explicit Uniform(unsigned seed) : rng_(seed) {}
  // [0, 1) with 53 random bits.
  double Next() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  double In(double lo, double hi) { return lo + (hi - lo) * Next(); }
  double Symmetric(double half_width) { return In(-half_width, half_width); }

 private:
  std::mt19937_64 rng_;
};

bool Finite(double v) { return std::isfinite(v); }

bool Fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Rejection sampling of a floor point outside the keep-out discs. The attempt cap only guards
// against keep-out discs covering the whole map (then no forest exists).
Eigen::Vector2d SampleFloorPoint(const ForestGenerator& g, const Eigen::Vector2d& start,
                                 const Eigen::Vector2d& goal, Uniform* u) {
  constexpr int kMaxAttempts = 100000;
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    const Eigen::Vector2d p(u->In(0.0, g.size.x()), u->In(0.0, g.size.y()));
    if ((p - start).norm() >= g.keep_out && (p - goal).norm() >= g.keep_out) return p;
  }
  throw std::invalid_argument("forest: keep_out " + Num(g.keep_out) +
                              " m leaves no room for cubes on a " + Num(g.size.x()) + " x " +
                              Num(g.size.y()) + " m map");
}

// --- Multifaceted layout (SPEC §5 sizes). ---
constexpr double kBarThickness = 0.1;  // x and z extent
constexpr double kBarLength = 3.0;     // along y
constexpr double kCaseWidth = 0.9;     // y
constexpr double kCaseDepth = 0.4;     // x
constexpr double kCaseHeight = 1.2;
constexpr double kWall = 0.02;  // side and back walls
// Board centre heights and thicknesses: the bottom board sits on the floor.
constexpr double kBoardZ[4] = {0.03, 0.43, 0.80, 1.19};
constexpr double kBoardThickness[4] = {0.06, 0.02, 0.02, 0.02};
// Tool tip depth behind the open face for the layer targets.
constexpr double kLayerDepth = 0.15;
// The under_bar stage puts the base this far beyond the bar's centre line (the base's rear edge
// then clears the bar by ~0.37 m).
constexpr double kUnderBarBaseOffset = 0.8;

// Tool frame with its z axis (the gripper's pointing direction) along world +x and its x axis
// up: the orientation of the folded posture and of the layer targets.
Eigen::Matrix3d GripperForward() {
  Eigen::Matrix3d r;
  r << 0, 0, 1,  //
      0, -1, 0,  //
      1, 0, 0;
  return r;
}

WorldBox MakeBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& label) {
  WorldBox b;
  b.center = 0.5 * (lo + hi);
  b.half_extents = 0.5 * (hi - lo);
  b.label = label;
  return b;
}

TaskTarget MakeTarget(const std::string& name, const Eigen::Vector3d& p) {
  TaskTarget t;
  t.name = name;
  t.tool_pose.linear() = GripperForward();
  t.tool_pose.translation() = p;
  t.position_tolerance = 0.05;
  t.orientation_tolerance = 0.1;
  return t;
}

}  // namespace

bool ForestGenerator::IsValid(std::string* why) const {
  if (!Finite(density) || density < 0.0) {
    return Fail(why, "density: expected a finite number >= 0, got " + Num(density));
  }
  if (!size.allFinite() || (size.array() <= 0.0).any() || (size.array() > kMaxWorldExtent).any()) {
    return Fail(why, "size: expected two finite numbers in (0, " + Num(kMaxWorldExtent) +
                         "] (kMaxWorldExtent), got [" + Num(size.x()) + ", " + Num(size.y()) + "]");
  }
  if (!Finite(cube) || cube <= 0.0) {
    return Fail(why, "cube: expected a finite number > 0, got " + Num(cube));
  }
  if (!Finite(height) || height < cube) {
    return Fail(why,
                "height: expected a finite number >= cube (" + Num(cube) + "), got " + Num(height));
  }
  // Floating cubes only: columns always stack from the floor.
  if (!columns && (!z_range.allFinite() || z_range.x() > z_range.y() || z_range.x() < 0.0 ||
                   z_range.y() > height)) {
    return Fail(why, "z_range: expected 0 <= lo <= hi <= height (" + Num(height) + "), got [" +
                         Num(z_range.x()) + ", " + Num(z_range.y()) + "]");
  }
  if (!Finite(keep_out) || keep_out < 0.0) {
    return Fail(why, "keep_out: expected a finite number >= 0, got " + Num(keep_out));
  }
  // Every cube is a box of the world: cap before anything is allocated.
  const double levels = columns ? std::max(1.0, std::floor(height / cube + 1e-9)) : 1.0;
  const double cubes = density * size.x() * size.y() * levels;
  if (cubes > static_cast<double>(kMaxWorldBoxes)) {
    return Fail(why, "density: " + Num(density) + " per m² over " + Num(size.x()) + " × " +
                         Num(size.y()) + " m" + (columns ? " (× " + Num(levels) + " levels)" : "") +
                         " makes " + Num(cubes) +
                         " cubes, more than kMaxWorldBoxes = " + std::to_string(kMaxWorldBoxes));
  }
  return true;
}

bool MultifacetedGenerator::IsValid(std::string* why) const {
  if (!Finite(jitter) || jitter < 0.0) {
    return Fail(why, "jitter: expected a finite number >= 0, got " + Num(jitter));
  }
  if (!Finite(bar_x)) return Fail(why, "bar_x: expected a finite number, got " + Num(bar_x));
  if (!Finite(bar_bottom) || bar_bottom <= 0.0) {
    return Fail(why, "bar_bottom: expected a finite number > 0, got " + Num(bar_bottom));
  }
  if (!folded_tool.allFinite()) return Fail(why, "folded_tool: expected finite coordinates");
  // The under_bar stage parks the robot (tool ~1.7 m beyond the bar) before the bookcase.
  const double min_gap = kUnderBarBaseOffset + folded_tool.x() + 0.1 + 2.0 * jitter;
  if (!Finite(bookcase_x) || bookcase_x < bar_x + min_gap) {
    return Fail(why, "bookcase_x: expected >= bar_x + " + Num(min_gap) + " = " +
                         Num(bar_x + min_gap) + ", got " + Num(bookcase_x));
  }
  return true;
}

std::vector<WorldBox> GenerateForest(const ForestGenerator& g, const Eigen::Vector2d& start,
                                     const Eigen::Vector2d& goal) {
  std::string why;
  if (!g.IsValid(&why)) throw std::invalid_argument("forest: " + why);
  const long count = std::lround(g.density * g.size.x() * g.size.y());
  Uniform u(g.seed);
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * g.cube);
  std::vector<WorldBox> boxes;
  for (long i = 0; i < count; ++i) {
    const Eigen::Vector2d xy = SampleFloorPoint(g, start, goal, &u);
    if (g.columns) {
      // A column: cubes stacked from the floor while they fit under `height`.
      for (double z = 0.5 * g.cube; z + 0.5 * g.cube <= g.height + 1e-9; z += g.cube) {
        WorldBox b;
        b.center = Eigen::Vector3d(xy.x(), xy.y(), z);
        b.half_extents = half;
        b.label = "cube";
        boxes.push_back(b);
      }
    } else {
      WorldBox b;
      b.center = Eigen::Vector3d(xy.x(), xy.y(), u.In(g.z_range.x(), g.z_range.y()));
      b.half_extents = half;
      b.label = "cube";
      boxes.push_back(b);
    }
  }
  return boxes;
}

std::vector<WorldBox> GenerateMultifaceted(const MultifacetedGenerator& g, Task* task) {
  if (task == nullptr)
    throw std::invalid_argument("GenerateMultifaceted: expected a task, got null");
  std::string why;
  if (!g.IsValid(&why)) throw std::invalid_argument("multifaceted: " + why);
  Uniform u(g.seed);
  const double bar_x = g.bar_x + u.Symmetric(g.jitter);
  const double bar_y = u.Symmetric(g.jitter);
  const double x0 = g.bookcase_x + u.Symmetric(g.jitter);  // open face
  const double yc = u.Symmetric(g.jitter);

  std::vector<WorldBox> boxes;
  const double bt = 0.5 * kBarThickness;
  boxes.push_back(MakeBox(
      Eigen::Vector3d(bar_x - bt, bar_y - 0.5 * kBarLength, g.bar_bottom),
      Eigen::Vector3d(bar_x + bt, bar_y + 0.5 * kBarLength, g.bar_bottom + kBarThickness), "bar"));
  // Boards between the side walls and in front of the back wall (no overlapping solids, so the
  // perceived surfaces are the true ones).
  const double inner = 0.5 * kCaseWidth - kWall;
  for (int i = 0; i < 4; ++i) {
    const double h = 0.5 * kBoardThickness[i];
    boxes.push_back(MakeBox(Eigen::Vector3d(x0, yc - inner, kBoardZ[i] - h),
                            Eigen::Vector3d(x0 + kCaseDepth - kWall, yc + inner, kBoardZ[i] + h),
                            "board"));
  }
  for (const double side : {-1.0, 1.0}) {
    const double y_in = yc + side * inner, y_out = yc + side * 0.5 * kCaseWidth;
    boxes.push_back(MakeBox(
        Eigen::Vector3d(x0, std::min(y_in, y_out), 0.0),
        Eigen::Vector3d(x0 + kCaseDepth - kWall, std::max(y_in, y_out), kCaseHeight), "side_wall"));
  }
  boxes.push_back(MakeBox(Eigen::Vector3d(x0 + kCaseDepth - kWall, yc - 0.5 * kCaseWidth, 0.0),
                          Eigen::Vector3d(x0 + kCaseDepth, yc + 0.5 * kCaseWidth, kCaseHeight),
                          "back_wall"));

  // Stages. under_bar: the folded posture with the base parked beyond the bar on the start
  // line; the layer targets: tool tip kLayerDepth inside the open face, mid-height of the layer.
  const double sy = task->start_base.y();
  const Eigen::Vector3d& folded = g.folded_tool;
  const Eigen::Vector3d under_bar(bar_x + kUnderBarBaseOffset + folded.x(), sy + folded.y(),
                                  folded.z());
  const double top_z =
      0.5 * ((kBoardZ[2] + 0.5 * kBoardThickness[2]) + (kBoardZ[3] - 0.5 * kBoardThickness[3]));
  const double mid_z =
      0.5 * ((kBoardZ[1] + 0.5 * kBoardThickness[1]) + (kBoardZ[2] - 0.5 * kBoardThickness[2]));
  task->kind = Task::Kind::kToolTargets;
  task->targets = {MakeTarget("under_bar", under_bar),
                   MakeTarget("top_layer", Eigen::Vector3d(x0 + kLayerDepth, yc, top_z)),
                   MakeTarget("middle_layer", Eigen::Vector3d(x0 + kLayerDepth, yc, mid_z))};

  // Rough reference: straight tool segments from the folded start through the stages. Unsafe
  // on purpose: the last segment cuts through the 0.80 m board, the one before sweeps the arm
  // past the board edges.
  const double c = std::cos(task->start_base.z()), s = std::sin(task->start_base.z());
  const Eigen::Vector3d start_tool(task->start_base.x() + c * folded.x() - s * folded.y(),
                                   sy + s * folded.x() + c * folded.y(), folded.z());
  task->reference = {start_tool};
  for (const TaskTarget& t : task->targets) task->reference.push_back(t.tool_pose.translation());
  return boxes;
}

std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> ForestStartGoalPairs() {
  return {{Eigen::Vector2d(0.5, 5.0), Eigen::Vector2d(19.5, 5.0)},
          {Eigen::Vector2d(0.5, 1.0), Eigen::Vector2d(19.5, 9.0)},
          {Eigen::Vector2d(0.5, 9.0), Eigen::Vector2d(19.5, 1.0)}};
}

bool CrossingGenerator::IsValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (people < 0 || people > 1000)
    return fail("people: expected 0..1000, got " + std::to_string(people));
  if (cubes < 0 || cubes > 10000)
    return fail("cubes: expected 0..10000, got " + std::to_string(cubes));
  if (!(length >= 3.0 && length <= 1000.0)) return fail("length: expected 3..1000 m");
  if (!(min_speed > 0.0 && max_speed >= min_speed && max_speed < 10.0))
    return fail("max_speed: expected 0 < min_speed <= max_speed < 10");
  if (!(nominal_speed > 0.0)) return fail("nominal_speed: expected > 0");
  if (!(timing_jitter >= 0.0)) return fail("timing_jitter: expected >= 0");
  if (!((person_size.array() > 0).all())) return fail("person_size: expected > 0");
  if (!(cube > 0.0) || !(arm_z.x() <= arm_z.y()) || !(lateral >= 0.0))
    return fail("cube: expected a positive edge, arm_z lo <= hi, lateral >= 0");
  return true;
}

std::vector<WorldBox> GenerateCrossing(const CrossingGenerator& g, const Eigen::Vector2d& start) {
  std::string why;
  if (!g.IsValid(&why)) throw std::invalid_argument("crossing: " + why);
  std::mt19937 rng(g.seed);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  std::vector<WorldBox> out;
  for (int i = 0; i < g.people; ++i) {
    const double x = uniform(2.0, g.length - 1.0);
    const double side = uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0;
    const double speed = uniform(g.min_speed, g.max_speed);
    // They would meet the base at time x / nominal_speed, give or take the jitter; a person
    // starts at least 1.5 m off the way.
    const double meet =
        std::max(0.0, x / g.nominal_speed + uniform(-g.timing_jitter, g.timing_jitter));
    const double offset = std::max(1.5, speed * meet);
    WorldBox b;
    b.half_extents = 0.5 * g.person_size;
    b.center = Eigen::Vector3d(start.x() + x, start.y() + side * offset, b.half_extents.z());
    b.velocity = Eigen::Vector3d(0.0, -side * speed, 0.0);
    b.label = "person_" + std::to_string(i + 1);
    out.push_back(b);
  }
  for (int i = 0; i < g.cubes; ++i) {
    WorldBox b;
    b.half_extents = Eigen::Vector3d::Constant(0.5 * g.cube);
    b.center = Eigen::Vector3d(start.x() + uniform(1.0 + g.cube, g.length - 1.0 - g.cube),
                               start.y() + uniform(-g.lateral, g.lateral),
                               uniform(g.arm_z.x(), g.arm_z.y()));
    b.label = "cube_" + std::to_string(i + 1);
    out.push_back(b);
  }
  return out;
}

}  // namespace spatialchain
