// Scenario files (SPEC §5). Schema — every key is optional unless marked (required); unknown
// keys at any level and bad values are errors naming the file, the field and the line.
// Lengths in m, angles in rad, times in s, velocities in m/s.
//
//   name: STRING                        # default: the file name without extension
//   robot:
//     urdf: PATH                        # default data/robots/gen3_mobile.urdf; relative paths
//                                       # resolve against the scenario's folder, then data/
//     sidecar: PATH | none              # default: <urdf>.sidecar.yaml beside the URDF
//     tip: LINK                         # default: the sidecar's tip / the deepest chain
//   world:
//     obstacles:                        # explicit boxes
//       - center: [x, y, z]             # (required)
//         half_extents: [a, b, c]       # (required) exactly one of half_extents | size
//         size: [sx, sy, sz]            #   (full edge lengths)
//         yaw: RAD                      # about world z, default 0
//         velocity: [vx, vy, vz]        # constant, default 0 (dynamic obstacles)
//         label: STRING                 # default "box"
//     forest:                           # random cubes (paper Table I)
//       density: N                      # cubes (columns mode: columns) per m² of floor, >= 0
//       size: [x, y]                    # map x ∈ [0, x], y ∈ [0, y]
//       height: H                       # columns stack up to H
//       cube: EDGE
//       z_range: [lo, hi]               # cube centres, floating mode
//       mode: floating | columns
//       keep_out: D                     # no cube centre within D (xy) of start or goal
//       seed: UINT
//     crossing:                         # people crossing the base's way (+x from the start)
//       people: K                       # 0..1000 boxes of person_size [x, y, z]
//       length, min_speed, max_speed, nominal_speed, timing_jitter: X   # m, m/s, s
//       cubes: N                        # static floating cubes (edge `cube`) at z in arm_z
//       cube: EDGE, arm_z: [lo, hi], lateral: D, seed: UINT
//     multifaceted:                     # floating bar + three-layer bookcase (paper Table II);
//       jitter: J                       # generates task.targets and task.reference
//       seed: UINT
//       bar_x: X                        # bar centre line
//       bar_bottom: Z                   # bar underside
//       bookcase_x: X                   # bookcase open face (bookcase centred on y = 0)
//   task:
//     kind: base_goal | tool_targets    # default: tool_targets with targets or multifaceted
//     start: {base: [x, y, yaw], joints: [q1, ..., qn]}  # joints default: the robot's home
//                                       # (sidecar `home`, else the neutral posture)
//     goal: [x, y]                      # (required for base_goal)
//     goal_tolerance: D                 # > 0
//     reference: [[x, y, z], ...]       # rough path, >= 2 points ([x, y] means z = 0); default:
//                                       # base_goal: start → goal at z = 0; tool_targets: start
//                                       # tool position → each target position
//     targets:                          # tool_targets, in order (not with multifaceted)
//       - name: STRING                  # default target_<i>
//         position: [x, y, z]           # (required)
//         rpy: [r, p, y]                # URDF convention R = Rz(y) Ry(p) Rx(r), or
//         quaternion: [qx, qy, qz, qw]  # unit; default identity
//         position_tolerance: D         # > 0
//         orientation_tolerance: RAD    # > 0
//     lookahead: D                      # carrot distance along the reference, > 0
//     time_limit: T                     # > 0
//   perception:
//     radius: R, resolution: D          # both > 0 (what the controller assumes)
//     max_obstacle_speed: V             # bound on obstacle speed [m/s], >= 0
//     memory: T                         # regions also use points seen within T s, >= 0 (0: off)
//     sensor: ideal | lidar | depth_camera | {kind, link, origin: {xyz, rpy}, range,
//              horizontal_fov, horizontal_resolution, vertical_fov, vertical_resolution,
//              width, height, camera_fov, range_noise, dropout, seed}   # README "Sensors"
//   controller:
//     dt: T                             # > 0
//     backend: alddp | ipopt | ipopt-ss | ceres | nlopt
//     collision_form: alpha | faces | vertices
//     alpha_method: closed | sos-csdp | sos-dsdp
//     alpha_margin: M                   # >= 0
//     collision_smoothing: D            # faces form, closed alpha only: support over-estimate [m]
//     region_method: ellipsoid | box
//     region_band_policy: keep_shift | hold_at_link   # links closer to a point than the shift
//     region_margin: M                  # >= 0
//     keep_link_inside: BOOL            # regions keep the whole link shape inside (default true)
//     guide_distance: D                 # local guide goal ahead on the reference [m], >= 0 (0:
//     off) guide_resolution: D               # local guide grid cell [m], > 0 guide_margin,
//     guide_arm_half_width: D   # >= 0 [m] guide_memory: T                   # the guide remembers
//     perceived obstacles [s], >= 0 tool_guide: B                     # 3-D guide of the tool
//     carrot (tool tasks), default true tool_guide_resolution: D          # its grid cell [m], > 0
//     tool_guide_inflation, tool_guide_margin: D   # clearance kept, grid box margin, >= 0 [m]
//     max_iterations: N                 # >= 1
//     cut_short_resume: B               # warm start from a solve cut short (default true)
//     floor_margin: M                   # arm links stay M above z = 0 (negative: no floor plane)
//     base_clearance: M                 # arm links clear of the base at home stay M off its box (negative: none)
//     recovery_fraction: F              # share of lost clearance won back per tick, [0, 1]
//     stuck_time, stuck_progress, recovery_time, backoff_distance, pocket_radius: X
//                                       # stuck detection and recovery (settings.h)
//     enforce_period: B, period_reserve: T   # solves limited to the rest of the period
//     id: spatial-chain | ...           # controller registry id
//     base_weight, tool_position_weight, tool_orientation_weight, control_weight,
//     posture_weight: W                 # >= 0
//   simulation:
//     substeps: N                       # min. ground-truth samples per period of every pair
//                                       # that could touch (the check is continuous), >= 5
//     command_noise: SIGMA              # >= 0
//     delay_steps: N                    # >= 0
//     seed: UINT
//
// Defaults are the struct defaults of scenario.h. A seed override replaces forest.seed,
// multifaceted.seed and simulation.seed.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "spatialchain/control/controller.h"
#include "spatialchain/formulation/input_file.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/limits.h"
#include "spatialchain/sim/paths.h"
#include "spatialchain/sim/scenario.h"
#include "spatialchain/sim/sensor.h"

