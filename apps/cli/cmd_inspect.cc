// spatialchain inspect: the chain of any URDF (stages, joints, limits, shapes) and, with
// --config, the world pose of every link frame and of the tool; also what a sidecar supplies
// (tip, base limits, home, region seeds) and whether each value came from the sidecar or a
// default; with --spheres, the sphere sets of the MPC baselines (OCS2-style for SLQ-MPC, rough
// for Coupled-MPC) instead.
#include <cmath>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "command.h"
#include "json_io.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/pose.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/sphere_set.h"

namespace spatialchain::cli {
namespace {

struct InspectArgs {
  std::string robot;
  std::string tip;
  std::string sidecar;
  std::string config;
  bool json = false;
  bool spheres = false;
};

struct StageInfo {
  std::string name, type, body;
  double lower, upper, velocity;
};

std::vector<StageInfo> Stages(const RobotModel& r) {
  std::vector<StageInfo> out = {
      {"base_x", "virtual prismatic (body x)", r.bodies[0].name, -INFINITY,
       INFINITY, r.base_limits.vx},
      {"base_y", "virtual prismatic (body y)", r.bodies[0].name, -INFINITY, INFINITY,
       r.base_limits.vy},
      {"base_yaw", "virtual revolute (z)", r.bodies[0].name, -INFINITY, INFINITY,
       r.base_limits.wz}};
  for (int i = 0; i < r.num_joints(); ++i) {
    const ChainJoint& j = r.joints[i];
    out.push_back({j.name, JointTypeName(j.type), r.bodies[i + 1].name, j.lower, j.upper,
                   j.velocity});
  }
  return out;
}

nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json PoseJson(const std::string& link, const Eigen::Isometry3d& T) {
  const PoseVector x = ToPoseVector(T);
  return {{"link", link},
          {"position", {x[0], x[1], x[2]}},
          {"quaternion", {x[3], x[4], x[5], x[6]}}};
}

// Both sphere sets (centres in the body frames), as the MPC controllers compute them.
void PrintSpheres(const RobotModel& robot, bool json) {
  const SphereSet sets[] = {Ocs2SphereApproximation(robot), RoughSphereApproximation(robot)};
  nlohmann::json j = nlohmann::json::array();
  for (const SphereSet& set : sets) {
    nlohmann::json spheres = nlohmann::json::array();
    if (!json) {
      std::cout << fmt::format("sphere set {} ({} spheres):\n", set.method, set.spheres.size());
    }
    for (const BodySphere& s : set.spheres) {
      const std::string& body = robot.bodies[s.body].name;
      const Eigen::Vector3d& c = s.centre;
      spheres.push_back({{"body", body}, {"centre", {c.x(), c.y(), c.z()}}, {"radius", s.radius}});
      if (!json) {
        std::cout << fmt::format("  {:<24} centre ({:>8.4f}, {:>8.4f}, {:>8.4f})  r {:.4f}\n", body,
                                 c.x(), c.y(), c.z(), s.radius);
      }
    }
    j.push_back({{"method", set.method}, {"spheres", spheres}});
  }
  if (!json) return;
  std::cout << nlohmann::json({{"robot", robot.name}, {"sphere_sets", j}}).dump(2) << "\n";
}

std::string Vec(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt::format("{:.4g}", v[i]);
  return s;
}

// What a sidecar would supply, each with where it came from (robot_loader.h "Defaults").
struct Setting {
  std::string name, value, source;
};

std::vector<Setting> Settings(const RobotModel& r) {
  const BaseLimits& b = r.base_limits;
  return {{"tip", r.tip_link, r.sources.tip},
          {"base.velocity_limits", Vec(Eigen::Vector3d(b.vx, b.vy, b.wz)), r.sources.base_limits},
          {"base.height", fmt::format("{:.4g}", r.base_height), r.sources.base_height},
          {"home", Vec(ChainConfiguration::Neutral(r).q), r.sources.home},
          {"allowed_collisions", std::to_string(r.allowed_collisions.size()) + " pair(s)",
           r.sources.allowed_collisions},
          {"joint limits", "position and velocity", "URDF <limit>"}};
}

nlohmann::json SettingsJson(const RobotModel& robot) {
  nlohmann::json j;
  for (const auto& s : Settings(robot)) j[s.name] = {{"value", s.value}, {"source", s.source}};
  return j;
}

nlohmann::json BodiesJson(const RobotModel& robot) {
  nlohmann::json out = nlohmann::json::array();
  for (const Body& b : robot.bodies) {
    const Eigen::Vector3d &p = b.segment_start, &q = b.segment_end, &box = b.region_box;
    out.push_back({{"name", b.name},
                   {"segment", {{p.x(), p.y(), p.z()}, {q.x(), q.y(), q.z()}}},
                   {"segment_source", b.segment_source},
                   {"region_box", {box.x(), box.y(), box.z()}},
                   {"region_box_source", b.region_box_source}});
  }
  return out;
}

void PrintJson(const RobotModel& robot, const std::vector<StageInfo>& stages,
               const std::vector<std::pair<std::string, Eigen::Isometry3d>>& poses,
               const Eigen::Isometry3d& tool, bool with_poses) {
  nlohmann::json j;
  j["robot"] = robot.name;
  j["source"] = robot.source;
  j["root"] = robot.root_link;
  j["tip"] = robot.tip_link;
  j["stages"] = nlohmann::json::array();
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const auto& s = stages[k];
    nlohmann::json shapes = nlohmann::json::array();
    // Shapes belong to the body a stage moves (bodies start at stage 2 = base_yaw).
    const int body = k < 2 ? -1 : static_cast<int>(k) - 2;
    if (body >= 0) {
      for (const auto& ps : robot.bodies[body].shapes) {
        shapes.push_back({{"link", ps.link},
                          {"spec", ps.shape.Spec()},
                          {"source", ps.source},
                          {"origin", PoseJson(ps.link, ps.origin)}});
      }
    }
    j["stages"].push_back({{"index", k},
                           {"name", s.name},
                           {"type", s.type},
                           {"moves_body", s.body},
                           {"lower", Num(s.lower)},
                           {"upper", Num(s.upper)},
                           {"velocity_limit", Num(s.velocity)},
                           {"shapes", shapes}});
  }
  j["settings"] = SettingsJson(robot);
  j["bodies"] = BodiesJson(robot);
  if (with_poses) {
    j["poses"] = nlohmann::json::array();
    for (const auto& [link, T] : poses) j["poses"].push_back(PoseJson(link, T));
    j["tool"] = PoseJson(robot.tip_link, tool);
  }
  j["warnings"] = robot.warnings;
  std::cout << j.dump(2) << "\n";
}

void PrintSettingsAndRegions(const RobotModel& robot) {
  std::cout << "\nsettings (source: the sidecar file, an option, or a default):\n";
  for (const auto& s : Settings(robot)) {
    std::cout << fmt::format("  {:<22} {:<34} [{}]\n", s.name, s.value, s.source);
  }
  std::cout << "\nregion seeds (body frame): segment p1 -> p2, box (a, b, c):\n";
  for (const Body& b : robot.bodies) {
    std::cout << fmt::format("  {:<24} ({}) -> ({})  [{}]\n  {:<24} box ({})  [{}]\n", b.name,
                             Vec(b.segment_start), Vec(b.segment_end), b.segment_source, "",
                             Vec(b.region_box), b.region_box_source);
  }
}

void PrintPoses(const RobotModel& robot,
                const std::vector<std::pair<std::string, Eigen::Isometry3d>>& poses,
                const Eigen::Isometry3d& tool) {
  std::cout << "\nworld poses [x y z | qx qy qz qw]:\n";
  auto line = [](const std::string& name, const Eigen::Isometry3d& T) {
    const PoseVector x = ToPoseVector(T);
    std::cout << fmt::format(
        "  {:<24} {:>9.4f} {:>9.4f} {:>9.4f} | {:>8.5f} {:>8.5f} {:>8.5f} {:>8.5f}\n", name, x[0],
        x[1], x[2], x[3], x[4], x[5], x[6]);
  };
  for (const auto& [link, T] : poses) line(link, T);
  line("tool (" + robot.tip_link + ")", tool);
}

void PrintText(const RobotModel& robot, const std::vector<StageInfo>& stages) {
  std::cout << fmt::format("robot {} ({}): root {}, tip {}, {} stages\n", robot.name, robot.source,
                           robot.root_link, robot.tip_link, robot.num_stages());
  std::cout << fmt::format("{:>3}  {:<24} {:<28} {:>9} {:>9} {:>9}  {}\n", "#", "stage", "type",
                           "lower", "upper", "|vel|", "moves body");
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const auto& s = stages[k];
    auto f = [](double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : std::string("-"); };
    std::cout << fmt::format("{:>3}  {:<24} {:<28} {:>9} {:>9} {:>9}  {}\n", k, s.name, s.type,
                             f(s.lower), f(s.upper), f(s.velocity), s.body);
  }
  std::cout << "\nlink shapes (body frame):\n";
  for (const Body& body : robot.bodies) {
    for (const auto& ps : body.shapes) {
      const Eigen::Vector3d t = ps.origin.translation();
      std::cout << fmt::format("  {:<24} {:<22} {:<40} at ({:.4f}, {:.4f}, {:.4f}) [{}]\n",
                               body.name, ps.link, ps.shape.Spec(), t.x(), t.y(), t.z(),
                               ps.source);
    }
    if (body.shapes.empty()) std::cout << fmt::format("  {:<24} (no shape)\n", body.name);
  }
  PrintSettingsAndRegions(robot);
  for (const auto& w : robot.warnings) std::cout << "warning: " << w << "\n";
}

