#include "spatialchain/formulation/sphere_set.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace spatialchain {
namespace {

// Spheres covering the box [centre ± half] of the shape frame, on the coarsest grid whose
// excess is at most max_excess.
void GridSpheres(const PlacedShape& ps, int body, double max_excess, int max_cells,
                 std::vector<BodySphere>* out) {
  const Eigen::AlignedBox3d box = ps.shape.BoundingBox();
  const Eigen::Vector3d half = 0.5 * box.sizes(), centre = box.center();
  // The fewest cells that meet the excess (then the smallest radius): a search over the grid
  // counts, small enough to be exhaustive.
  Eigen::Vector3i n(0, 0, 0);
  double best_r = 0.0;
  for (int i = 1; i <= max_cells; ++i) {
    for (int j = 1; i * j <= max_cells; ++j) {
      for (int k = 1; i * j * k <= max_cells; ++k) {
        const Eigen::Vector3d c = half.cwiseQuotient(Eigen::Vector3d(i, j, k));
        if (c.norm() - c.minCoeff() > max_excess) continue;
        const int cells = i * j * k, best = n.prod();
        if (best == 0 || cells < best || (cells == best && c.norm() < best_r)) {
          n << i, j, k;
          best_r = c.norm();
        }
      }
    }
  }
  if (n.prod() == 0) {
    std::ostringstream os;
    os << "Ocs2SphereApproximation: shape of link '" << ps.link << "' needs more than " << max_cells
       << " spheres for max_excess " << max_excess;
    throw std::invalid_argument(os.str());
  }
  auto cell = [&]() { return Eigen::Vector3d(half.cwiseQuotient(n.cast<double>())); };
  const Eigen::Vector3d c = cell();
  for (int i = 0; i < n.x(); ++i) {
    for (int j = 0; j < n.y(); ++j) {
      for (int k = 0; k < n.z(); ++k) {
        const Eigen::Vector3d local =
            centre - half + c.cwiseProduct(Eigen::Vector3d(2 * i + 1, 2 * j + 1, 2 * k + 1));
        out->push_back({body, ps.origin * local, c.norm()});
      }
    }
  }
}

// Points and a radius whose balls cover the shape, in the body frame.
void CoveringPoints(const PlacedShape& ps, std::vector<Eigen::Vector3d>* points,
                    std::vector<double>* radii) {
  Eigen::Matrix3Xd gen;
  double r = 0.0;
  if (!ps.shape.Generators(&gen, &r)) {
    const Eigen::AlignedBox3d box = ps.shape.BoundingBox();
    gen.resize(3, 8);
    for (int c = 0; c < 8; ++c) {
      gen.col(c) = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    }
    r = 0.0;
  }
  for (int c = 0; c < gen.cols(); ++c) {
    points->push_back(ps.origin * Eigen::Vector3d(gen.col(c)));
    radii->push_back(r);
  }
}

BodySphere BoundingSphere(int body, const std::vector<Eigen::Vector3d>& points,
                          const std::vector<double>& radii) {
  Eigen::AlignedBox3d box;
  for (std::size_t i = 0; i < points.size(); ++i) {
    box.extend(points[i] + Eigen::Vector3d::Constant(radii[i]));
    box.extend(points[i] - Eigen::Vector3d::Constant(radii[i]));
  }
  BodySphere s{body, box.center(), 0.0};
  for (std::size_t i = 0; i < points.size(); ++i) {
    s.radius = std::max(s.radius, (points[i] - s.centre).norm() + radii[i]);
  }
  return s;
}

// Two spheres, one per half of the shape's bounding box cut across its longest axis.
void HalfBoxSpheres(const PlacedShape& ps, int body, std::vector<BodySphere>* out) {
  const Eigen::AlignedBox3d box = ps.shape.BoundingBox();
  Eigen::Vector3d half = 0.5 * box.sizes();
  int axis;
  half.maxCoeff(&axis);
  half[axis] *= 0.5;
  for (double side : {-1.0, 1.0}) {
    Eigen::Vector3d c = box.center();
    c[axis] += side * half[axis];
    out->push_back({body, ps.origin * c, half.norm()});
  }
}

}  // namespace

std::vector<BodySphere> SphereSet::OfBody(int body) const {
  std::vector<BodySphere> out;
  for (const auto& s : spheres) {
    if (s.body == body) out.push_back(s);
  }
  return out;
}

bool Ocs2SphereOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(max_excess_base > 0.0) || !std::isfinite(max_excess_base)) {
    return fail("max_excess_base must be finite and > 0, got " + std::to_string(max_excess_base));
  }
  if (!(max_excess_arm > 0.0) || !std::isfinite(max_excess_arm)) {
    return fail("max_excess_arm must be finite and > 0, got " + std::to_string(max_excess_arm));
  }
  if (max_cells_per_shape < 1) {
    return fail("max_cells_per_shape must be >= 1, got " + std::to_string(max_cells_per_shape));
  }
  return true;
}

SphereSet Ocs2SphereApproximation(const RobotModel& robot, const Ocs2SphereOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("Ocs2SphereApproximation: " + why);
  SphereSet set;
  set.method = "ocs2";
  for (int b = 0; b < static_cast<int>(robot.bodies.size()); ++b) {
    const double excess = b == 0 ? options.max_excess_base : options.max_excess_arm;
    for (const PlacedShape& ps : robot.bodies[b].shapes) {
      if (ps.shape.kind() == ShapeKind::kSphere) {
        set.spheres.push_back({b, ps.origin.translation(), ps.shape.radius()});
        continue;
      }
      GridSpheres(ps, b, excess, options.max_cells_per_shape, &set.spheres);
    }
  }
  return set;
}

SphereSet RoughSphereApproximation(const RobotModel& robot) {
  SphereSet set;
  set.method = "rough";
  for (int b = 0; b < static_cast<int>(robot.bodies.size()); ++b) {
    const auto& shapes = robot.bodies[b].shapes;
    if (shapes.empty()) continue;
    if (b > 0) {
      std::vector<Eigen::Vector3d> points;
      std::vector<double> radii;
      for (const PlacedShape& ps : shapes) CoveringPoints(ps, &points, &radii);
      set.spheres.push_back(BoundingSphere(b, points, radii));
      continue;
    }
    // Base: the largest shape (the chassis) as two half-boxes, the others one sphere each.
    std::size_t largest = 0;
    for (std::size_t i = 1; i < shapes.size(); ++i) {
      if (shapes[i].shape.BoundingBox().volume() > shapes[largest].shape.BoundingBox().volume()) {
        largest = i;
      }
    }
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      if (i == largest) {
        HalfBoxSpheres(shapes[i], b, &set.spheres);
        continue;
      }
      std::vector<Eigen::Vector3d> points;
      std::vector<double> radii;
      CoveringPoints(shapes[i], &points, &radii);
      set.spheres.push_back(BoundingSphere(b, points, radii));
    }
  }
  return set;
}

}  // namespace spatialchain