namespace spatialchain {
namespace {

namespace fs = std::filesystem;

std::string Join(std::initializer_list<const char*> items) {
  std::string s;
  for (const char* i : items) {
    if (!s.empty()) s += ", ";
    s += i;
  }
  return s;
}

std::string Describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "an undefined value";
  }
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string Child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Item(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// Typed access to the YAML tree with errors "<file>: <path>: <what> (line N)".
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const YAML::Node& n, const std::string& path,
                         const std::string& message) const {
    std::string text = file_ + ": ";
    if (!path.empty()) text += path + ": ";
    text += message;
    const YAML::Mark mark = n.IsDefined() ? n.Mark() : YAML::Mark::null_mark();
    if (mark.line >= 0) text += " (line " + std::to_string(mark.line + 1) + ")";
    throw std::invalid_argument(text);
  }

  // A mapping whose keys are all in `allowed` (and appear once).
  void Keys(const YAML::Node& n, const std::string& path,
            std::initializer_list<const char*> allowed) const {
    if (!n.IsMap()) Fail(n, path, "expected a mapping, got " + Describe(n));
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
      const std::string where = Child(path, key);
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (!known) {
        Fail(kv.first, where, "unknown key '" + key + "' (allowed: " + Join(allowed) + ")");
      }
      if (!seen.insert(key).second) Fail(kv.first, where, "duplicate key '" + key + "'");
    }
  }

  double Double(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) Fail(n, path, "expected a number, got " + Describe(n));
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(n, path, "expected a number, got " + Describe(n));
    }
    if (!std::isfinite(v)) Fail(n, path, "expected a finite number, got " + Describe(n));
    return v;
  }
  double Positive(const YAML::Node& n, const std::string& path) const {
    const double v = Double(n, path);
    if (v <= 0.0) Fail(n, path, "expected a number > 0, got " + Num(v));
    return v;
  }
  double NonNegative(const YAML::Node& n, const std::string& path) const {
    const double v = Double(n, path);
    if (v < 0.0) Fail(n, path, "expected a number >= 0, got " + Num(v));
    return v;
  }

  long long Integer(const YAML::Node& n, const std::string& path, long long lo,
                    long long hi) const {
    if (!n.IsScalar()) Fail(n, path, "expected an integer, got " + Describe(n));
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      Fail(n, path, "expected an integer, got " + Describe(n));
    }
    if (v < lo || v > hi) {
      Fail(n, path,
           "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
               std::to_string(v));
    }
    return v;
  }
  unsigned Seed(const YAML::Node& n, const std::string& path) const {
    return static_cast<unsigned>(Integer(n, path, 0, UINT32_MAX));
  }

  std::string String(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar() || n.Scalar().empty()) {
      Fail(n, path, "expected a non-empty string, got " + Describe(n));
    }
    return n.Scalar();
  }
  bool Bool(const YAML::Node& n, const std::string& path) const {
    const std::string v = String(n, path);
    if (v == "true") return true;
    if (v == "false") return false;
    Fail(n, path, "expected true or false, got '" + v + "'");
  }

  std::string OneOf(const YAML::Node& n, const std::string& path,
                    std::initializer_list<const char*> names) const {
    const std::string v = String(n, path);
    for (const char* name : names) {
      if (v == name) return v;
    }
    Fail(n, path, "expected one of " + Join(names) + ", got '" + v + "'");
  }
  std::string OneOf(const YAML::Node& n, const std::string& path,
                    const std::vector<std::string>& names) const {
    const std::string v = String(n, path);
    std::string known;
    for (const std::string& name : names) {
      if (v == name) return v;
      known += (known.empty() ? "" : ", ") + name;
    }
    Fail(n, path, "expected one of " + known + ", got '" + v + "'");
  }

  // A list of finite numbers; `size` < 0: any length.
  Eigen::VectorXd Vector(const YAML::Node& n, const std::string& path, int size) const {
    if (!n.IsSequence()) {
      Fail(n, path,
           "expected a list of " + (size >= 0 ? std::to_string(size) + " " : std::string()) +
               "numbers, got " + Describe(n));
    }
    if (size >= 0 && static_cast<int>(n.size()) != size) {
      Fail(n, path,
           "expected " + std::to_string(size) + " numbers, got " + std::to_string(n.size()));
    }
    Eigen::VectorXd v(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
      v[static_cast<Eigen::Index>(i)] = Double(n[i], Item(path, i));
    }
    return v;
  }
  Eigen::Vector3d Vector3(const YAML::Node& n, const std::string& path) const {
    return Vector(n, path, 3);
  }
  Eigen::Vector2d Vector2(const YAML::Node& n, const std::string& path) const {
    return Vector(n, path, 2);
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// Relative paths: the scenario's folder first, then the project's data/ folder.
std::string ResolvePath(const Reader& r, const YAML::Node& n, const std::string& field,
                        const std::string& value) {
  const fs::path p(value);
  std::vector<std::string> candidates;
  if (p.is_absolute()) {
    candidates.push_back(value);
  } else {
    const fs::path folder = fs::path(r.file()).parent_path();
    candidates.push_back((folder / p).string());
    candidates.push_back(DataPath(value));
  }
  for (const std::string& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return c;
  }
  std::string tried;
  for (const std::string& c : candidates) tried += (tried.empty() ? "" : ", ") + c;
  r.Fail(n, field, "file not found: '" + value + "' (tried " + tried + ")");
}

Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void ParseRobot(const Reader& r, const YAML::Node& n, Scenario* sc) {
  sc->robot_urdf = DefaultRobotPath();
  if (!n) return;
  r.Keys(n, "robot", {"urdf", "sidecar", "tip"});
  if (n["urdf"]) {
    sc->robot_urdf = ResolvePath(r, n["urdf"], "robot.urdf", r.String(n["urdf"], "robot.urdf"));
  }
  if (n["sidecar"]) {
    const std::string s = r.String(n["sidecar"], "robot.sidecar");
    sc->robot_sidecar = s == "none" ? s : ResolvePath(r, n["sidecar"], "robot.sidecar", s);
  }
  if (n["tip"]) sc->robot_tip = r.String(n["tip"], "robot.tip");
}

WorldBox ParseObstacle(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.Keys(n, path, {"center", "half_extents", "size", "yaw", "velocity", "label"});
  WorldBox b;
  if (!n["center"]) r.Fail(n, Child(path, "center"), "required");
  b.center = r.Vector3(n["center"], Child(path, "center"));
  if (n["half_extents"] && n["size"]) {
    r.Fail(n["size"], Child(path, "size"), "give either half_extents or size, not both");
  }
  if (n["half_extents"]) {
    b.half_extents = r.Vector3(n["half_extents"], Child(path, "half_extents"));
  } else if (n["size"]) {
    b.half_extents = 0.5 * r.Vector3(n["size"], Child(path, "size"));
  } else {
    r.Fail(n, Child(path, "half_extents"), "required (or size)");
  }
  const char* extent_key = n["half_extents"] ? "half_extents" : "size";
  if ((b.half_extents.array() <= 0.0).any()) {
    r.Fail(n[extent_key], Child(path, extent_key), "expected every extent > 0");
  }
  if ((b.half_extents.array() > kMaxWorldExtent).any()) {
    r.Fail(n[extent_key], Child(path, extent_key),
           "expected every half extent <= " + Num(kMaxWorldExtent) + " (kMaxWorldExtent)");
  }
  if ((b.center.array().abs() > kMaxWorldExtent).any()) {
    r.Fail(n["center"], Child(path, "center"),
           "expected |coordinates| <= " + Num(kMaxWorldExtent) + " (kMaxWorldExtent)");
  }
  if (n["yaw"]) b.yaw = r.Double(n["yaw"], Child(path, "yaw"));
  if (n["velocity"]) b.velocity = r.Vector3(n["velocity"], Child(path, "velocity"));
  b.label = n["label"] ? r.String(n["label"], Child(path, "label")) : "box";
  return b;
}

// A generator's IsValid says "<field>: <message>"; the error points at that field when it was
// given, else at the generator's node.
template <class Generator>
void CheckGenerator(const Reader& r, const YAML::Node& n, const std::string& path,
                    const Generator& g) {
  std::string why;
  if (g.IsValid(&why)) return;
  const std::string field = why.substr(0, why.find(':'));
  r.Fail(n[field] ? n[field] : n, path + "." + field, why.substr(why.find(':') + 2));
}

ForestGenerator ParseForest(const Reader& r, const YAML::Node& n) {
  const std::string p = "world.forest";
  r.Keys(n, p, {"density", "size", "height", "cube", "z_range", "mode", "keep_out", "seed"});
  ForestGenerator g;
  if (n["density"]) g.density = r.NonNegative(n["density"], p + ".density");
  if (n["size"]) {
    g.size = r.Vector2(n["size"], p + ".size");
    if ((g.size.array() <= 0.0).any()) r.Fail(n["size"], p + ".size", "expected both > 0");
  }
  if (n["height"]) g.height = r.Positive(n["height"], p + ".height");
  if (n["cube"]) g.cube = r.Positive(n["cube"], p + ".cube");
  if (n["z_range"]) g.z_range = r.Vector2(n["z_range"], p + ".z_range");
  if (n["mode"]) g.columns = r.OneOf(n["mode"], p + ".mode", {"floating", "columns"}) == "columns";
  if (n["keep_out"]) g.keep_out = r.NonNegative(n["keep_out"], p + ".keep_out");
  if (n["seed"]) g.seed = r.Seed(n["seed"], p + ".seed");
  CheckGenerator(r, n, p, g);
  return g;
}

MultifacetedGenerator ParseMultifaceted(const Reader& r, const YAML::Node& n) {
  const std::string p = "world.multifaceted";
  r.Keys(n, p, {"jitter", "seed", "bar_x", "bar_bottom", "bookcase_x"});
  MultifacetedGenerator g;
  if (n["jitter"]) g.jitter = r.NonNegative(n["jitter"], p + ".jitter");
  if (n["seed"]) g.seed = r.Seed(n["seed"], p + ".seed");
  if (n["bar_x"]) g.bar_x = r.Double(n["bar_x"], p + ".bar_x");
  if (n["bar_bottom"]) g.bar_bottom = r.Positive(n["bar_bottom"], p + ".bar_bottom");
  if (n["bookcase_x"]) g.bookcase_x = r.Double(n["bookcase_x"], p + ".bookcase_x");
  CheckGenerator(r, n, p, g);
  return g;
}

CrossingGenerator ParseCrossing(const Reader& r, const YAML::Node& n) {
  const std::string p = "world.crossing";
  r.Keys(n, p,
         {"people", "length", "person_size", "min_speed", "max_speed", "nominal_speed",
          "timing_jitter", "cubes", "cube", "arm_z", "lateral", "seed"});
  CrossingGenerator g;
  if (n["people"]) g.people = static_cast<int>(r.Integer(n["people"], p + ".people", 0, 1000));
  if (n["cubes"]) g.cubes = static_cast<int>(r.Integer(n["cubes"], p + ".cubes", 0, 10000));
  const std::pair<const char*, double*> positive[] = {{"length", &g.length},
                                                      {"min_speed", &g.min_speed},
                                                      {"max_speed", &g.max_speed},
                                                      {"nominal_speed", &g.nominal_speed},
                                                      {"cube", &g.cube}};
  for (const auto& [key, value] : positive) {
    if (n[key]) *value = r.Positive(n[key], Child(p, key));
  }
  if (n["timing_jitter"]) g.timing_jitter = r.NonNegative(n["timing_jitter"], p + ".timing_jitter");
  if (n["lateral"]) g.lateral = r.NonNegative(n["lateral"], p + ".lateral");
  if (n["person_size"]) g.person_size = r.Vector3(n["person_size"], p + ".person_size");
  if (n["arm_z"]) g.arm_z = r.Vector2(n["arm_z"], p + ".arm_z");
  if (n["seed"]) g.seed = r.Seed(n["seed"], p + ".seed");
  CheckGenerator(r, n, p, g);
  return g;
}

void ParseWorld(const Reader& r, const YAML::Node& n, Scenario* sc) {
  if (!n) return;
  r.Keys(n, "world", {"obstacles", "forest", "multifaceted", "crossing"});
  if (n["crossing"]) sc->crossing = ParseCrossing(r, n["crossing"]);
  if (const YAML::Node obs = n["obstacles"]) {
    if (!obs.IsSequence()) {
      r.Fail(obs, "world.obstacles", "expected a list of boxes, got " + Describe(obs));
    }
    if (obs.size() > static_cast<std::size_t>(kMaxWorldBoxes)) {
      r.Fail(obs, "world.obstacles",
             "expected at most " + std::to_string(kMaxWorldBoxes) +
                 " boxes (kMaxWorldBoxes), got " + std::to_string(obs.size()));
    }
    for (std::size_t i = 0; i < obs.size(); ++i) {
      sc->obstacles.push_back(ParseObstacle(r, obs[i], Item("world.obstacles", i)));
    }
  }
  if (n["forest"] && n["multifaceted"]) {
    r.Fail(n["multifaceted"], "world.multifaceted", "cannot be combined with world.forest");
  }
  if (n["forest"]) sc->forest = ParseForest(r, n["forest"]);
  if (n["multifaceted"]) sc->multifaceted = ParseMultifaceted(r, n["multifaceted"]);
}

TaskTarget ParseTarget(const Reader& r, const YAML::Node& n, const std::string& path,
                       std::size_t index) {
  r.Keys(n, path,
         {"name", "position", "rpy", "quaternion", "position_tolerance", "orientation_tolerance"});
  TaskTarget t;
  t.name = n["name"] ? r.String(n["name"], Child(path, "name")) : "target_" + std::to_string(index);
  if (!n["position"]) r.Fail(n, Child(path, "position"), "required");
  t.tool_pose.translation() = r.Vector3(n["position"], Child(path, "position"));
  if (n["rpy"] && n["quaternion"]) {
    r.Fail(n["quaternion"], Child(path, "quaternion"), "give either rpy or quaternion, not both");
  }
  if (n["rpy"]) t.tool_pose.linear() = RotationFromRpy(r.Vector3(n["rpy"], Child(path, "rpy")));
  if (n["quaternion"]) {
    const Eigen::Vector4d q = r.Vector(n["quaternion"], Child(path, "quaternion"), 4);
    // Accept rounding in hand-written files, not a wrong vector.
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      r.Fail(n["quaternion"], Child(path, "quaternion"),
             "expected a unit quaternion [qx, qy, qz, qw], got norm " + Num(q.norm()));
    }
    t.tool_pose.linear() =
        Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  }
  if (n["position_tolerance"]) {
    t.position_tolerance = r.Positive(n["position_tolerance"], Child(path, "position_tolerance"));
  }
  if (n["orientation_tolerance"]) {
    t.orientation_tolerance =
        r.Positive(n["orientation_tolerance"], Child(path, "orientation_tolerance"));
  }
  return t;
}

