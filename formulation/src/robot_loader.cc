#include "spatialchain/formulation/robot_loader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include "spatialchain/formulation/input_file.h"
#include "spatialchain/formulation/limits.h"
#include "spatialchain/formulation/pose.h"

#include "urdf_pose.h"

namespace spatialchain {
namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& message) {
  throw std::invalid_argument(source + ": " + message);
}

// Collects urdfdom's console messages so that parse errors reach the caller, not stderr.
class CapturingHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      messages_ += (messages_.empty() ? "" : "; ") + text;
    }
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

using internal::ToIsometry;

bool IsMoving(const urdf::Joint& j) { return j.type != urdf::Joint::FIXED; }

const char* UrdfJointTypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

// -------------------------------------------------------------------------- sidecar parsing
struct SidecarShape {
  std::string link;
  Shape shape;
  Eigen::Isometry3d origin;
};
struct SidecarLink {
  bool replace = false;
  std::vector<SidecarShape> shapes;
  bool has_segment = false;
  Eigen::Vector3d segment_start = Eigen::Vector3d::Zero(), segment_end = Eigen::Vector3d::Zero();
  Eigen::Vector3d region_box = Eigen::Vector3d::Zero();
};
struct Sidecar {
  std::string source;
  std::string tip;
  bool has_limits = false;
  BaseLimits limits;
  bool has_height = false;
  double height = 0.0;
  bool has_home = false;
  std::vector<double> home;                             // checked against the chain's joints later
  std::map<std::string, std::vector<double>> postures;  // likewise
  std::map<std::string, SidecarLink> links;
  std::vector<std::pair<std::string, std::string>> allowed_collisions;
};

void CheckKeys(const YAML::Node& node, const std::set<std::string>& allowed,
               const std::string& source, const std::string& where) {
  if (!node.IsMap()) Fail(source, where + ": expected a mapping");
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(source, where + ": unknown key '" + key + "' (allowed: " + list + ")");
    }
  }
}

double ReadNumber(const YAML::Node& n, const std::string& source, const std::string& where) {
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) Fail(source, where + ": expected a finite number");
    return v;
  } catch (const YAML::Exception&) {
    Fail(source, where + ": expected a number");
  }
}

std::vector<double> ReadNumbers(const YAML::Node& n, std::size_t count, const std::string& source,
                                const std::string& where) {
  if (!n.IsSequence() || (count > 0 && n.size() != count)) {
    Fail(source, where + ": expected a list of " + std::to_string(count) + " numbers");
  }
  std::vector<double> v;
  for (std::size_t i = 0; i < n.size(); ++i) {
    v.push_back(ReadNumber(n[i], source, where + "[" + std::to_string(i) + "]"));
  }
  return v;
}

Eigen::Vector3d ReadVec3(const YAML::Node& n, const std::string& source, const std::string& where) {
  const auto v = ReadNumbers(n, 3, source, where);
  return {v[0], v[1], v[2]};
}

Eigen::Isometry3d ReadOrigin(const YAML::Node& n, const std::string& source,
                             const std::string& where) {
  if (!n) return Eigen::Isometry3d::Identity();
  CheckKeys(n, {"xyz", "rpy"}, source, where);
  const Eigen::Vector3d xyz =
      n["xyz"] ? ReadVec3(n["xyz"], source, where + ".xyz") : Eigen::Vector3d::Zero();
  const Eigen::Vector3d rpy =
      n["rpy"] ? ReadVec3(n["rpy"], source, where + ".rpy") : Eigen::Vector3d::Zero();
  return IsometryFromXyzRpy(xyz, rpy);
}

