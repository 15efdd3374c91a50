#include "ground_truth_model.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>
#include <urdf_parser/urdf_parser.h>

#include "spatialchain/formulation/kinematics.h"

namespace spatialchain::gt {
namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

// The piece of one <collision> element, or false (with a warning) when it is not checked.
bool MakePiece(const urdf::Collision& c, const std::string& link, Piece* piece,
               std::vector<std::string>* warnings) {
  switch (c.geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*c.geometry);
      piece->kind = PieceKind::kBox;
      piece->half = 0.5 * Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      piece->geometry = std::make_shared<fcl::Boxd>(b.dim.x, b.dim.y, b.dim.z);
      piece->bound_radius = piece->half.norm();
      return true;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(*c.geometry);
      piece->kind = PieceKind::kSphere;
      piece->radius = s.radius;
      piece->geometry = std::make_shared<fcl::Sphered>(s.radius);
      piece->bound_radius = s.radius;
      return true;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& s = static_cast<const urdf::Cylinder&>(*c.geometry);
      piece->kind = PieceKind::kCylinder;
      piece->radius = s.radius;
      piece->half_length = 0.5 * s.length;
      piece->geometry = std::make_shared<fcl::Cylinderd>(s.radius, s.length);
      piece->bound_radius = std::hypot(s.radius, 0.5 * s.length);
      return true;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*c.geometry);
      // No mesh loader (assimp) is a dependency of this build: say so rather than guess.
      warnings->push_back("link '" + link + "': mesh collision '" + m.filename +
                          "' not checked by the ground truth (no mesh loader in this build)");
      return false;
    }
  }
  return false;
}

// Bounds on the distance between consecutive body origins (|joint offset| + prismatic travel).
std::vector<double> ChainSegments(const RobotModel& robot) {
  std::vector<double> seg;
  for (const ChainJoint& j : robot.joints) {
    double travel = 0.0;
    if (j.type == JointType::kPrismatic) {
      travel = std::max(std::abs(j.lower), std::abs(j.upper));
      if (!std::isfinite(travel)) {
        throw std::invalid_argument("ground truth: prismatic joint '" + j.name +
                                    "' has no finite limits; its motion bound is undefined");
      }
    }
    seg.push_back(j.origin.translation().norm() + travel);
  }
  return seg;
}

// Lever arms (see Piece): a point at distance `reach` from its body origin is within
// Σ segments of the origin of every earlier body, hence of every earlier joint axis.
void SetLevers(const RobotModel& robot, const std::vector<double>& seg, Piece* p) {
  const double reach = p->origin.translation().norm() + p->bound_radius;
  p->levers = Eigen::VectorXd::Zero(robot.num_joints());
  double from_body = reach;  // bound on the distance from the origin of body k to the point
  for (int k = p->body - 1; k >= 0; --k) {
    // Joint k moves body k+1 (whose origin is on joint k's axis).
    p->levers[k] = robot.joints[k].type == JointType::kPrismatic ? 1.0 : from_body;
    from_body += seg[k];
  }
  p->yaw_lever = from_body;
}

std::pair<std::string, std::string> Sorted(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

// Allowed pairs: adjacent links (any joint), pairs within tolerance at the neutral pose, sidecar.
std::set<std::pair<std::string, std::string>> AllowedPairs(const RobotModel& robot,
                                                           const urdf::ModelInterface& urdf,
                                                           const TruthModel& m, double tolerance) {
  std::set<std::pair<std::string, std::string>> allowed;
  for (const auto& [name, joint] : urdf.joints_) {
    allowed.insert(Sorted(joint->parent_link_name, joint->child_link_name));
  }
  for (const auto& [a, b] : robot.allowed_collisions) allowed.insert(Sorted(a, b));
  std::vector<Eigen::Isometry3d> bodies;
  ForwardKinematics(robot, ChainConfiguration::Neutral(robot), &bodies, nullptr);
  for (std::size_t i = 0; i < m.pieces.size(); ++i) {
    for (std::size_t j = i + 1; j < m.pieces.size(); ++j) {
      const Piece& a = m.pieces[i];
      const Piece& b = m.pieces[j];
      if (a.body == b.body) continue;
      if (PieceDistance(a, bodies[a.body] * a.origin, b, bodies[b.body] * b.origin) <= tolerance) {
        allowed.insert(Sorted(m.links[a.link], m.links[b.link]));
      }
    }
  }
  return allowed;
}

}  // namespace

fcl::Transform3d ToFcl(const Eigen::Isometry3d& T) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = T.linear();
  out.translation() = T.translation();
  return out;
}

double Piece::LowestZ(const Eigen::Isometry3d& pose) const {
  const Eigen::Matrix3d& R = pose.linear();
  const double z = pose.translation().z();
  switch (kind) {
    case PieceKind::kBox:
      return z - (R.row(2).cwiseAbs().transpose().cwiseProduct(half)).sum();
    case PieceKind::kSphere:
      return z - radius;
    case PieceKind::kCylinder: {
      const double az = std::min(1.0, std::abs(R(2, 2)));
      return z - az * half_length - radius * std::sqrt(1.0 - az * az);
    }
  }
  return z;
}

double PieceDistance(const Piece& a, const Eigen::Isometry3d& pa, const Piece& b,
                     const Eigen::Isometry3d& pb) {
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  return fcl::distance(a.geometry.get(), ToFcl(pa), b.geometry.get(), ToFcl(pb), request, result);
}

TruthModel BuildTruthModel(const RobotModel& robot, const std::string& urdf_xml, double tolerance) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(urdf_xml);
  if (!urdf) throw std::invalid_argument(robot.source + ": ground truth: malformed URDF");
  const std::vector<double> seg = ChainSegments(robot);
  TruthModel m;
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    for (const Body::LinkFrame& lf : robot.bodies[b].links) {
      const urdf::LinkConstSharedPtr link = urdf->getLink(lf.link);
      if (!link) throw std::invalid_argument(robot.source + ": no URDF link '" + lf.link + "'");
      int index = -1;
      for (const auto& c : link->collision_array) {
        if (!c || !c->geometry) continue;
        Piece p;
        if (!MakePiece(*c, lf.link, &p, &m.warnings)) continue;
        if (index < 0) {
          index = static_cast<int>(m.links.size());
          m.links.push_back(lf.link);
          m.link_body.push_back(robot.bodies[b].name);
        }
        p.body = static_cast<int>(b);
        p.link = index;
        p.origin = lf.offset * ToIsometry(c->origin);
        SetLevers(robot, seg, &p);
        m.pieces.push_back(std::move(p));
      }
    }
  }
  for (const std::string& name : robot.ignored_links) {
    const urdf::LinkConstSharedPtr link = urdf->getLink(name);
    if (link && !link->collision_array.empty()) {
      m.warnings.push_back("link '" + name + "' is off the chain: not checked by the ground truth");
    }
  }
  const auto allowed = AllowedPairs(robot, *urdf, m, tolerance);
  m.allowed.assign(allowed.begin(), allowed.end());
  for (std::size_t i = 0; i < m.pieces.size(); ++i) {
    for (std::size_t j = i + 1; j < m.pieces.size(); ++j) {
      const Piece& a = m.pieces[i];
      const Piece& b = m.pieces[j];
      // Pieces of one body never move relative to each other.
      if (a.body == b.body || allowed.count(Sorted(m.links[a.link], m.links[b.link]))) continue;
      m.self_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  }
  return m;
}

}  // namespace spatialchain::gt
