// Robots: URDF + sidecar, the stages of the chain, bodies and shapes, forward kinematics.
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/spatial_chain.h"

namespace spatialchain::python {
namespace {

using RobotPtr = std::shared_ptr<RobotModel>;

py::object Limit(double v) { return std::isfinite(v) ? py::object(py::float_(v)) : py::none(); }

py::list Stages(const RobotModel& r) {
  py::list out;
  auto add = [&](int index, const std::string& name, const std::string& type,
                 const std::string& body, double lo, double hi, double velocity) {
    py::dict s;
    s["index"] = index;
    s["name"] = name;
    s["type"] = type;
    s["moves_body"] = body;
    s["lower"] = Limit(lo);
    s["upper"] = Limit(hi);
    s["velocity_limit"] = velocity;
    out.append(s);
  };
  const double inf = std::numeric_limits<double>::infinity();
  add(0, "base_x", "virtual prismatic (body x)", r.bodies[0].name, -inf, inf, r.base_limits.vx);
  add(1, "base_y", "virtual prismatic (body y)", r.bodies[0].name, -inf, inf, r.base_limits.vy);
  add(2, "base_yaw", "virtual revolute (z)", r.bodies[0].name, -inf, inf, r.base_limits.wz);
  for (int i = 0; i < r.num_joints(); ++i) {
    const ChainJoint& j = r.joints[i];
    add(3 + i, j.name, JointTypeName(j.type), r.bodies[i + 1].name, j.lower, j.upper, j.velocity);
  }
  return out;
}

py::dict ShapeDict(const PlacedShape& s) {
  py::dict d;
  d["link"] = s.link;
  d["kind"] = ShapeKindName(s.shape.kind());
  d["spec"] = s.shape.IsConvex() ? s.shape.Spec() : std::string();
  d["source"] = s.source;
  d["origin"] = Eigen::VectorXd(ToPoseVector(s.origin));
  return d;
}

py::list Bodies(const RobotModel& r) {
  py::list out;
  for (std::size_t b = 0; b < r.bodies.size(); ++b) {
    const Body& body = r.bodies[b];
    py::dict d;
    d["index"] = static_cast<int>(b);
    d["name"] = body.name;
    d["knot"] = RobotModel::BodyKnot(static_cast<int>(b));
    py::list links;
    for (const auto& l : body.links) links.append(l.link);
    d["links"] = links;
    py::list shapes;
    for (const auto& s : body.shapes) shapes.append(ShapeDict(s));
    d["shapes"] = shapes;
    Eigen::MatrixXd seg(2, 3);
    seg.row(0) = body.segment_start.transpose();
    seg.row(1) = body.segment_end.transpose();
    d["segment"] = seg;
    d["region_box"] = Eigen::VectorXd(body.region_box);
    out.append(d);
  }
  return out;
}

// Every link, every body and the tool at one configuration.
py::dict ForwardKinematicsDict(const RobotModel& r, const py::handle& config) {
  const ChainConfiguration c = ConfigArg(r, config);
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(r, c, &bodies, &tool);
  const auto links = LinkPoses(r, c);
  py::list names;
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& [name, pose] : links) {
    names.append(name);
    poses.push_back(pose);
  }
  py::dict out;
  out["link_names"] = names;
  out["link_poses"] = PoseRows(poses);
  out["body_poses"] = PoseRows(bodies);
  out["tool"] = Eigen::VectorXd(ToPoseVector(tool));
  return out;
}

// World segment (region seed) of every body at one configuration: B x 2 x 3 as a list of 2 x 3.
std::vector<Eigen::MatrixXd> BodySegments(const RobotModel& r, const py::handle& config) {
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(r, ConfigArg(r, config), &bodies, &tool);
  std::vector<Eigen::MatrixXd> out;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    Eigen::MatrixXd seg(2, 3);
    seg.row(0) = (bodies[b] * r.bodies[b].segment_start).transpose();
    seg.row(1) = (bodies[b] * r.bodies[b].segment_end).transpose();
    out.push_back(seg);
  }
  return out;
}

py::tuple ControlBounds(const RobotModel& r, const py::handle& config, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("dt: expected a finite number > 0, got " + std::to_string(dt));
  }
  Eigen::VectorXd lo, hi;
  ChainControlBounds(r, ConfigArg(r, config), dt, &lo, &hi);
  return py::make_tuple(lo, hi);
}