void Run(const InspectArgs& a) {
  RobotLoadOptions options;
  options.tip = a.tip;
  options.sidecar = a.sidecar;
  const RobotModel robot = LoadRobotModel(a.robot, options);
  if (a.spheres) return PrintSpheres(robot, a.json);
  const auto stages = Stages(robot);
  std::vector<std::pair<std::string, Eigen::Isometry3d>> poses;
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  if (!a.config.empty()) {
    ChainConfiguration c;
    try {
      c = ChainConfiguration::Parse(a.config, robot.num_joints());
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--config: ") + e.what());
    }
    poses = LinkPoses(robot, c);
    std::vector<Eigen::Isometry3d> bodies;
    ForwardKinematics(robot, c, &bodies, &tool);
  }
  if (a.json) {
    PrintJson(robot, stages, poses, tool, !a.config.empty());
    return;
  }
  PrintText(robot, stages);
  if (!a.config.empty()) PrintPoses(robot, poses, tool);
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = top.add_subcommand("inspect", "Print the spatial chain of a robot (any URDF)");
  cmd->add_option("--robot", args->robot, "URDF file")->required();
  cmd->add_option("--tip", args->tip, "tip link of the chain (default: the deepest chain)");
  cmd->add_option("--sidecar", args->sidecar,
                  "sidecar YAML (default: <urdf>.sidecar.yaml if present; 'none' to skip)");
  cmd->add_option("--config", args->config,
                  "x,y,yaw,q1,...,qn: also print the world pose of every link and the tool");
  cmd->add_flag("--json", args->json, "machine-readable output");
  cmd->add_flag("--spheres", args->spheres,
                "print the MPC baselines' sphere sets (ocs2: SLQ-MPC, rough: Coupled-MPC)");
  cmd->callback([args] { Run(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(inspect, "inspect", Setup);

}  // namespace spatialchain::cli