// The robot's sidecar posture `name`; throws naming the robot's postures.
Eigen::VectorXd NamedPosture(const RobotModel& robot, const std::string& name) {
  const auto it = robot.postures.find(name);
  if (it != robot.postures.end()) return it->second;
  std::string known;
  for (const auto& [n, q] : robot.postures) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("expected a posture of " + robot.name + "'s sidecar (" +
                              (known.empty() ? std::string("it has none") : known) + "), got '" +
                              name + "'");
}

// Tool position with the base at `base` (x, y, yaw) and the arm at `joints` (empty: home).
Eigen::Vector3d StartTool(const RobotModel& robot, const Eigen::Vector3d& base,
                          const Eigen::VectorXd& joints) {
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  c.x = base.x();
  c.y = base.y();
  c.yaw = base.z();
  if (joints.size() > 0) c.q = joints;
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &bodies, &tool);
  return tool.translation();
}

// task.start: base pose, and the arm by joint values or by a named sidecar posture.
void ParseTaskStart(const Reader& r, const YAML::Node& s, const RobotModel& robot, Scenario* sc) {
  Task& task = sc->task;
  r.Keys(s, "task.start", {"base", "joints", "posture"});
  if (s["base"]) task.start_base = r.Vector3(s["base"], "task.start.base");
  if (s["posture"]) {
    if (s["joints"]) r.Fail(s, "task.start", "expected joints or posture, got both");
    sc->start_posture = r.String(s["posture"], "task.start.posture");
    try {
      task.start_joints = NamedPosture(robot, sc->start_posture);
    } catch (const std::invalid_argument& e) {
      r.Fail(s["posture"], "task.start.posture", e.what());
    }
  }
  if (s["joints"]) {
    const std::string p = "task.start.joints";
    task.start_joints = r.Vector(s["joints"], p, robot.num_joints());
    for (int i = 0; i < robot.num_joints(); ++i) {
      const ChainJoint& j = robot.joints[i];
      const double q = task.start_joints[i];
      if (q < j.lower || q > j.upper) {
        r.Fail(s["joints"][i], Item(p, i),
               "expected a value in [" + Num(j.lower) + ", " + Num(j.upper) + "] (" + j.name +
                   " limits), got " + Num(q));
      }
    }
  }
}

