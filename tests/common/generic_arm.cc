#include "common/generic_arm.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "spatialchain/compare/problem_sets.h"
#include "spatialchain/formulation/robot_loader.h"

namespace spatialchain::examples {
namespace {

constexpr int kMaxJoints = 500;  // well below the loader's kMaxRobotLinks

void Require(const GenericArmOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("GenericArmOptions: " + why);
}

std::string Name(const GenericArmOptions& options) {
  return "generic_arm_" + std::to_string(options.joints);
}

std::string LinkName(int i) { return "link_" + std::to_string(i + 1); }

// Joint i's axis in its frame: z, y, y, z, y, y, … (a roll and two pitches).
bool IsPitch(int i) { return i % 3 != 0; }
int NumPitchJoints(int n) { return n - (n + 2) / 3; }
const char* Axis(int i) { return IsPitch(i) ? "0 1 0" : "0 0 1"; }

double Radius(const GenericArmOptions& options, double length) {
  return std::min(options.max_radius, 0.3 * length);
}

std::ostringstream Stream() {
  std::ostringstream os;
  os << std::setprecision(17);
  return os;
}

}  // namespace

bool GenericArmOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (joints < 1 || joints > kMaxJoints) {
    return fail("expected 1 <= joints <= " + std::to_string(kMaxJoints) + ", got " +
                std::to_string(joints));
  }
  if (!(reach > 0.0) || !std::isfinite(reach)) {
    return fail("expected a finite reach > 0, got " + std::to_string(reach));
  }
  if (!(joint_limit > 0.0) || !std::isfinite(joint_limit)) {
    return fail("expected a finite joint_limit > 0, got " + std::to_string(joint_limit));
  }
  if (!(joint_velocity > 0.0) || !std::isfinite(joint_velocity)) {
    return fail("expected a finite joint_velocity > 0, got " + std::to_string(joint_velocity));
  }
  if (!(max_radius > 0.0) || !std::isfinite(max_radius)) {
    return fail("expected a finite max_radius > 0, got " + std::to_string(max_radius));
  }
  if (!std::isfinite(bend) || std::abs(bend) > 3.2) {
    return fail("expected a finite |bend| <= 3.2 rad, got " + std::to_string(bend));
  }
  return true;
}

std::vector<double> GenericArmLinkLengths(const GenericArmOptions& options) {
  Require(options);
  const int n = options.joints;
  // Weights 2N, 2N − 1, …, N + 1: the last link is (N + 1) / 2N of the first.
  const double sum = 0.5 * n * (3.0 * n + 1.0);
  std::vector<double> out(n);
  for (int i = 0; i < n; ++i) out[i] = options.reach * (2.0 * n - i) / sum;
  return out;
}

std::string GenericArmUrdf(const GenericArmOptions& options) {
  const std::vector<double> len = GenericArmLinkLengths(options);
  const int n = options.joints;
  // The zero posture is an arc: each pitch joint's frame is pitched by an equal share of bend.
  const double pitch = NumPitchJoints(n) > 0 ? options.bend / NumPitchJoints(n) : 0.0;
  std::ostringstream os = Stream();
  os << "<?xml version=\"1.0\"?>\n<robot name=\"" << Name(options) << "\">\n"
     << "  <link name=\"base_link\"><collision><origin xyz=\"0 0 0.13\"/>"
        "<geometry><box size=\"0.762 0.612 0.26\"/></geometry></collision></link>\n"
     << "  <joint name=\"arm_mount\" type=\"fixed\"><parent link=\"base_link\"/>"
        "<child link=\"arm_base_link\"/><origin xyz=\"0.2625 0 0.2745\"/></joint>\n"
     << "  <link name=\"arm_base_link\"/>\n";
  for (int i = 0; i < n; ++i) {
    const std::string parent = i == 0 ? "arm_base_link" : LinkName(i - 1);
    const double z = i == 0 ? 0.0 : len[i - 1];  // joint i sits at the end of link i − 1
    const double r = Radius(options, len[i]);
    os << "  <joint name=\"joint_" << i + 1 << "\" type=\"revolute\"><parent link=\"" << parent
       << "\"/><child link=\"" << LinkName(i) << "\"/><origin xyz=\"0 0 " << z << "\" rpy=\"0 "
       << (IsPitch(i) ? pitch : 0.0) << " 0\"/><axis xyz=\"" << Axis(i) << "\"/><limit lower=\""
       << -options.joint_limit << "\" upper=\"" << options.joint_limit << "\" velocity=\""
       << options.joint_velocity << "\" effort=\"10\"/></joint>\n"
       << "  <link name=\"" << LinkName(i) << "\"><collision><origin xyz=\"0 0 " << 0.5 * len[i]
       << "\"/><geometry><cylinder radius=\"" << r << "\" length=\"" << len[i]
       << "\"/></geometry></collision></link>\n";
  }
  os << "  <joint name=\"tool_center_point\" type=\"fixed\"><parent link=\"" << LinkName(n - 1)
     << "\"/><child link=\"tool_frame\"/><origin xyz=\"0 0 " << len[n - 1] << "\"/></joint>\n"
     << "  <link name=\"tool_frame\"/>\n</robot>\n";
  return os.str();
}

std::string GenericArmSidecar(const GenericArmOptions& options) {
  const std::vector<double> len = GenericArmLinkLengths(options);
  std::ostringstream os = Stream();
  os << "base:\n  velocity_limits: [0.5, 0.5, 1.0]\n  height: 0.0\ntip: tool_frame\nlinks:\n"
     << "  base_link:\n    region_box: [0.8, 0.8, 0.8]\n";
  // Capsules of the links' full length (the URDF can only say cylinder).
  for (int i = 0; i < options.joints; ++i) {
    const double r = Radius(options, len[i]);
    os << "  " << LinkName(i) << ":\n    replace_urdf_shapes: true\n    shapes:\n"
       << "      - {type: capsule, radius: " << r << ", length: " << len[i] - 2.0 * r
       << ", origin: {xyz: [0, 0, " << 0.5 * len[i] << "]}}\n";
  }
  return os.str();
}

RobotModel GenericArm(const GenericArmOptions& options) {
  const std::string name = Name(options);
  return ParseRobotModel(GenericArmUrdf(options), name + ".urdf", "", GenericArmSidecar(options),
                         name + ".sidecar.yaml");
}

ExampleProblem GenericArmReach(int joints) {
  const RobotModel robot = GenericArm(joints);
  for (const NamedProblem& p : MakeProblemSet(robot, "default")) {
    if (p.name != "reach") continue;
    return {"arm" + std::to_string(joints) + "_reach", p.problem, p.initial_guess,
            p.expect_feasible, p.description + " (" + robot.name + ")"};
  }
  throw std::logic_error("problem set 'default' has no 'reach' problem");
}

}  // namespace spatialchain::examples