Shape ReadShape(const YAML::Node& n, const std::string& source, const std::string& where) {
  if (!n.IsMap() || !n["type"]) Fail(source, where + ": expected a mapping with 'type'");
  const std::string type = n["type"].as<std::string>();
  auto need = [&](const char* key) {
    if (!n[key]) Fail(source, where + ": shape '" + type + "' needs '" + key + "'");
    return n[key];
  };
  try {
    if (type == "box") {
      CheckKeys(n, {"type", "half_extents", "origin"}, source, where);
      return Shape::Box(ReadVec3(need("half_extents"), source, where + ".half_extents"));
    }
    if (type == "sphere") {
      CheckKeys(n, {"type", "radius", "origin"}, source, where);
      return Shape::Sphere(ReadNumber(need("radius"), source, where + ".radius"));
    }
    if (type == "cylinder" || type == "capsule") {
      CheckKeys(n, {"type", "radius", "length", "origin"}, source, where);
      const double r = ReadNumber(need("radius"), source, where + ".radius");
      const double l = ReadNumber(need("length"), source, where + ".length");
      return type == "cylinder" ? Shape::Cylinder(r, l) : Shape::Capsule(r, l);
    }
    if (type == "ellipsoid") {
      CheckKeys(n, {"type", "semi_axes", "origin"}, source, where);
      return Shape::Ellipsoid(ReadVec3(need("semi_axes"), source, where + ".semi_axes"));
    }
    if (type == "superellipsoid") {
      CheckKeys(n, {"type", "semi_axes", "exponent", "origin"}, source, where);
      const double p = ReadNumber(need("exponent"), source, where + ".exponent");
      // Range first: casting a double beyond int's range is undefined.
      if (p != std::floor(p) || p < 2 || p > kMaxSuperellipsoidExponent || std::fmod(p, 2.0) != 0) {
        Fail(source, where + ".exponent: expected an even integer in [2, " +
                         std::to_string(kMaxSuperellipsoidExponent) + "]");
      }
      return Shape::Superellipsoid(ReadVec3(need("semi_axes"), source, where + ".semi_axes"),
                                   static_cast<int>(p));
    }
    if (type == "polytope") {
      CheckKeys(n, {"type", "vertices", "origin"}, source, where);
      const auto& vs = need("vertices");
      if (!vs.IsSequence()) Fail(source, where + ".vertices: expected a list of [x, y, z]");
      Eigen::Matrix3Xd V(3, vs.size());
      for (std::size_t i = 0; i < vs.size(); ++i) {
        V.col(static_cast<Eigen::Index>(i)) =
            ReadVec3(vs[i], source, where + ".vertices[" + std::to_string(i) + "]");
      }
      return Shape::Polytope(V);
    }
    if (type == "polynomial") {
      CheckKeys(n, {"type", "inequalities", "bounds", "origin"}, source, where);
      const auto& ineqs = need("inequalities");
      if (!ineqs.IsSequence()) {
        Fail(source, where +
                         ".inequalities: expected a list of polynomials, each a list of "
                         "[coefficient, ex, ey, ez] terms");
      }
      std::vector<Polynomial3Terms> polys;
      for (std::size_t i = 0; i < ineqs.size(); ++i) {
        const std::string w = where + ".inequalities[" + std::to_string(i) + "]";
        if (!ineqs[i].IsSequence()) Fail(source, w + ": expected a list of terms");
        Polynomial3Terms p;
        for (std::size_t t = 0; t < ineqs[i].size(); ++t) {
          const auto v = ReadNumbers(ineqs[i][t], 4, source, w + "[" + std::to_string(t) + "]");
          for (int e = 1; e < 4; ++e) {
            if (v[e] < 0 || v[e] > kMaxMonomialExponent || v[e] != std::floor(v[e])) {
              Fail(source, w + ": exponents must be integers in [0, " +
                               std::to_string(kMaxMonomialExponent) + "]");
            }
          }
          p.push_back(Monomial3{v[0], static_cast<int>(v[1]), static_cast<int>(v[2]),
                                static_cast<int>(v[3])});
        }
        polys.push_back(std::move(p));
      }
      return Shape::PolynomialSet(std::move(polys),
                                  ReadVec3(need("bounds"), source, where + ".bounds"));
    }
  } catch (const YAML::Exception& e) {
    Fail(source, where + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    if (msg.rfind(source, 0) == 0) throw;
    Fail(source, where + ": " + msg);
  }
  Fail(source, where + ": unknown shape type '" + type +
                   "' (box, sphere, cylinder, capsule, ellipsoid, superellipsoid, polytope, "
                   "polynomial)");
}

// allowed_collisions: [[linkA, linkB], ...]; link names are checked against the URDF later.
std::vector<std::pair<std::string, std::string>> ReadAllowedCollisions(const YAML::Node& n,
                                                                       const std::string& source) {
  const char* expected = "expected a list of [linkA, linkB] pairs";
  if (!n.IsSequence()) Fail(source, std::string("allowed_collisions: ") + expected);
  std::vector<std::pair<std::string, std::string>> pairs;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string where = "allowed_collisions[" + std::to_string(i) + "]";
    if (!n[i].IsSequence() || n[i].size() != 2 || !n[i][0].IsScalar() || !n[i][1].IsScalar()) {
      Fail(source, where + ": " + expected);
    }
    pairs.emplace_back(n[i][0].as<std::string>(), n[i][1].as<std::string>());
    if (pairs.back().first == pairs.back().second) {
      Fail(source, where + ": a link cannot be paired with itself ('" + pairs.back().first + "')");
    }
  }
  return pairs;
}