// task.kind, or what the file implies: tool targets when generated or listed, else a base goal.
Task::Kind ParseTaskKind(const Reader& r, const YAML::Node& t, bool generated) {
  if (!t["kind"]) {
    return generated || t["targets"] ? Task::Kind::kToolTargets : Task::Kind::kBaseGoal;
  }
  const std::string kind = r.OneOf(t["kind"], "task.kind", {"base_goal", "tool_targets"});
  const Task::Kind k = kind == "base_goal" ? Task::Kind::kBaseGoal : Task::Kind::kToolTargets;
  if (generated && k == Task::Kind::kBaseGoal) {
    r.Fail(t["kind"], "task.kind", "world.multifaceted needs tool_targets, got base_goal");
  }
  return k;
}

void ParseTaskTargets(const Reader& r, const YAML::Node& ts, bool generated, bool base_task,
                      Task* task) {
  if (generated) r.Fail(ts, "task.targets", "generated by world.multifaceted, remove them");
  if (base_task) r.Fail(ts, "task.targets", "only for kind tool_targets");
  if (!ts.IsSequence() || ts.size() == 0) {
    r.Fail(ts, "task.targets", "expected a non-empty list of targets, got " + Describe(ts));
  }
  if (ts.size() > static_cast<std::size_t>(kMaxTaskPoints)) {
    r.Fail(ts, "task.targets",
           "expected at most " + std::to_string(kMaxTaskPoints) +
               " targets (kMaxTaskPoints), got " + std::to_string(ts.size()));
  }
  for (std::size_t i = 0; i < ts.size(); ++i) {
    task->targets.push_back(ParseTarget(r, ts[i], Item("task.targets", i), i));
  }
}

void ParseTaskReference(const Reader& r, const YAML::Node& ref, bool generated, Task* task) {
  if (generated) r.Fail(ref, "task.reference", "generated by world.multifaceted, remove it");
  if (!ref.IsSequence() || ref.size() < 2) {
    r.Fail(ref, "task.reference",
           "expected a list of at least 2 points [x, y(, z)], got " +
               (ref.IsSequence() ? std::to_string(ref.size()) + " point(s)" : Describe(ref)));
  }
  if (ref.size() > static_cast<std::size_t>(kMaxTaskPoints)) {
    r.Fail(ref, "task.reference",
           "expected at most " + std::to_string(kMaxTaskPoints) + " points (kMaxTaskPoints), got " +
               std::to_string(ref.size()));
  }
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const std::string p = Item("task.reference", i);
    if (!ref[i].IsSequence() || (ref[i].size() != 2 && ref[i].size() != 3)) {
      r.Fail(ref[i], p, "expected [x, y] or [x, y, z], got " + Describe(ref[i]));
    }
    const Eigen::VectorXd v = r.Vector(ref[i], p, static_cast<int>(ref[i].size()));
    task->reference.emplace_back(v[0], v[1], v.size() == 3 ? v[2] : 0.0);
  }
}

