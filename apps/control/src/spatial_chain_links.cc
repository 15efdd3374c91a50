// SpatialChainController's link regions and their collision constraints: the shapes kept inside
// each region, the regions of this tick, their planes (floor, base) and the constraints updated
// in place, relaxed where a link already crosses its region.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "spatial_chain_impl.h"
#include "spatial_chain_test_hooks.h"
#include "spatialchain/control/base_clearance.h"
#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {
namespace internal {

// Found by model, not by name, since a name is a string built per call.
void CollisionRows(const StagewiseProblem& problem,
                   const std::vector<SpatialChainTask::KnotConstraint>& models,
                   std::vector<std::pair<int, int>>* out) {
  out->clear();
  int row = 0;
  const int n = problem.num_stages();
  auto ours = [&](const ConstraintModel* c) {
    return std::any_of(models.begin(), models.end(),
                       [&](const auto& m) { return m.constraint.get() == c; });
  };
  for (int k = 0; k <= n; ++k) {
    const auto& stage = k < n ? problem.stage(k).constraints : problem.terminal().constraints;
    for (const auto& c : stage) {
      if (c->nc() > 0 && ours(c.get())) out->emplace_back(row, c->nc());
      row += c->nc();
    }
  }
}

double CollisionViolation(const std::vector<std::pair<int, int>>& rows, const ProblemData& data) {
  double v = 0.0;
  for (const auto& [row, count] : rows) {
    v = std::max(v, data.constraints.segment(row, count).maxCoeff());
  }
  return v;
}

}  // namespace internal

namespace {

// Balls (body frame) whose hull holds a body's shapes: generators where the shape has them
// exactly (box corners, capsule ends, …), else the corners of its bounding box.
void KeepBalls(const Body& body, Eigen::Matrix3Xd* points, Eigen::VectorXd* radii) {
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> rs;
  for (const PlacedShape& ps : body.shapes) {
    Eigen::Matrix3Xd g;
    double r = 0.0;
    if (!ps.shape.Generators(&g, &r)) {
      const Eigen::AlignedBox3d bb = ps.shape.BoundingBox();
      g.resize(3, 8);
      for (int c = 0; c < 8; ++c) {
        g.col(c) = bb.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      }
      r = 0.0;
    }
    for (int i = 0; i < g.cols(); ++i) {
      pts.push_back(ps.origin * Eigen::Vector3d(g.col(i)));
      rs.push_back(r);
    }
  }
  points->resize(3, static_cast<int>(pts.size()));
  radii->resize(static_cast<int>(rs.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    points->col(static_cast<int>(i)) = pts[i];
    (*radii)[static_cast<int>(i)] = rs[i];
  }
}

}  // namespace

void SpatialChainController::Impl::PrepareBodies() {
  for (const Body& body : robot.bodies) {
    Eigen::Matrix3Xd kp;
    Eigen::VectorXd kr;
    KeepBalls(body, &kp, &kr);
    if (&body == &robot.bodies.front()) {
      for (int i = 0; i < kp.cols(); ++i) {
        base_radius = std::max(base_radius, kp.col(i).head<2>().norm() + kr[i]);
        base_top = std::max(base_top, kp(2, i) + kr[i]);
        base_box.extend(kp.col(i) + Eigen::Vector3d::Constant(kr[i]));
        base_box.extend(kp.col(i) - Eigen::Vector3d::Constant(kr[i]));
      }
    }
    keep_points.push_back(kp);
    keep_radii.push_back(kr);
    alpha_models.push_back(body.shapes.empty()
                               ? nullptr
                               : std::make_shared<const AlphaModel>(body.shapes, settings.alpha));
  }
  ChooseClearOfBase();
}

// Arm bodies farther than kAttachedGap from the base's box at home get the base plane; nearer
// ones sit on the base by design (the mount, the shoulder) and move about it, not towards it.
void SpatialChainController::Impl::ChooseClearOfBase() {
  constexpr double kAttachedGap = 0.05;
  clear_of_base.assign(robot.bodies.size(), 0);
  if (base_box.isEmpty()) return;
  std::vector<Eigen::Isometry3d> home;
  Eigen::Isometry3d home_tool;
  ForwardKinematics(robot, ChainConfiguration::Neutral(robot), &home, &home_tool);
  for (std::size_t b = 1; b < robot.bodies.size(); ++b) {
    if (keep_points[b].cols() == 0) continue;
    const internal::BasePlane p =
        internal::ClosestBasePlane(base_box, home[0], home[b] * keep_points[b], keep_radii[b], 0.0);
    clear_of_base[b] = p.separation > kAttachedGap;
  }
}

// Regions around every shaped link's skeleton at the measured pose.
bool SpatialChainController::Impl::BuildRegions(const ChainConfiguration& measured,
                                                ControlCommand* cmd) {
  ForwardKinematics(robot, measured, &bodies, &tool);
  // The seeds are filled in place: the same shaped bodies every tick, their storage kept.
  std::size_t count = 0;
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    if (!alpha_models[b]) continue;
    const Body& body = robot.bodies[b];
    if (seeds.size() <= count) {
      seeds.emplace_back();
      seed_body.push_back(0);
    }
    LinkSeed& seed = seeds[count];
    seed_body[count++] = static_cast<int>(b);
    seed.p1 = bodies[b] * body.segment_start;
    seed.p2 = bodies[b] * body.segment_end;
    seed.box = (body.region_box.array() > 0).all() ? body.region_box
               : b == 0                            ? BaseRegionBox()
                                                   : ArmRegionBox();
    if ((seed.p2 - seed.p1).norm() < kPointSeedLength) seed.box.x() = std::max(seed.box.x(), 0.05);
    if (settings.keep_link_inside) {
      // bodies[b] * keep_points[b] as Eigen's Transform product computes it, in kept storage.
      seed.keep_points = bodies[b].translation().replicate(1, keep_points[b].cols());
      seed.keep_points.noalias() += bodies[b].linear() * keep_points[b];
      seed.keep_radii = keep_radii[b];
    }
  }
  seeds.resize(count);
  seed_body.resize(count);
  try {
    builder.BuildAll(tree, seeds, &regions);
  } catch (const std::exception& e) {
    cmd->reason = std::string("regions failed: ") + e.what();
    return false;
  }
  cmd->region_clearance = std::numeric_limits<double>::infinity();
  for (const Region& r : regions) {
    cmd->clamped_planes += r.clamped_planes;
    cmd->region_clearance = std::min(cmd->region_clearance, r.min_clearance);
  }
  return true;
}