// `postures: {name: [q1, ..., qn]}`: named arm postures (e.g. `folded` for passing under
// obstacles); sizes and limits are checked against the chain later.
void ReadPostures(const YAML::Node& n, const std::string& source,
                  std::map<std::string, std::vector<double>>* out) {
  if (!n.IsMap()) Fail(source, "postures: expected a mapping of name: [joint positions]");
  if (n.size() > kMaxRobotPostures) {
    Fail(source, "postures: expected at most " + std::to_string(kMaxRobotPostures) +
                     " postures, got " + std::to_string(n.size()));
  }
  for (const auto& kv : n) {
    const std::string name = kv.first.as<std::string>();
    const std::string where = "postures." + name;
    if (!kv.second.IsSequence()) Fail(source, where + ": expected a list of joint positions");
    (*out)[name] = ReadNumbers(kv.second, 0, source, where);
  }
}

Sidecar ParseSidecar(const std::string& yaml, const std::string& source) {
  Sidecar sc;
  sc.source = source;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    Fail(source, std::string("not valid YAML: ") + e.what());
  }
  if (!root || root.IsNull()) return sc;
  CheckKeys(root, {"base", "tip", "home", "postures", "links", "allowed_collisions"}, source,
            "top level");
  if (root["tip"]) sc.tip = root["tip"].as<std::string>();
  if (root["home"]) {
    if (!root["home"].IsSequence()) Fail(source, "home: expected a list of joint positions");
    sc.has_home = true;
    sc.home = ReadNumbers(root["home"], 0, source, "home");
  }
  if (const auto postures = root["postures"]) ReadPostures(postures, source, &sc.postures);
  if (const auto base = root["base"]) {
    CheckKeys(base, {"velocity_limits", "height"}, source, "base");
    if (base["velocity_limits"]) {
      const auto v = ReadNumbers(base["velocity_limits"], 3, source, "base.velocity_limits");
      for (int i = 0; i < 3; ++i) {
        if (!(v[i] > 0)) Fail(source, "base.velocity_limits: limits must be > 0");
      }
      sc.has_limits = true;
      sc.limits = BaseLimits{v[0], v[1], v[2]};
    }
    if (base["height"]) {
      sc.has_height = true;
      sc.height = ReadNumber(base["height"], source, "base.height");
    }
  }
  if (const auto links = root["links"]) {
    if (!links.IsMap()) Fail(source, "links: expected a mapping from link name to settings");
    for (const auto& kv : links) {
      const std::string name = kv.first.as<std::string>();
      const std::string where = "links." + name;
      CheckKeys(kv.second, {"replace_urdf_shapes", "shapes", "segment", "region_box"}, source,
                where);
      SidecarLink l;
      if (kv.second["replace_urdf_shapes"]) {
        l.replace = kv.second["replace_urdf_shapes"].as<bool>();
      }
      if (const auto shapes = kv.second["shapes"]) {
        if (!shapes.IsSequence()) Fail(source, where + ".shapes: expected a list");
        for (std::size_t i = 0; i < shapes.size(); ++i) {
          const std::string w = where + ".shapes[" + std::to_string(i) + "]";
          l.shapes.push_back({name, ReadShape(shapes[i], source, w),
                              ReadOrigin(shapes[i]["origin"], source, w + ".origin")});
        }
      }
      if (const auto seg = kv.second["segment"]) {
        if (!seg.IsSequence() || seg.size() != 2) {
          Fail(source, where + ".segment: expected [[x, y, z], [x, y, z]] in the link frame");
        }
        l.has_segment = true;
        l.segment_start = ReadVec3(seg[0], source, where + ".segment[0]");
        l.segment_end = ReadVec3(seg[1], source, where + ".segment[1]");
      }
      if (kv.second["region_box"]) {
        l.region_box = ReadVec3(kv.second["region_box"], source, where + ".region_box");
        if ((l.region_box.array() <= 0).any()) Fail(source, where + ".region_box: must be > 0");
      }
      sc.links[name] = std::move(l);
    }
  }
  if (const auto allowed = root["allowed_collisions"]) {
    sc.allowed_collisions = ReadAllowedCollisions(allowed, source);
  }
  return sc;
}