// What each kind requires, and its default reference (start → goal, or start tool → targets).
void FinishTask(const Reader& r, const YAML::Node& t, const RobotModel& robot, bool generated,
                Task* task) {
  if (task->kind == Task::Kind::kBaseGoal) {
    if (!t["goal"]) r.Fail(t, "task.goal", "required for kind base_goal");
    if (task->reference.empty()) {
      task->reference = {Eigen::Vector3d(task->start_base.x(), task->start_base.y(), 0.0),
                         Eigen::Vector3d(task->goal.x(), task->goal.y(), 0.0)};
    }
  } else if (!generated) {
    if (task->targets.empty()) r.Fail(t, "task.targets", "required for kind tool_targets");
    if (task->reference.empty()) {
      task->reference.push_back(StartTool(robot, task->start_base, task->start_joints));
      for (const TaskTarget& tg : task->targets)
        task->reference.push_back(tg.tool_pose.translation());
    }
  }
}

void ParseTask(const Reader& r, const YAML::Node& n, const RobotModel& robot, Scenario* sc) {
  Task& task = sc->task;
  const YAML::Node none;
  const YAML::Node t = n ? n : none;
  if (n) {
    r.Keys(n, "task",
           {"kind", "start", "goal", "goal_tolerance", "reference", "targets", "lookahead",
            "time_limit"});
  }
  if (const YAML::Node s = t["start"]) ParseTaskStart(r, s, robot, sc);
  if (t["goal"]) task.goal = r.Vector2(t["goal"], "task.goal");
  if (t["goal_tolerance"])
    task.goal_tolerance = r.Positive(t["goal_tolerance"], "task.goal_tolerance");
  if (t["lookahead"]) task.lookahead = r.Positive(t["lookahead"], "task.lookahead");
  if (t["time_limit"]) task.time_limit = r.Positive(t["time_limit"], "task.time_limit");

  const bool generated = sc->multifaceted.has_value();
  task.kind = ParseTaskKind(r, t, generated);
  const bool base_task = task.kind == Task::Kind::kBaseGoal;
  if (const YAML::Node ts = t["targets"]) ParseTaskTargets(r, ts, generated, base_task, &task);
  if (const YAML::Node ref = t["reference"]) ParseTaskReference(r, ref, generated, &task);
  FinishTask(r, t, robot, generated, &task);
}

void ParseSensor(const Reader& r, const YAML::Node& n, SensorSettings* s) {
  if (!n) return;
  const std::string p = "perception.sensor";
  if (n.IsScalar()) {
    s->kind = ParseSensorKind(r.OneOf(n, p, {"ideal", "lidar", "depth_camera"}));
    return;
  }
  r.Keys(
      n, p,
      {"kind", "link", "origin", "range", "horizontal_fov", "horizontal_resolution", "vertical_fov",
       "vertical_resolution", "width", "height", "camera_fov", "range_noise", "dropout", "seed"});
  if (n["kind"])
    s->kind = ParseSensorKind(r.OneOf(n["kind"], p + ".kind", {"ideal", "lidar", "depth_camera"}));
  if (n["link"]) s->link = r.String(n["link"], p + ".link");
  if (n["origin"]) {
    const YAML::Node& o = n["origin"];
    r.Keys(o, p + ".origin", {"xyz", "rpy"});
    if (o["xyz"]) s->origin_xyz = r.Vector3(o["xyz"], p + ".origin.xyz");
    if (o["rpy"]) s->origin_rpy = r.Vector3(o["rpy"], p + ".origin.rpy");
  }
  const std::pair<const char*, double*> positive[] = {
      {"range", &s->range},
      {"horizontal_fov", &s->horizontal_fov},
      {"horizontal_resolution", &s->horizontal_resolution},
      {"vertical_resolution", &s->vertical_resolution},
      {"camera_fov", &s->camera_fov}};
  for (const auto& [key, value] : positive) {
    if (n[key]) *value = r.Positive(n[key], Child(p, key));
  }
  if (n["vertical_fov"]) s->vertical_fov = r.NonNegative(n["vertical_fov"], p + ".vertical_fov");
  if (n["range_noise"]) s->range_noise = r.NonNegative(n["range_noise"], p + ".range_noise");
  if (n["dropout"]) s->dropout = r.NonNegative(n["dropout"], p + ".dropout");
  if (n["width"]) s->width = static_cast<int>(r.Integer(n["width"], p + ".width", 1, 4096));
  if (n["height"]) s->height = static_cast<int>(r.Integer(n["height"], p + ".height", 1, 4096));
  if (n["seed"]) s->seed = r.Seed(n["seed"], p + ".seed");
  std::string why;
  if (!s->IsValid(&why)) r.Fail(n, p, why);
}

void ParsePerception(const Reader& r, const YAML::Node& n, PerceptionSettings* s,
                     SensorSettings* sensor) {
  if (!n) return;
  r.Keys(
      n, "perception",
      {"radius", "resolution", "sensor", "max_obstacle_speed", "track_obstacles", "track_horizon",
       "memory"});
  if (n["track_obstacles"]) {
    s->track_obstacles = r.Bool(n["track_obstacles"], "perception.track_obstacles");
  }
  if (n["track_horizon"]) {
    s->track_horizon = r.NonNegative(n["track_horizon"], "perception.track_horizon");
  }
  if (n["max_obstacle_speed"]) {
    s->max_obstacle_speed = r.NonNegative(n["max_obstacle_speed"], "perception.max_obstacle_speed");
  }
  if (n["memory"]) s->memory = r.NonNegative(n["memory"], "perception.memory");
  if (n["radius"]) s->radius = r.Positive(n["radius"], "perception.radius");
  if (n["resolution"]) s->resolution = r.Positive(n["resolution"], "perception.resolution");
  sensor->range = s->radius;
  ParseSensor(r, n["sensor"], sensor);
}

// Stuck detection and recovery (floor_margin, an arm-region key, has always been read first).
void ParseControllerRecovery(const Reader& r, const YAML::Node& n, const std::string& p,
                             ControllerSettings* s) {
  if (n["floor_margin"]) s->floor_margin = r.Double(n["floor_margin"], p + ".floor_margin");
  if (n["base_clearance"]) {
    s->base_clearance = r.Double(n["base_clearance"], p + ".base_clearance");
  }
  for (const auto& [key, value] :
       {std::pair<const char*, double*>{"stuck_progress", &s->stuck_progress},
        {"recovery_time", &s->recovery_time},
        {"backoff_distance", &s->backoff_distance},
        {"pocket_radius", &s->pocket_radius}}) {
    if (n[key]) *value = r.NonNegative(n[key], Child(p, key));
  }
  if (n["stuck_time"]) s->stuck_time = r.Positive(n["stuck_time"], p + ".stuck_time");
  if (n["recovery_fraction"]) {
    s->recovery_fraction = r.NonNegative(n["recovery_fraction"], p + ".recovery_fraction");
    if (s->recovery_fraction > 1.0)
      r.Fail(n["recovery_fraction"], p + ".recovery_fraction", "expected a value in [0, 1]");
  }
}