Eigen::VectorXd Step(const RobotModel& r, const py::handle& config, const py::handle& u,
                     double dt) {
  const ChainConfiguration c = ConfigArg(r, config);
  const Eigen::VectorXd uu = VectorArg(u, "u", r.num_stages());
  return ConfigArray(StepConfiguration(r, c, uu, dt));
}

RobotPtr Load(const std::string& urdf, const std::string& sidecar, const std::string& tip) {
  RobotLoadOptions o;
  o.sidecar = sidecar;
  o.tip = tip;
  return std::make_shared<RobotModel>(LoadRobotModel(urdf, o));
}

}  // namespace

void BindRobot(py::module_& m) {
  py::class_<RobotModel, RobotPtr> robot(m, "Robot",
                                         R"(A mobile manipulator read from URDF (+ sidecar).

Configurations are arrays [x, y, yaw, q1, ..., qn]; poses are [px, py, pz, qx, qy, qz, qw]
(quaternion last). Stages: base_x, base_y, base_yaw, then one per arm joint.)");
  robot.def_property_readonly("name", [](const RobotModel& r) { return r.name; })
      .def_property_readonly("source", [](const RobotModel& r) { return r.source; })
      .def_property_readonly("root_link", [](const RobotModel& r) { return r.root_link; })
      .def_property_readonly("tip_link", [](const RobotModel& r) { return r.tip_link; })
      .def_property_readonly("num_joints", &RobotModel::num_joints)
      .def_property_readonly("num_stages", &RobotModel::num_stages)
      .def_property_readonly("stage_names", &RobotModel::StageNames)
      .def_property_readonly("stages", &Stages,
                             "One dict per stage: index, name, type, moves_body, lower, upper "
                             "(None: unbounded), velocity_limit.")
      .def_property_readonly("bodies", &Bodies,
                             "One dict per moving body: index, name, knot, links, shapes "
                             "(link, kind, spec, source, origin), segment (2x3), region_box.")
      .def_property_readonly("base_limits",
                             [](const RobotModel& r) {
                               return Eigen::Vector3d(r.base_limits.vx, r.base_limits.vy,
                                                      r.base_limits.wz);
                             })
      .def_property_readonly("base_height", [](const RobotModel& r) { return r.base_height; })
      .def_property_readonly(
          "tool", [](const RobotModel& r) { return Eigen::VectorXd(ToPoseVector(r.tool)); },
          "The tool frame in the last body's frame.")
      .def_property_readonly("warnings", [](const RobotModel& r) { return r.warnings; })
      .def(
          "neutral",
          [](const RobotModel& r) { return ConfigArray(ChainConfiguration::Neutral(r)); },
          "Zero base pose, the arm at home (sidecar), else at 0 or the middle of the limits.")
      .def("forward_kinematics", &ForwardKinematicsDict, py::arg("config"),
           "World poses at `config`: dict with link_names, link_poses (L x 7, every URDF link "
           "on the robot), body_poses (B x 7) and tool (7).")
      .def("body_segments", &BodySegments, py::arg("config"),
           "World skeleton segment (region seed, 2 x 3) of every body at `config`.")
      .def("control_bounds", &ControlBounds, py::arg("config"), py::arg("dt") = 0.05,
           "(lower, upper) of the stacked controls for one step of dt from `config`.")
      .def("step", &Step, py::arg("config"), py::arg("u"), py::arg("dt") = 0.05,
           "Configuration after applying the stacked controls u for dt.")
      .def("__repr__", [](const RobotModel& r) {
        return "<spatialchain.Robot '" + r.name + "': " + std::to_string(r.num_stages()) +
               " stages, tip '" + r.tip_link + "'>";
      });

  m.def("load_robot", &Load, py::arg("urdf"), py::arg("sidecar") = "", py::arg("tip") = "",
        R"(Loads a robot. sidecar: "" = <name>.sidecar.yaml beside the URDF when it exists,
"none" = no sidecar, or a path. tip: "" = the sidecar's tip, else the single deepest chain.)");
  m.def(
      "parse_robot",
      [](const std::string& xml, const std::string& source, const std::string& tip,
         const std::string& sidecar_yaml) {
        return RobotPtr(std::make_shared<RobotModel>(ParseRobotModel(
            xml, source, tip, sidecar_yaml, sidecar_yaml.empty() ? "" : "<sidecar>")));
      },
      py::arg("urdf_xml"), py::arg("source") = "<string>", py::arg("tip") = "",
      py::arg("sidecar_yaml") = "", "A robot from URDF text (and sidecar YAML text).");
}

}  // namespace spatialchain::python