std::string ReadFile(const std::string& path, const std::string& what) {
  CheckInputFile(path, kMaxRobotFileBytes, "kMaxRobotFileBytes");
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open " + what + " file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// -------------------------------------------------------------------------- chain extraction
struct LeafInfo {
  urdf::LinkConstSharedPtr link;
  std::vector<urdf::JointConstSharedPtr> moving;  // moving joints root → leaf
};

void CollectLeaves(const urdf::LinkConstSharedPtr& link,
                   std::vector<urdf::JointConstSharedPtr>& moving, std::vector<LeafInfo>* out) {
  if (link->child_joints.empty()) {
    out->push_back({link, moving});
    return;
  }
  for (std::size_t i = 0; i < link->child_joints.size(); ++i) {
    const auto& j = link->child_joints[i];
    const bool m = IsMoving(*j);
    if (m) moving.push_back(j);
    CollectLeaves(link->child_links[i], moving, out);
    if (m) moving.pop_back();
  }
}

std::vector<urdf::LinkConstSharedPtr> PathToRoot(urdf::LinkConstSharedPtr link) {
  std::vector<urdf::LinkConstSharedPtr> path;
  while (link) {
    path.push_back(link);
    link = link->getParent();
  }
  std::reverse(path.begin(), path.end());
  return path;
}

std::string ChooseTip(const urdf::ModelInterface& model, const std::string& source) {
  std::vector<LeafInfo> leaves;
  std::vector<urdf::JointConstSharedPtr> moving;
  CollectLeaves(model.getRoot(), moving, &leaves);
  std::size_t depth = 0;
  for (const auto& l : leaves) depth = std::max(depth, l.moving.size());
  std::vector<const LeafInfo*> deepest;
  for (const auto& l : leaves) {
    if (l.moving.size() == depth) deepest.push_back(&l);
  }
  auto leaf_list = [&]() {
    std::string s;
    for (const auto& l : leaves) {
      s += (s.empty() ? "" : ", ") + l.link->name + " (" + std::to_string(l.moving.size()) +
           " moving joints)";
    }
    return s;
  };
  // All deepest leaves must share their moving joints (e.g. two fixed fingers of one hand).
  for (const auto* l : deepest) {
    if (l->moving != deepest.front()->moving) {
      Fail(source, "the robot branches into several chains of " + std::to_string(depth) +
                       " moving joints; choose one with --tip LINK (leaves: " + leaf_list() + ")");
    }
  }
  // Any moving joint off the chosen chain means a second moving branch.
  std::set<std::string> on_chain;
  for (const auto& j : deepest.front()->moving) on_chain.insert(j->name);
  for (const auto& [name, joint] : model.joints_) {
    if (IsMoving(*joint) && !on_chain.count(name)) {
      Fail(source, "the robot branches: moving joint '" + name +
                       "' is not on the deepest chain; choose the chain with --tip LINK "
                       "(leaves: " +
                       leaf_list() + ")");
    }
  }
  // Tip: deepest common ancestor of the deepest leaves.
  auto common = PathToRoot(deepest.front()->link);
  for (const auto* l : deepest) {
    const auto path = PathToRoot(l->link);
    std::size_t n = 0;
    while (n < common.size() && n < path.size() && common[n] == path[n]) ++n;
    common.resize(n);
  }
  return common.back()->name;
}

void AddUrdfShapes(const urdf::Link& link, const Eigen::Isometry3d& offset, Body* body,
                   std::vector<std::string>* warnings) {
  for (const auto& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    const Eigen::Isometry3d origin = offset * ToIsometry(c->origin);
    switch (c->geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*c->geometry);
        body->shapes.push_back({link.name, "urdf",
                                Shape::Box(0.5 * Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z)),
                                origin});
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(*c->geometry);
        body->shapes.push_back({link.name, "urdf", Shape::Sphere(s.radius), origin});
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& s = static_cast<const urdf::Cylinder&>(*c->geometry);
        body->shapes.push_back({link.name, "urdf", Shape::Cylinder(s.radius, s.length), origin});
        break;
      }
      case urdf::Geometry::MESH:
        warnings->push_back("link '" + link.name +
                            "': mesh collision ignored (give the link a shape in the sidecar)");
        break;
    }
  }
}