// Which controller, on which solver backend, at which period.
void ParseControllerId(const Reader& r, const YAML::Node& n, const std::string& p,
                       ControllerSettings* s) {
  if (n["dt"]) s->dt = r.Positive(n["dt"], p + ".dt");
  if (n["backend"]) {
    s->backend =
        r.OneOf(n["backend"], p + ".backend", {"alddp", "ipopt", "ipopt-ss", "ceres", "nlopt"});
  }
  if (n["id"]) s->id = r.OneOf(n["id"], p + ".id", ControllerIds());
}

// The collision constraint's form and the free-space regions it keeps the links in.
void ParseControllerCollision(const Reader& r, const YAML::Node& n, const std::string& p,
                              ControllerSettings* s) {
  if (n["collision_form"]) {
    s->collision_form = ParseCollisionForm(
        r.OneOf(n["collision_form"], p + ".collision_form", {"alpha", "faces", "vertices"}));
  }
  if (n["alpha_method"]) {
    s->alpha = ParseAlphaMethod(
        r.OneOf(n["alpha_method"], p + ".alpha_method", {"closed", "sos-csdp", "sos-dsdp"}));
  }
  if (n["alpha_margin"]) s->alpha_margin = r.NonNegative(n["alpha_margin"], p + ".alpha_margin");
  if (n["collision_smoothing"]) {
    s->collision_smoothing = r.NonNegative(n["collision_smoothing"], p + ".collision_smoothing");
  }
  if (n["region_band_policy"]) {
    s->region_band_policy = ParseBandPolicy(r.OneOf(
        n["region_band_policy"], p + ".region_band_policy", {"keep_shift", "hold_at_link"}));
  }
  if (n["region_method"]) {
    s->region_method =
        ParseRegionMethod(r.OneOf(n["region_method"], p + ".region_method", {"ellipsoid", "box"}));
  }
  if (n["region_margin"]) {
    s->region_margin = r.NonNegative(n["region_margin"], p + ".region_margin");
  }
}

// The base's grid guide and the tool guide.
void ParseControllerGuides(const Reader& r, const YAML::Node& n, const std::string& p,
                           ControllerSettings* s) {
  for (const auto& [key, value] :
       {std::pair<const char*, double*>{"guide_distance", &s->guide_distance},
        {"guide_margin", &s->guide_margin},
        {"guide_arm_half_width", &s->guide_arm_half_width},
        {"guide_memory", &s->guide_memory},
        {"tool_guide_inflation", &s->tool_guide_inflation},
        {"tool_guide_margin", &s->tool_guide_margin}}) {
    if (n[key]) *value = r.NonNegative(n[key], Child(p, key));
  }
  for (const auto& [key, value] :
       {std::pair<const char*, double*>{"guide_resolution", &s->guide_resolution},
        {"tool_guide_resolution", &s->tool_guide_resolution}}) {
    if (!n[key]) continue;
    *value = r.Positive(n[key], Child(p, key));
    if (*value < kMinGuideResolution) {
      r.Fail(n[key], Child(p, key),
             "expected >= " + Num(kMinGuideResolution) + " m (kMinGuideResolution), got " +
                 Num(*value));
    }
  }
  if (n["tool_guide"]) s->tool_guide = r.Bool(n["tool_guide"], p + ".tool_guide");
}

// How each solve runs: the period budget, the iteration cap, the warm start after a cut-short
// solve and the cost weights (keep_link_inside is read among them, where it always was).
void ParseControllerSolve(const Reader& r, const YAML::Node& n, const std::string& p,
                          ControllerSettings* s) {
  if (n["enforce_period"]) s->enforce_period = r.Bool(n["enforce_period"], p + ".enforce_period");
  if (n["period_reserve"]) {
    s->period_reserve = r.NonNegative(n["period_reserve"], p + ".period_reserve");
  }
  if (n["keep_link_inside"])
    s->keep_link_inside = r.Bool(n["keep_link_inside"], p + ".keep_link_inside");
  if (n["cut_short_resume"]) {
    s->cut_short_resume = r.Bool(n["cut_short_resume"], p + ".cut_short_resume");
  }
  if (n["max_iterations"]) {
    s->max_iterations =
        static_cast<int>(r.Integer(n["max_iterations"], p + ".max_iterations", 1, 1000000));
  }
  const std::pair<const char*, double*> weights[] = {
      {"base_weight", &s->base_weight},
      {"tool_position_weight", &s->tool_position_weight},
      {"tool_orientation_weight", &s->tool_orientation_weight},
      {"control_weight", &s->control_weight},
      {"posture_weight", &s->posture_weight}};
  for (const auto& [key, value] : weights) {
    if (n[key]) *value = r.NonNegative(n[key], Child(p, key));
  }
}

// The groups are read in the order the keys always were: of several bad keys, the same one is
// reported.
void ParseController(const Reader& r, const YAML::Node& n, ControllerSettings* s) {
  if (!n) return;
  const std::string p = "controller";
  r.Keys(n, p,
         {"id",
          "dt",
          "backend",
          "collision_form",
          "alpha_method",
          "alpha_margin",
          "collision_smoothing",
          "region_method",
          "region_band_policy",
          "keep_link_inside",
          "guide_distance",
          "guide_resolution",
          "guide_margin",
          "guide_arm_half_width",
          "guide_memory",
          "tool_guide",
          "tool_guide_resolution",
          "tool_guide_inflation",
          "tool_guide_margin",
          "region_margin",
          "max_iterations",
          "base_weight",
          "tool_position_weight",
          "tool_orientation_weight",
          "control_weight",
          "posture_weight",
          "enforce_period",
          "period_reserve",
          "recovery_fraction",
          "stuck_time",
          "stuck_progress",
          "recovery_time",
          "backoff_distance",
          "pocket_radius",
          "floor_margin",
          "base_clearance",
          "cut_short_resume"});
  ParseControllerRecovery(r, n, p, s);
  ParseControllerId(r, n, p, s);
  ParseControllerCollision(r, n, p, s);
  ParseControllerGuides(r, n, p, s);
  ParseControllerSolve(r, n, p, s);
}