namespace {

// Room for `rows` planes in *A, *b, grown to twice that when short (kept across ticks).
void ReservePlanes(int rows, Eigen::MatrixX3d* A, Eigen::VectorXd* b) {
  if (A->rows() >= rows) return;
  A->resize(2 * rows, 3);
  b->resize(2 * rows);
}

// Face slots of a link's new collision constraint: its region's faces with room to spare, so
// that the next ticks' regions fit in place.
int FaceCapacity(int rows) {
  const int slack = internal::spatial_chain_test_hooks.face_slack;
  return rows + (slack >= 0 ? slack : std::max(8, rows / 2));
}

}  // namespace

// A link's region for its collision rows into out->A, b, center, rows: the free region, for arm
// links cut by the floor (z ≥ floor_margin) and, for those clear of the base at home, by the
// base plane. Validated as ConvexRegion::FromHalfspaces (throws its reason).
void SpatialChainController::Impl::LinkRegion(const Region& r, int b, LinkConstraint* out) const {
  const bool floor = b != 0 && settings.floor_margin >= 0.0;
  const bool base = b != 0 && settings.base_clearance >= 0.0 && clear_of_base[b];
  const int rows = static_cast<int>(r.A.rows()) + floor + base;
  ReservePlanes(rows, &out->A, &out->b);
  auto A = out->A.topRows(rows);
  auto rhs = out->b.head(rows);
  A.topRows(r.A.rows()) = r.A;
  rhs.head(r.b.size()) = r.b;
  out->rows = rows;
  Eigen::Vector3d& center = out->center;
  center = r.center;
  int row = static_cast<int>(r.A.rows());
  if (floor) {
    A.row(row) = Eigen::RowVector3d(0.0, 0.0, -1.0);
    rhs[row++] = -settings.floor_margin;
    center.z() = std::max(center.z(), settings.floor_margin + 1e-3);  // strictly inside
  }
  if (base) {
    // bodies[b] * keep_points[b] as Eigen's Transform product computes it, into kept storage.
    Eigen::Matrix3Xd& points = out->points;
    points = bodies[b].translation().replicate(1, keep_points[b].cols());
    points.noalias() += bodies[b].linear() * keep_points[b];
    // What the base can move, relative to the link, until the next command takes effect.
    double reach = 0.0;
    for (int i = 0; i < points.cols(); ++i) {
      reach = std::max(reach, (points.col(i) - bodies[0].translation()).head<2>().norm());
    }
    const BaseLimits& l = robot.base_limits;
    const double sweep =
        settings.dt * (1 + settings.command_delay_steps) * (std::hypot(l.vx, l.vy) + l.wz * reach);
    const internal::BasePlane p = internal::ClosestBasePlane(
        base_box, bodies[0], points, keep_radii[b], settings.base_clearance + sweep, &out->local);
    A.row(row) = -p.normal.transpose();
    rhs[row] = -p.offset;
    if (p.normal.dot(center) <= p.offset + 1e-3) {
      // The centre is cut off: the centroid (allocates; rare).
      center = ConvexRegion::FromHalfspaces(A, rhs).center;
      return;
    }
  }
  std::string why;
  if (!IsValidRegion(A, rhs, center, &why)) throw std::invalid_argument(why);
}