// Body-frame bounding box of a body's shapes (empty box when it has none).
Eigen::AlignedBox3d ShapesBox(const Body& body) {
  Eigen::AlignedBox3d box;
  for (const auto& s : body.shapes) {
    const Eigen::AlignedBox3d local = s.shape.BoundingBox();
    for (int c = 0; c < 8; ++c) {
      box.extend(s.origin * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
    }
  }
  return box;
}

void DefaultSegment(Body* body) {
  if (body->shapes.empty()) return;
  const Eigen::AlignedBox3d box = ShapesBox(*body);
  // The midline: through the box centre along its longest axis, shortened by the half-size of
  // the second-longest so the seed stays inside rounded ends.
  const Eigen::Vector3d size = box.sizes();
  int axis = 0;
  size.maxCoeff(&axis);
  Eigen::Vector3d sorted = size;
  std::sort(sorted.data(), sorted.data() + 3);
  const double half = std::max(0.0, 0.5 * (size[axis] - sorted[1]));
  body->segment_start = box.center();
  body->segment_end = box.center();
  body->segment_start[axis] -= half;
  body->segment_end[axis] += half;
  body->segment_source = "default (midline of the shapes' bounding box)";
}

// The paper's box (base or arm link), grown where the body's shapes reach further from the
// segment than the box minus kRegionBoxClearance: pose-independent, since the segment frame's
// across axes turn with the link, b = c cover the largest distance from the segment's line.
void DefaultRegionBox(bool base, Body* body) {
  if (body->shapes.empty()) {
    body->region_box_source = "none (no shape: no region)";
    return;
  }
  const Eigen::Vector3d p1 = body->segment_start, p2 = body->segment_end;
  const double half = 0.5 * (p2 - p1).norm();
  const Eigen::Vector3d mid = 0.5 * (p1 + p2);
  const Eigen::Vector3d d =
      half > 0 ? Eigen::Vector3d((p2 - p1) / (2 * half)) : Eigen::Vector3d::UnitX();
  double beyond = 0.0, across = 0.0;
  for (const auto& s : body->shapes) {
    const Eigen::AlignedBox3d local = s.shape.BoundingBox();
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d x =
          s.origin * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)) - mid;
      const double t = x.dot(d);
      beyond = std::max(beyond, std::abs(t) - half);
      across = std::max(across, (x - t * d).norm());
    }
  }
  const Eigen::Vector3d paper = base ? DefaultBaseRegionBox() : DefaultArmRegionBox();
  const Eigen::Vector3d needed =
      Eigen::Vector3d(beyond, across, across).array() + kRegionBoxClearance;
  body->region_box = paper.cwiseMax(needed);
  body->region_box_source =
      body->region_box == paper
          ? std::string(base ? "default (paper base box)" : "default (paper arm box)")
          : "default (shape extents + clearance)";
}

// urdfdom accepts a link that is the child of two joints, or a joint back to an upper link: its
// link graph then has a cycle, and every walk down the tree would recurse without end (found by
// fuzz_urdf). A tree has one parent joint per link and no link among its own ancestors.
void CheckTree(urdf::ModelInterface& model, const std::string& source) {
  // The graph's shared_ptr cycles would keep the model alive: cut them before throwing.
  auto fail = [&](const std::string& message) {
    for (auto& [name, link] : model.links_) {
      if (link) link->child_links.clear();
    }
    Fail(source, message);
  };
  std::map<std::string, std::string> parent_joint;  // child link -> joint
  for (const auto& [name, joint] : model.joints_) {
    if (!joint) continue;
    const auto [it, fresh] = parent_joint.emplace(joint->child_link_name, name);
    if (!fresh) {
      fail("link '" + joint->child_link_name + "' is the child of two joints ('" + it->second +
           "' and '" + name + "'): the links must form a tree");
    }
  }
  for (const auto& [name, link] : model.links_) {
    std::size_t steps = 0;
    for (auto up = link ? link->getParent() : nullptr; up; up = up->getParent()) {
      if (++steps > model.links_.size() || up->name == name) {
        fail("link '" + name + "' is its own ancestor: the links must form a tree");
      }
    }
  }
}

// TinyXML (under urdfdom) steps over a character by its UTF-8 lead byte's length and reads past
// the end of the text when the last character is cut short (a fuzzer's heap over-read): refuse
// text that is not UTF-8, or holds a NUL byte, before it gets there.
void RequireUtf8Text(const std::string& text, const std::string& source) {
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t len = c >= 0x01 && c < 0x80 ? 1
                            : (c >> 5) == 0x6     ? 2
                            : (c >> 4) == 0xE     ? 3
                            : (c >> 3) == 0x1E    ? 4
                                                  : 0;
    bool ok = len > 0 && i + len <= text.size();
    for (std::size_t k = 1; ok && k < len; ++k) {
      ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    }
    if (!ok) {
      Fail(source, "malformed URDF: not UTF-8 text (byte " + std::to_string(i) +
                       (c == 0 ? " is NUL)" : " starts no complete UTF-8 character)"));
    }
    i += len;
  }
}