void ParseSimulation(const Reader& r, const YAML::Node& n, SimulationSettings* s) {
  if (!n) return;
  const std::string p = "simulation";
  r.Keys(n, p, {"substeps", "command_noise", "delay_steps", "seed"});
  if (n["substeps"])
    s->substeps = static_cast<int>(r.Integer(n["substeps"], p + ".substeps", 5, 100000));
  if (n["command_noise"])
    s->command_noise = r.NonNegative(n["command_noise"], p + ".command_noise");
  if (n["delay_steps"]) {
    s->delay_steps = static_cast<int>(r.Integer(n["delay_steps"], p + ".delay_steps", 0, 100000));
  }
  if (n["seed"]) s->seed = r.Seed(n["seed"], p + ".seed");
}

// Caps of the whole world (limits.h), once the generators have run: boxes, and the surface
// samples the ideal sensor takes of them.
void CheckWorldSize(const Scenario& sc) {
  if (static_cast<long>(sc.obstacles.size()) > kMaxWorldBoxes) {
    throw std::invalid_argument(sc.source + ": world: " + std::to_string(sc.obstacles.size()) +
                                " boxes (explicit + generated), more than kMaxWorldBoxes = " +
                                std::to_string(kMaxWorldBoxes));
  }
  if (sc.sensor.kind != SensorKind::kIdeal) return;
  double area = 0.0;
  for (const WorldBox& b : sc.obstacles) {
    const Eigen::Vector3d e = 2.0 * b.half_extents;
    area += 2.0 * (e.x() * e.y() + e.y() * e.z() + e.x() * e.z());
  }
  const double samples = area / (sc.perception.resolution * sc.perception.resolution);
  if (samples > kMaxIdealSamples) {
    throw std::invalid_argument(
        sc.source + ": perception.resolution: " + Num(sc.perception.resolution) + " m over " +
        Num(area) + " m² of obstacle surface makes " + Num(samples) +
        " ideal-sensor samples, more than kMaxIdealSamples = " + Num(kMaxIdealSamples) +
        " (a coarser resolution or smaller boxes)");
  }
}

std::vector<std::string> SplitKey(const std::string& key, const std::string& where) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = key.find('.', begin);
    parts.push_back(key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (parts.back().empty()) throw std::invalid_argument(where + ": empty part in the key path");
    if (dot == std::string::npos) return parts;
    begin = dot + 1;
  }
}

// A list index in a key path: digits only, below the list's size.
std::size_t ListIndex(const YAML::Node& list, const std::string& part, const std::string& where) {
  const bool digits = part.find_first_not_of("0123456789") == std::string::npos;
  const std::size_t i = digits && part.size() < 9 ? std::stoul(part) : list.size();
  if (i >= list.size()) {
    throw std::invalid_argument(where + ": '" + part + "' is not an index of a list of " +
                                std::to_string(list.size()));
  }
  return i;
}

// Sets root[key path] = value. yaml-cpp nodes are references: `reset` moves the cursor, plain
// assignment would overwrite the node it points at.
void ApplyOverride(YAML::Node* root, const ScenarioOverride& o, const std::string& source) {
  const std::string where = source + ": override " + o.key + "=" + o.value;
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(where + ": YAML syntax error in the value: " + e.msg);
  }
  const std::vector<std::string> parts = SplitKey(o.key, where);
  YAML::Node cursor;
  cursor.reset(*root);
  std::string path;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    if (cursor.IsSequence()) {
      const std::size_t index = ListIndex(cursor, part, where);
      if (last) {
        cursor[index] = value;
        return;
      }
      YAML::Node next = cursor[index];
      cursor.reset(next);
    } else if (cursor.IsMap() || cursor.IsNull()) {
      if (last) {
        cursor[part] = value;
        return;
      }
      if (!cursor[part] || cursor[part].IsNull()) cursor[part] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cursor[part];
      cursor.reset(next);
    } else {
      throw std::invalid_argument(where + ": " + path + " is " + Describe(cursor) +
                                  ", not a mapping or a list");
    }
    path = Child(path, part);
  }
}

std::string DescribeOverrides(const ScenarioOverrides& overrides) {
  std::string text;
  for (const ScenarioOverride& o : overrides) {
    text += (text.empty() ? "" : ", ") + o.key + "=" + o.value;
  }
  return text;
}

Scenario ParseScenarioTree(const YAML::Node& root, const std::string& source,
                           std::optional<unsigned> seed_override) {
  const Reader r(source);
  if (!root.IsMap()) r.Fail(root, "", "expected a mapping at the top level, got " + Describe(root));
  r.Keys(root, "", {"name", "robot", "world", "task", "perception", "controller", "simulation"});

  Scenario sc;
  sc.source = source;
  sc.name = root["name"] ? r.String(root["name"], "name") : fs::path(source).stem().string();
  ParseRobot(r, root["robot"], &sc);
  RobotModel robot;
  try {
    RobotLoadOptions options;
    options.tip = sc.robot_tip;
    options.sidecar = sc.robot_sidecar;
    robot = LoadRobotModel(sc.robot_urdf, options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": robot: " + e.what());
  }
  ParseWorld(r, root["world"], &sc);
  ParseTask(r, root["task"], robot, &sc);
  if (sc.multifaceted)
    sc.multifaceted->folded_tool = StartTool(robot, Eigen::Vector3d::Zero(), sc.task.start_joints);
  ParsePerception(r, root["perception"], &sc.perception, &sc.sensor);
  ParseController(r, root["controller"], &sc.controller);
  ParseSimulation(r, root["simulation"], &sc.simulation);

  if (seed_override) {
    if (sc.forest) sc.forest->seed = *seed_override;
    if (sc.multifaceted) sc.multifaceted->seed = *seed_override;
    if (sc.crossing) sc.crossing->seed = *seed_override;
    sc.simulation.seed = *seed_override;
    sc.sensor.seed = *seed_override;
  }
  sc.controller.command_delay_steps = sc.simulation.delay_steps;
  try {
    if (sc.forest) {
      const std::vector<WorldBox> cubes =
          GenerateForest(*sc.forest, sc.task.start_base.head<2>(), sc.task.goal);
      sc.obstacles.insert(sc.obstacles.end(), cubes.begin(), cubes.end());
    }
    if (sc.multifaceted) {
      const std::vector<WorldBox> boxes = GenerateMultifaceted(*sc.multifaceted, &sc.task);
      sc.obstacles.insert(sc.obstacles.end(), boxes.begin(), boxes.end());
    }
    if (sc.crossing) {
      const std::vector<WorldBox> boxes =
          GenerateCrossing(*sc.crossing, sc.task.start_base.head<2>());
      sc.obstacles.insert(sc.obstacles.end(), boxes.begin(), boxes.end());
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": world." + e.what());
  }
  CheckWorldSize(sc);
  return sc;
}

}  // namespace

