#include "spatialchain/formulation/urdf_collision.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>
#include <urdf_parser/urdf_parser.h>

#include "spatialchain/formulation/kinematics.h"

#include "urdf_pose.h"

namespace spatialchain {

struct PieceGeometry {
  std::shared_ptr<fcl::CollisionGeometryd> fcl;
};

namespace {

using internal::ToIsometry;

fcl::Transform3d ToFcl(const Eigen::Isometry3d& T) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = T.linear();
  out.translation() = T.translation();
  return out;
}

std::shared_ptr<const PieceGeometry> Wrap(std::shared_ptr<fcl::CollisionGeometryd> g) {
  auto out = std::make_shared<PieceGeometry>();
  out->fcl = std::move(g);
  return out;
}

// The piece of one <collision> element, or false (with a warning) when it is not checked.
bool MakePiece(const urdf::Collision& c, const std::string& link, CollisionPiece* piece,
               std::vector<std::string>* warnings) {
  switch (c.geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*c.geometry);
      *piece = BoxPiece(0.5 * Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z));
      return true;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(*c.geometry);
      piece->kind = PieceKind::kSphere;
      piece->radius = s.radius;
      piece->geometry = Wrap(std::make_shared<fcl::Sphered>(s.radius));
      piece->bound_radius = s.radius;
      return true;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& s = static_cast<const urdf::Cylinder&>(*c.geometry);
      piece->kind = PieceKind::kCylinder;
      piece->radius = s.radius;
      piece->half_length = 0.5 * s.length;
      piece->geometry = Wrap(std::make_shared<fcl::Cylinderd>(s.radius, s.length));
      piece->bound_radius = std::hypot(s.radius, 0.5 * s.length);
      return true;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*c.geometry);
      // No mesh loader (assimp) is a dependency of this build: say so rather than guess.
      warnings->push_back("link '" + link + "': mesh collision '" + m.filename +
                          "' not checked (no mesh loader in this build)");
      return false;
    }
  }
  return false;
}

std::pair<std::string, std::string> Sorted(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

// Allowed pairs: adjacent links (any joint), pairs within tolerance at the neutral pose, sidecar.
std::set<std::pair<std::string, std::string>> AllowedPairs(const RobotModel& robot,
                                                           const urdf::ModelInterface& urdf,
                                                           const UrdfCollision& m,
                                                           double tolerance) {
  std::set<std::pair<std::string, std::string>> allowed;
  for (const auto& [name, joint] : urdf.joints_) {
    allowed.insert(Sorted(joint->parent_link_name, joint->child_link_name));
  }
  for (const auto& [a, b] : robot.allowed_collisions) allowed.insert(Sorted(a, b));
  std::vector<Eigen::Isometry3d> bodies, poses;
  ForwardKinematics(robot, ChainConfiguration::Neutral(robot), &bodies, nullptr);
  m.Place(bodies, &poses);
  for (std::size_t i = 0; i < m.pieces.size(); ++i) {
    for (std::size_t j = i + 1; j < m.pieces.size(); ++j) {
      const CollisionPiece& a = m.pieces[i];
      const CollisionPiece& b = m.pieces[j];
      if (a.body == b.body) continue;
      if (PieceDistance(a, poses[i], b, poses[j]) <= tolerance) {
        allowed.insert(Sorted(m.links[a.link], m.links[b.link]));
      }
    }
  }
  return allowed;
}

// The pieces of every chain link that has collision elements.
void ReadPieces(const RobotModel& robot, const urdf::ModelInterface& urdf, UrdfCollision* m) {
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    for (const Body::LinkFrame& lf : robot.bodies[b].links) {
      const urdf::LinkConstSharedPtr link = urdf.getLink(lf.link);
      if (!link) throw std::invalid_argument(robot.source + ": no URDF link '" + lf.link + "'");
      int index = -1;
      for (const auto& c : link->collision_array) {
        if (!c || !c->geometry) continue;
        CollisionPiece p;
        if (!MakePiece(*c, lf.link, &p, &m->warnings)) continue;
        if (index < 0) {
          index = static_cast<int>(m->links.size());
          m->links.push_back(lf.link);
          m->link_body.push_back(robot.bodies[b].name);
        }
        p.body = static_cast<int>(b);
        p.link = index;
        p.origin = lf.offset * ToIsometry(c->origin);
        m->pieces.push_back(std::move(p));
      }
    }
  }
  for (const std::string& name : robot.ignored_links) {
    const urdf::LinkConstSharedPtr link = urdf.getLink(name);
    if (link && !link->collision_array.empty()) {
      m->warnings.push_back("link '" + name + "' is off the chain: not checked");
    }
  }
}

}  // namespace

double CollisionPiece::LowestZ(const Eigen::Isometry3d& pose) const {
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

CollisionPiece BoxPiece(const Eigen::Vector3d& half) {
  CollisionPiece p;
  p.kind = PieceKind::kBox;
  p.half = half;
  const Eigen::Vector3d size = 2.0 * half;
  p.geometry = Wrap(std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z()));
  p.bound_radius = half.norm();
  return p;
}

double PieceDistance(const CollisionPiece& a, const Eigen::Isometry3d& pa, const CollisionPiece& b,
                     const Eigen::Isometry3d& pb) {
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  return fcl::distance(a.geometry->fcl.get(), ToFcl(pa), b.geometry->fcl.get(), ToFcl(pb), request,
                       result);
}

void UrdfCollision::Place(const std::vector<Eigen::Isometry3d>& bodies,
                          std::vector<Eigen::Isometry3d>* poses) const {
  poses->resize(pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    (*poses)[i] = bodies[static_cast<std::size_t>(pieces[i].body)] * pieces[i].origin;
  }
}

UrdfCollision LoadUrdfCollision(const RobotModel& robot, const std::string& urdf_xml,
                                double tolerance) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(urdf_xml);
  if (!urdf) throw std::invalid_argument(robot.source + ": collision geometry: malformed URDF");
  UrdfCollision m;
  ReadPieces(robot, *urdf, &m);
  const auto allowed = AllowedPairs(robot, *urdf, m, tolerance);
  m.allowed.assign(allowed.begin(), allowed.end());
  for (std::size_t i = 0; i < m.pieces.size(); ++i) {
    for (std::size_t j = i + 1; j < m.pieces.size(); ++j) {
      const CollisionPiece& a = m.pieces[i];
      const CollisionPiece& b = m.pieces[j];
      // Pieces of one body never move relative to each other.
      if (a.body == b.body || allowed.count(Sorted(m.links[a.link], m.links[b.link]))) continue;
      m.self_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  }
  return m;
}

std::string ReadUrdfText(const RobotModel& robot) {
  std::ifstream in(robot.source);
  if (!in) throw std::invalid_argument(robot.source + ": cannot open the URDF");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace spatialchain