urdf::ModelInterfaceSharedPtr ParseUrdf(const std::string& urdf_xml, const std::string& source) {
  RequireUtf8Text(urdf_xml, source);
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(urdf_xml);
  } catch (const std::exception& e) {
    console_bridge::restorePreviousOutputHandler();
    Fail(source, std::string("malformed URDF: ") + e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    Fail(source, "malformed URDF" +
                     (handler.messages().empty() ? std::string() : ": " + handler.messages()));
  }
  if (model->links_.size() > kMaxRobotLinks) {
    Fail(source, "expected at most " + std::to_string(kMaxRobotLinks) +
                     " links (kMaxRobotLinks), got " + std::to_string(model->links_.size()));
  }
  CheckTree(*model, source);
  return model;
}

void CheckSidecarLinks(const Sidecar& sidecar, const urdf::ModelInterface& model) {
  for (const auto& [name, l] : sidecar.links) {
    if (!model.getLink(name)) {
      Fail(sidecar.source, "links." + name + ": the URDF has no link named '" + name + "'");
    }
  }
  for (std::size_t i = 0; i < sidecar.allowed_collisions.size(); ++i) {
    for (const std::string& name :
         {sidecar.allowed_collisions[i].first, sidecar.allowed_collisions[i].second}) {
      if (!model.getLink(name)) {
        Fail(sidecar.source, "allowed_collisions[" + std::to_string(i) +
                                 "]: the URDF has no link named '" + name + "'");
      }
    }
  }
}

// One actuated URDF joint as a chain joint; position limits (not continuous) and a velocity
// limit > 0 cannot be defaulted: the stage bounds come from them.
ChainJoint MakeChainJoint(const urdf::Joint& joint, const Eigen::Isometry3d& origin,
                          const std::string& source) {
  if (joint.type != urdf::Joint::REVOLUTE && joint.type != urdf::Joint::CONTINUOUS &&
      joint.type != urdf::Joint::PRISMATIC) {
    Fail(source, "joint '" + joint.name + "' on the chain is " + UrdfJointTypeName(joint.type) +
                     "; supported: revolute, continuous, prismatic, fixed");
  }
  ChainJoint cj;
  cj.name = joint.name;
  cj.type = joint.type == urdf::Joint::REVOLUTE     ? JointType::kRevolute
            : joint.type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                                                    : JointType::kPrismatic;
  const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
  if (!(axis.norm() > 1e-9)) Fail(source, "joint '" + joint.name + "' has a zero axis");
  cj.axis = axis.normalized();
  cj.origin = origin;
  cj.parent_link = joint.parent_link_name;
  cj.child_link = joint.child_link_name;
  const std::string what = "joint '" + joint.name + "' (" + UrdfJointTypeName(joint.type) + ")";
  if (!joint.limits) {
    Fail(source, what + " has no <limit>: its " +
                     (cj.type == JointType::kContinuous ? "velocity limit" : "position limits") +
                     " cannot be defaulted");
  }
  if (cj.type != JointType::kContinuous) {
    cj.lower = joint.limits->lower;
    cj.upper = joint.limits->upper;
    if (!(cj.lower <= cj.upper)) Fail(source, what + ": lower limit above upper limit");
  }
  if (!(joint.limits->velocity > 0) || !std::isfinite(joint.limits->velocity)) {
    Fail(source, what + ": <limit velocity> must be > 0, got " +
                     std::to_string(joint.limits->velocity) +
                     " (velocity limits come from the URDF, they have no default)");
  }
  cj.velocity = joint.limits->velocity;
  return cj;
}

using LinkBodies =
    std::map<std::string, std::pair<int, Eigen::Isometry3d>>;  // link → (body, offset)