ScenarioOverride ParseScenarioOverride(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw std::invalid_argument(
        "--set: expected KEY=VALUE (e.g. controller.collision_form=faces), got '" + text + "'");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

Scenario ParseScenario(const std::string& yaml, const std::string& source,
                       std::optional<unsigned> seed_override, const ScenarioOverrides& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(source + ": YAML syntax error: " + e.msg + " (line " +
                                std::to_string(e.mark.line + 1) + ")");
  }
  if (overrides.empty()) return ParseScenarioTree(root, source, seed_override);
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const ScenarioOverride& o : overrides) ApplyOverride(&root, o, source);
  try {
    return ParseScenarioTree(root, source, seed_override);
  } catch (const std::invalid_argument& e) {
    // Line numbers of overridden values point into the override text, not the file.
    throw std::invalid_argument(std::string(e.what()) + " [with overrides " +
                                DescribeOverrides(overrides) + "]");
  }
}

void SetScenarioRobot(Scenario* sc, const std::string& urdf, const std::string& sidecar,
                      const std::string& tip) {
  RobotLoadOptions options;
  options.sidecar = sidecar;
  options.tip = tip;
  const RobotModel robot = LoadRobotModel(urdf, options);  // throws naming the file
  Eigen::VectorXd start_joints;
  if (!sc->start_posture.empty()) {
    try {
      start_joints = NamedPosture(robot, sc->start_posture);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(sc->source + ": task.start.posture with robot " + urdf + ": " +
                                  e.what());
    }
  }
  sc->robot_urdf = urdf;
  sc->robot_sidecar = sidecar;
  sc->robot_tip = tip;
  sc->task.start_joints = start_joints;
  if (sc->multifaceted) {
    // Same seed, same boxes: only the under_bar target and the reference follow the new robot.
    sc->multifaceted->folded_tool = StartTool(robot, Eigen::Vector3d::Zero(), start_joints);
    Task regenerated = sc->task;
    GenerateMultifaceted(*sc->multifaceted, &regenerated);
    sc->task.targets = regenerated.targets;
    sc->task.reference = regenerated.reference;
  }
}

namespace {
// The forest cubes are the tail of `obstacles`: regenerating them with the present generator,
// start and goal gives exactly that tail (same seed), so its size tells how many to drop before
// appending the cubes of `next` for the new start and goal.
void ReplaceForestCubes(Scenario* sc, const ForestGenerator& next, const Eigen::Vector2d& start,
                        const Eigen::Vector2d& goal, const char* caller) {
  const std::size_t old_count =
      GenerateForest(*sc->forest, sc->task.start_base.head<2>(), sc->task.goal).size();
  if (old_count > sc->obstacles.size()) {
    throw std::invalid_argument(sc->source + ": " + caller + ": obstacles were edited");
  }
  sc->obstacles.resize(sc->obstacles.size() - old_count);
  *sc->forest = next;
  const std::vector<WorldBox> cubes = GenerateForest(*sc->forest, start, goal);
  sc->obstacles.insert(sc->obstacles.end(), cubes.begin(), cubes.end());
}
}  // namespace

void SetBaseStartGoal(Scenario* sc, const Eigen::Vector3d& start_base,
                      const Eigen::Vector2d& goal) {
  if (sc == nullptr) throw std::invalid_argument("SetBaseStartGoal: expected a scenario, got null");
  if (sc->task.kind != Task::Kind::kBaseGoal) {
    throw std::invalid_argument(sc->source + ": SetBaseStartGoal: expected a base_goal task, got " +
                                "tool_targets");
  }
  if (!start_base.allFinite() || !goal.allFinite()) {
    throw std::invalid_argument("SetBaseStartGoal: expected a finite start and goal");
  }
  if (sc->forest) {
    ReplaceForestCubes(sc, *sc->forest, start_base.head<2>(), goal, "SetBaseStartGoal");
  }
  sc->task.start_base = start_base;
  sc->task.goal = goal;
  sc->task.reference = {Eigen::Vector3d(start_base.x(), start_base.y(), 0.0),
                        Eigen::Vector3d(goal.x(), goal.y(), 0.0)};
}

void SetForestEpisode(Scenario* sc, double density, int pair) {
  if (sc == nullptr) throw std::invalid_argument("SetForestEpisode: expected a scenario, got null");
  if (!sc->forest) throw std::invalid_argument(sc->source + ": no world.forest generator");
  const auto pairs = ForestStartGoalPairs();
  if (pair < -1 || pair >= static_cast<int>(pairs.size())) {
    throw std::invalid_argument("forest start-goal pair must be in [0, " +
                                std::to_string(pairs.size() - 1) + "], got " +
                                std::to_string(pair));
  }
  if (density > 0.0) {
    ForestGenerator check = *sc->forest;
    check.density = density;
    std::string why;
    if (!check.IsValid(&why)) throw std::invalid_argument("forest: " + why);
    ReplaceForestCubes(sc, check, sc->task.start_base.head<2>(), sc->task.goal, "SetForestEpisode");
  }
  if (pair < 0) return;
  const auto& [start, goal] = pairs[static_cast<std::size_t>(pair)];
  const Eigen::Vector2d d = goal - start;
  SetBaseStartGoal(sc, Eigen::Vector3d(start.x(), start.y(), std::atan2(d.y(), d.x())), goal);
}

Scenario LoadScenario(const std::string& path, std::optional<unsigned> seed_override,
                      const ScenarioOverrides& overrides) {
  CheckInputFile(path, kMaxScenarioFileBytes, "kMaxScenarioFileBytes");
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the scenario file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseScenario(text.str(), path, seed_override, overrides);
}

void RegenerateCrossing(Scenario* sc) {
  if (!sc->crossing) throw std::invalid_argument(sc->source + ": no world.crossing generator");
  // The crossing boxes were appended last when the scenario was loaded.
  std::size_t keep = sc->obstacles.size();
  while (keep > 0 && (sc->obstacles[keep - 1].label.rfind("person_", 0) == 0 ||
                      sc->obstacles[keep - 1].label.rfind("cube_", 0) == 0)) {
    --keep;
  }
  sc->obstacles.resize(keep);
  const std::vector<WorldBox> boxes =
      GenerateCrossing(*sc->crossing, sc->task.start_base.head<2>());
  sc->obstacles.insert(sc->obstacles.end(), boxes.begin(), boxes.end());
}

}  // namespace spatialchain