// The link's region into its constraint in place, or (none yet, or more faces than it has
// slots for) into a new one, which makes the next problem a new build.
void SpatialChainController::Impl::UpdateLinkConstraint(int b, int knot,
                                                        LinkConstraint* link) const {
  const auto A = link->A.topRows(link->rows);
  const auto rhs = link->b.head(link->rows);
  if (link->relaxed) {
    link->relaxation.setZero();
    link->model->SetRelaxation(link->relaxation);
    link->relaxed = false;
  }
  if (link->model && link->model->SetRegion(A, rhs, link->center)) return;
  CollisionConstraintOptions o = collision;
  o.face_capacity = FaceCapacity(link->rows);
  link->model = MakeCollisionConstraint(alpha_models[b], ConvexRegion{A, rhs, link->center},
                                        ChainConstraintNu(robot, knot), o);
  link->data = link->model->CreateData();
  link->relaxation = Eigen::VectorXd::Zero(link->model->nc());
}

bool SpatialChainController::Impl::AddCollisionConstraints(ControlCommand* cmd) {
  links.resize(seeds.size());
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    const Region& r = regions[s];
    const int b = seed_body[s];
    if (!r.usable()) {
      ++cmd->unusable_regions;
      cmd->reason = "no free region for " + robot.bodies[b].name + ": " + ToString(r.status) +
                    (r.message.empty() ? "" : " (" + r.message + ")");
      return false;
    }
    const int knot = RobotModel::BodyKnot(b);
    try {
      LinkRegion(r, b, &links[s]);
      UpdateLinkConstraint(b, knot, &links[s]);
      task.constraints.push_back({knot, links[s].model});
    } catch (const std::exception& e) {
      cmd->reason = "region of " + robot.bodies[b].name + " rejected: " + e.what();
      return false;
    }
  }
  return true;
}

// A link may already cross its freshly built region (an obstacle moved into it, or the
// regions keep the skeleton inside, not always the whole shape). Those rows are relaxed to
// (1 − recovery) of their present values: the link must win back that share of the lost
// clearance this tick (recovery 0: it may only not cross any further), and standing still
// is no worse than now.
void SpatialChainController::Impl::RelaxCrossedLinks(double recovery, ControlCommand* cmd) {
  const int n = robot.num_stages();
  ProblemData& standing = *data;
  zero.setZero(n);
  Evaluate(chain->problem(), zero, &standing, false);
  cmd->relaxed_links = 0;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    LinkConstraint& link = links[s];
    const int knot = task.constraints[s].knot;
    link.model->Calc(link.data.get(), standing.xs[knot], zero.head(link.model->nu()));
    const Eigen::VectorXd& c = link.data->c;
    if (c.maxCoeff() <= 0.0) continue;
    link.relaxation = (1.0 - recovery) * c.cwiseMax(0.0);
    link.model->SetRelaxation(link.relaxation);
    link.relaxed = true;
    ++cmd->relaxed_links;
  }
}

}  // namespace spatialchain