// Walks root … tip, folding fixed joints into the current body; fills joints, bodies and tool.
void BuildChain(const std::vector<urdf::LinkConstSharedPtr>& path, const std::string& source,
                RobotModel* robot, LinkBodies* link_body) {
  robot->bodies.push_back(Body{});
  robot->bodies.back().name = robot->root_link;
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  // current body ← current link
  (*link_body)[robot->root_link] = {0, offset};
  robot->bodies.back().links.push_back({robot->root_link, offset});
  for (std::size_t i = 1; i < path.size(); ++i) {
    const auto joint = path[i]->parent_joint;
    const Eigen::Isometry3d jo = ToIsometry(joint->parent_to_joint_origin_transform);
    if (!IsMoving(*joint)) {
      offset = offset * jo;
    } else {
      robot->joints.push_back(MakeChainJoint(*joint, offset * jo, source));
      robot->bodies.push_back(Body{});
      robot->bodies.back().name = path[i]->name;
      offset = Eigen::Isometry3d::Identity();
    }
    (*link_body)[path[i]->name] = {static_cast<int>(robot->bodies.size()) - 1, offset};
    robot->bodies.back().links.push_back({path[i]->name, offset});
  }
  robot->tool = offset;
}

void IgnoreSubtree(const urdf::LinkConstSharedPtr& link, RobotModel* robot) {
  robot->ignored_links.push_back(link->name);
  for (const auto& c : link->child_links) IgnoreSubtree(c, robot);
}

// Off-path subtrees: fixed ones ride on their parent's body, moving ones are ignored.
void AttachOffPath(const urdf::LinkConstSharedPtr& link, const std::set<std::string>& path_links,
                   RobotModel* robot, LinkBodies* link_body) {
  const auto [body, link_offset] = link_body->at(link->name);
  for (std::size_t i = 0; i < link->child_joints.size(); ++i) {
    const auto& j = link->child_joints[i];
    const auto& child = link->child_links[i];
    if (path_links.count(child->name)) {
      AttachOffPath(child, path_links, robot, link_body);
      continue;
    }
    if (IsMoving(*j)) {
      IgnoreSubtree(child, robot);
      continue;
    }
    const Eigen::Isometry3d o = link_offset * ToIsometry(j->parent_to_joint_origin_transform);
    (*link_body)[child->name] = {body, o};
    robot->bodies[body].links.push_back({child->name, o});
    AttachOffPath(child, path_links, robot, link_body);
  }
}

// Shapes (URDF collisions unless the sidecar replaces them, plus sidecar shapes), segment and
// region box of every body: the sidecar's where it gives them, else the defaults.
void AttachShapes(const urdf::ModelInterface& model, const Sidecar& sidecar, RobotModel* robot) {
  for (std::size_t b = 0; b < robot->bodies.size(); ++b) {
    Body& body = robot->bodies[b];
    for (const auto& lf : body.links) {
      auto it = sidecar.links.find(lf.link);
      if (it == sidecar.links.end() || !it->second.replace) {
        AddUrdfShapes(*model.getLink(lf.link), lf.offset, &body, &robot->warnings);
      }
      if (it == sidecar.links.end()) continue;
      for (const auto& s : it->second.shapes) {
        body.shapes.push_back({lf.link, sidecar.source, s.shape, lf.offset * s.origin});
      }
    }
    DefaultSegment(&body);
    for (const auto& lf : body.links) {
      auto it = sidecar.links.find(lf.link);
      if (it == sidecar.links.end() || !it->second.has_segment) continue;
      body.segment_start = lf.offset * it->second.segment_start;
      body.segment_end = lf.offset * it->second.segment_end;
      body.segment_source = sidecar.source + " (links." + lf.link + ".segment)";
    }
    DefaultRegionBox(b == 0, &body);
    for (const auto& lf : body.links) {
      auto it = sidecar.links.find(lf.link);
      if (it == sidecar.links.end() || !(it->second.region_box.array() > 0).all()) continue;
      body.region_box = it->second.region_box;
      body.region_box_source = sidecar.source + " (links." + lf.link + ".region_box)";
    }
  }
  for (const auto& name : robot->ignored_links) {
    if (sidecar.links.count(name)) {
      robot->warnings.push_back("sidecar shapes of ignored link '" + name + "' are not used");
    }
  }
}

// A sidecar posture: one position per chain joint, each within its joint's limits.
Eigen::VectorXd CheckedPosture(const std::vector<double>& q, const RobotModel& robot,
                               const std::string& from, const std::string& where) {
  if (static_cast<int>(q.size()) != robot.num_joints()) {
    Fail(from, where + ": expected " + std::to_string(robot.num_joints()) + " joint positions (" +
                   robot.name + "), got " + std::to_string(q.size()));
  }
  const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(q.data(), robot.num_joints());
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[i];
    if (v[i] < j.lower || v[i] > j.upper) {
      Fail(from, where + "[" + std::to_string(i) + "]: " + std::to_string(v[i]) +
                     " is outside the limits of " + j.name + " [" + std::to_string(j.lower) + ", " +
                     std::to_string(j.upper) + "]");
    }
  }
  return v;
}

// Base limits, base height and home posture: the sidecar's, else the defaults.
void ApplyRobotSettings(const Sidecar& sidecar, RobotModel* robot) {
  const std::string from = sidecar.source;
  robot->sources.base_limits = sidecar.has_limits ? from : "default (0.5 m/s, 0.5 m/s, 1 rad/s)";
  if (sidecar.has_limits) robot->base_limits = sidecar.limits;
  robot->sources.base_height = sidecar.has_height ? from : "default (0: base frame on the floor)";
  if (sidecar.has_height) robot->base_height = sidecar.height;
  robot->sources.allowed_collisions =
      sidecar.allowed_collisions.empty() ? "default (none beyond the ground truth's own)" : from;
  robot->sources.home = "default (0, or the middle of limits that exclude 0)";
  for (const auto& [name, q] : sidecar.postures) {
    robot->postures[name] = CheckedPosture(q, *robot, from, "postures." + name);
  }
  if (!sidecar.has_home) return;
  robot->home = CheckedPosture(sidecar.home, *robot, from, "home");
  robot->sources.home = from;
}

}  // namespace

RobotModel ParseRobotModel(const std::string& urdf_xml, const std::string& source,
                           const std::string& tip_in, const std::string& sidecar_yaml,
                           const std::string& sidecar_source) {
  const urdf::ModelInterfaceSharedPtr model = ParseUrdf(urdf_xml, source);
  const Sidecar sidecar =
      sidecar_yaml.empty() ? Sidecar{} : ParseSidecar(sidecar_yaml, sidecar_source);
  CheckSidecarLinks(sidecar, *model);

  RobotModel robot;
  robot.name = model->getName();
  robot.allowed_collisions = sidecar.allowed_collisions;
  robot.source = source;
  robot.root_link = model->getRoot()->name;
  std::string tip = tip_in;
  robot.sources.tip = "option";
  if (tip.empty()) {
    tip = sidecar.tip;
    robot.sources.tip = sidecar.source;
  }
  if (tip.empty()) {
    tip = ChooseTip(*model, source);
    robot.sources.tip = "default (the deepest chain)";
  }
  urdf::LinkConstSharedPtr tip_link = model->getLink(tip);
  if (!tip_link) Fail(source, "tip link '" + tip + "' does not exist");
  robot.tip_link = tip;

  const auto path = PathToRoot(tip_link);  // root … tip
  std::set<std::string> path_links;
  for (const auto& l : path) path_links.insert(l->name);
  LinkBodies link_body;
  BuildChain(path, source, &robot, &link_body);
  AttachOffPath(model->getRoot(), path_links, &robot, &link_body);
  if (!robot.ignored_links.empty()) {
    std::string list;
    for (const auto& l : robot.ignored_links) list += (list.empty() ? "" : ", ") + l;
    robot.warnings.push_back("links off the chosen chain behind moving joints are ignored: " +
                             list);
  }
  AttachShapes(*model, sidecar, &robot);
  if (robot.bodies[0].shapes.empty()) {
    robot.warnings.push_back("the base (root link '" + robot.root_link +
                             "') has no collision shape: it gets no region and nothing keeps "
                             "it off obstacles (give it a <collision> box or a sidecar shape)");
  }
  ApplyRobotSettings(sidecar, &robot);
  return robot;
}

RobotModel LoadRobotModel(const std::string& urdf_path, const RobotLoadOptions& options) {
  const std::string xml = ReadFile(urdf_path, "URDF");
  std::string sidecar_path = options.sidecar;
  if (sidecar_path.empty()) {
    std::string stem = urdf_path;
    if (stem.size() > 5 && stem.substr(stem.size() - 5) == ".urdf") stem.resize(stem.size() - 5);
    const std::string candidate = stem + ".sidecar.yaml";
    if (std::ifstream(candidate).good()) sidecar_path = candidate;
  } else if (sidecar_path == "none") {
    sidecar_path.clear();
  }
  const std::string sidecar = sidecar_path.empty() ? "" : ReadFile(sidecar_path, "sidecar");
  return ParseRobotModel(xml, urdf_path, options.tip, sidecar, sidecar_path);
}

}  // namespace spatialchain
