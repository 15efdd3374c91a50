#include "spatialchain/regions/region_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "spatialchain/regions/polytope.h"

namespace spatialchain {

namespace {

// Inside test of the ellipsoid growth: ρ² < 1 − kInside counts as strictly inside.
constexpr double kInside = 1e-12;

struct Plane {
  Eigen::Vector3d n;  // unit outward normal
  double c;           // n·p at the obstacle point (unshifted)
  double b;           // shifted offset: the half-space is n·x ≤ b
  // False for a plane that cuts the link's present shape (keep balls): the points behind it
  // still get planes of their own, since the link already reaches beyond it.
  bool covers = true;
};

// Closest point of the segment (segment frame: along the first axis, |u| ≤ half) to `local`.
Eigen::Vector3d ClosestOnSeed(const Eigen::Vector3d& local, double half) {
  return Eigen::Vector3d(std::clamp(local.x(), -half, half), 0.0, 0.0);
}
// (local − ClosestOnSeed(local)).squaredNorm() in the same arithmetic, without the temporary
// (GCC spills it to the stack and the reload stalls on store forwarding in the crop loops).
inline double SeedDist2(const Eigen::Vector3d& l, double half) {
  const double dx = l.x() - std::clamp(l.x(), -half, half);
  return dx * dx + l.y() * l.y() + l.z() * l.z();
}

// The ellipsoid metric about the seed midpoint, in segment-frame coordinates: semi-axes s along
// d, e1 = cosθ h + sinθ v and e2 = −sinθ h + cosθ v.
struct Metric {
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  double cos_t = 1.0, sin_t = 0.0;

  Eigen::Vector3d ToEllipse(const Eigen::Vector3d& l) const {
    return Eigen::Vector3d(l.x(), cos_t * l.y() + sin_t * l.z(), -sin_t * l.y() + cos_t * l.z());
  }
  double Rho2(const Eigen::Vector3d& l) const {
    return ToEllipse(l).cwiseQuotient(s).squaredNorm();
  }
  // Rho2 in the same arithmetic, in scalars (for the loops over every cropped point).
  double Rho2Scalar(const Eigen::Vector3d& l) const {
    const double q0 = l.x() / s.x();
    const double q1 = (cos_t * l.y() + sin_t * l.z()) / s.y();
    const double q2 = (-sin_t * l.y() + cos_t * l.z()) / s.z();
    return q0 * q0 + q1 * q1 + q2 * q2;
  }
  // Gradient direction of ρ² (segment frame).
  Eigen::Vector3d Gradient(const Eigen::Vector3d& l) const {
    const Eigen::Vector3d e = ToEllipse(l).cwiseQuotient(s.cwiseProduct(s));
    return Eigen::Vector3d(e.x(), cos_t * e.y() - sin_t * e.z(), sin_t * e.y() + cos_t * e.z());
  }
};

// A cropped point not yet behind a plane of the ellipsoid method.
struct Remaining {
  Eigen::Vector3d world;
  double rho2;
  int id;     // cloud index
  int index;  // position in the crop
};
// The order in which the points get planes: nearest in the metric, then lowest cloud index.
inline bool Before(const Remaining& x, const Remaining& y) {
  return x.rho2 < y.rho2 || (!(y.rho2 < x.rho2) && x.id < y.id);  // as std::pair's <
}

// Per-thread buffers, reused every tick.
struct Scratch {
  std::vector<Remaining> rest;
  std::vector<int> indices;
  std::vector<Eigen::Vector3d> world;
  std::vector<Eigen::Vector3d> local;
  std::vector<std::pair<double, int>> order;
  std::vector<int> candidates, inside, inside_next;
  std::vector<Plane> planes;
  Eigen::MatrixX3d A;
  Eigen::VectorXd b;
  Polytope polytope;
};

}  // namespace

struct RegionBuilder::Workspace : Scratch {};

RegionBuilder::RegionBuilder(const RegionOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("RegionOptions: " + why);
}
RegionBuilder::~RegionBuilder() = default;
RegionBuilder::RegionBuilder(RegionBuilder&&) noexcept = default;
RegionBuilder& RegionBuilder::operator=(RegionBuilder&&) noexcept = default;

namespace {

// Liu et al.: the ellipsoid that contains the seed and no cropped point strictly inside.
Metric GrowEllipsoid(const LocalBox& box, Scratch* ws) {
  Metric metric;
  if (box.point_seed()) return metric;  // Euclidean about the point
  const double f = 0.5 * box.seed_length;
  metric.s = Eigen::Vector3d::Constant(f);
  const std::vector<Eigen::Vector3d>& local = ws->local;
  const std::vector<int>& id = ws->indices;  // ties: the lower cloud index
  // Every semi-axis stays ≤ f, so ρ² ≥ ‖l‖²/f²: only points in the ball of radius f about the
  // midpoint can ever be inside (the margin covers the rounding of ρ²).
  ws->candidates.clear();
  const double ball2 = f * f * (1.0 - kInside) * (1.0 + 1e-9);
  for (int k = 0; k < static_cast<int>(local.size()); ++k) {
    if (local[k].squaredNorm() < ball2) ws->candidates.push_back(k);
  }
  // The points of `from` but `skip` strictly inside the current metric, into *to.
  const auto collect_inside = [&](const std::vector<int>& from, int skip, std::vector<int>* to) {
    to->clear();
    for (int k : from) {
      if (k != skip && metric.Rho2(local[k]) < 1.0 - kInside) to->push_back(k);
    }
  };
  // The point of ws->inside (non-empty) deepest inside the metric: it shrinks the axes next.
  const auto nearest_inside = [&] {
    int best = ws->inside[0];
    double best_rho2 = metric.Rho2(local[best]);
    for (int k : ws->inside) {
      const double r2 = metric.Rho2(local[k]);
      if (r2 < best_rho2 || (r2 == best_rho2 && id[k] < id[best])) best = k, best_rho2 = r2;
    }
    return best;
  };

  // Pass 1: a spheroid (both short axes equal), shrunk until no point is strictly inside; the
  // roll follows the last point that shrank it.
  collect_inside(ws->candidates, -1, &ws->inside);
  while (!ws->inside.empty()) {
    const int best = nearest_inside();
    const Eigen::Vector3d& l = local[best];
    const double radial = std::hypot(l.y(), l.z());  // > seed_tolerance: checked by the caller
    const double along = 1.0 - (l.x() / f) * (l.x() / f);
    const double sigma = radial / std::sqrt(std::max(along, 1e-300));
    metric.s.y() = metric.s.z() = std::min(sigma, metric.s.y());
    metric.cos_t = l.y() / radial;
    metric.sin_t = l.z() / radial;
    collect_inside(ws->inside, best, &ws->inside_next);
    ws->inside.swap(ws->inside_next);
  }

  // Pass 2: the axis across the roll direction grows back to f and shrinks to the points.
  const double s1 = metric.s.y();
  metric.s.z() = f;
  collect_inside(ws->candidates, -1, &ws->inside);
  while (!ws->inside.empty()) {
    const int best = nearest_inside();
    const Eigen::Vector3d e = metric.ToEllipse(local[best]);
    const double dd = 1.0 - (e.x() / f) * (e.x() / f) - (e.y() / s1) * (e.y() / s1);
    if (dd > kInside) {
      // Outside the pass-1 spheroid, so |e_z|/√dd ≥ s1 up to rounding.
      metric.s.z() = std::clamp(std::abs(e.z()) / std::sqrt(dd), s1, metric.s.z());
    }
    collect_inside(ws->inside, best, &ws->inside_next);
    ws->inside.swap(ws->inside_next);
  }
  return metric;
}

// Support of the local box in direction n: max over the box of n·x (a plane with b ≥ this
// cannot cut the region, which lies in the box).
double BoxSupport(const LocalBox& box, const Eigen::Vector3d& n) {
  return n.dot(box.center) + (box.axes.transpose() * n).cwiseAbs().dot(box.half_extents);
}

// Moves the tangent plane towards the seed by `shift`, but never across the seed: the seed stays
// strictly inside (by min(tol, gap/2)) and the point strictly outside. With `keep`, the seed is
// the segment and the keep balls (then *clamped says that this plane would cut the link).
Plane ShiftedPlane(const Eigen::Vector3d& n, const Eigen::Vector3d& x, const LinkSeed& seed,
                   double shift, double tol, bool keep, bool* clamped) {
  Plane plane{n, n.dot(x), 0.0};
  const double seed_max = keep ? seed.Support(n) : std::max(n.dot(seed.p1), n.dot(seed.p2));
  const double floor = seed_max + std::min(tol, 0.5 * (plane.c - seed_max));
  plane.b = plane.c - shift;
  *clamped = plane.b < floor;
  if (*clamped) plane.b = floor;
  return plane;
}

// The half-space for the next point (world x, segment frame l); *clamped_out: held at the seed.
Plane PointPlane(const LocalBox& box, const LinkSeed& seed, const RegionOptions& options,
                 const Metric& metric, const Eigen::Vector3d& x, const Eigen::Vector3d& l,
                 bool* clamped_out) {
  const double shift = options.PlaneShift();
  const double half = 0.5 * box.seed_length;
  Eigen::Vector3d n = box.axes * metric.Gradient(l);
  n.normalize();
  // The tangent plane separates the point from the seed (the ellipsoid holds the seed and no
  // point strictly inside). When its shifted copy would cut the seed (or rounding broke the
  // separation), use the plane normal to the point's shortest way to the seed instead: it has
  // the largest possible gap, dist(point, seed), so clamping happens only for points closer
  // to the seed than the shift.
  bool clamped = false;
  Plane plane{n, 0.0, 0.0};
  bool done = false;
  if (n.allFinite()) {
    plane = ShiftedPlane(n, x, seed, shift, options.seed_tolerance, false, &clamped);
    const bool keep = seed.keep_points.cols() > 0;
    bool cuts_link = keep && clamped;  // a plane clamped to the segment cuts the hull too
    if (keep) {
      if (!clamped) ShiftedPlane(n, x, seed, shift, options.seed_tolerance, true, &cuts_link);
      // The tangent plane would cut the link's present shape: a plane between the shape and
      // the point along their shortest way instead — `shift` from the point when the link
      // clears that, else held just outside the link (clamped). Along the shortest way the
      // link then cannot get any closer to the point during the step.
      Eigen::Vector3d sep;
      const double gap = cuts_link ? seed.Separation(x, &sep) : 0.0;
      if (cuts_link && gap > shift + options.seed_tolerance) {
        plane = Plane{sep, sep.dot(x), sep.dot(x) - shift};
        done = true;
      } else if (cuts_link && gap > 2.0 * options.seed_tolerance &&
                 options.band == BandPolicy::kKeepShift) {
        // Inside the band: the plane keeps its shift from the point and cuts the link (the
        // caller holds the link where it is across it); only the segment stops it.
        plane = ShiftedPlane(sep, x, seed, shift, options.seed_tolerance, false, &clamped);
        plane.covers = false;
        done = plane.c >= plane.b;
      } else if (cuts_link && gap > 2.0 * options.seed_tolerance) {
        const double c = sep.dot(x);
        plane = Plane{sep, c, c - gap + std::min(options.seed_tolerance, 0.5 * gap)};
        clamped = true;
        done = true;
      }
    }
    if (cuts_link && !done) clamped = true;  // the link touches the point: its direction below
  }
  // (At shift 0 the plane passes through the point, c == b: Liu's plane, kept.)
  if (!done && (!n.allFinite() || clamped || !(plane.c >= plane.b))) {
    n = (box.axes * (l - ClosestOnSeed(l, half))).normalized();
    plane = ShiftedPlane(n, x, seed, shift, options.seed_tolerance, false, &clamped);
  }
  if (seed.keep_points.cols() > 0 && !done) {
    plane.covers = plane.b > seed.Support(plane.n) + options.seed_tolerance;
  }
  *clamped_out = clamped;
  return plane;
}

// Liu et al. half-spaces from the cropped points (ws->world/local). False: max_planes reached.
bool EllipsoidPlanes(const LocalBox& box, const LinkSeed& seed, const RegionOptions& options,
                     Scratch* ws, Region* region) {
  const Metric metric = GrowEllipsoid(box, ws);
  const int n_points = static_cast<int>(ws->world.size());
  // Remaining points, compact (world point, ρ², index); each new covering plane drops the
  // points behind it, and the next point is the remaining one nearest in the metric (lowest
  // index on ties) — the order of a full sort. The drop pass also finds the next point, so
  // each plane costs one pass over the points still remaining.
  std::vector<Remaining>& rest = ws->rest;
  rest.resize(n_points);
  std::size_t remaining = rest.size();
  std::size_t best = 0;
  for (int k = 0; k < n_points; ++k) {
    rest[k] = Remaining{ws->world[k], metric.Rho2Scalar(ws->local[k]), ws->indices[k], k};
    if (Before(rest[k], rest[best])) best = k;
  }
  while (remaining > 0) {
    const int index = rest[best].index;
    rest[best] = rest[--remaining];  // taken
    if (static_cast<int>(ws->planes.size()) >= options.max_planes) return false;
    bool clamped = false;
    const Plane plane =
        PointPlane(box, seed, options, metric, ws->world[index], ws->local[index], &clamped);
    ws->planes.push_back(plane);
    if (clamped) ++region->clamped_planes;
    best = 0;
    if (!plane.covers) {
      for (std::size_t i = 1; i < remaining; ++i) {
        if (Before(rest[i], rest[best])) best = i;
      }
      continue;
    }
    for (std::size_t i = 0; i < remaining;) {  // drop the points behind the new plane
      if (plane.n.dot(rest[i].world) >= plane.c) {
        rest[i] = rest[--remaining];
      } else {
        if (Before(rest[i], rest[best])) best = i;
        ++i;
      }
    }
  }
  return true;
}

// The local box with walls pushed in to the points, nearest to the seed first.
void BoxWalls(const LocalBox& box, const RegionOptions& options, Scratch* ws, Region* region,
              Eigen::Vector3d* lo_out, Eigen::Vector3d* hi_out) {
  const double shift = options.PlaneShift();
  const double tol = options.seed_tolerance;
  const double half = 0.5 * box.seed_length;
  const Eigen::Vector3d seed_extent(half, 0.0, 0.0);
  Eigen::Vector3d lo = -box.half_extents, hi = box.half_extents;
  const int n_points = static_cast<int>(ws->world.size());
  ws->order.clear();
  for (int k = 0; k < n_points; ++k) {
    const Eigen::Vector3d& l = ws->local[k];
    ws->order.emplace_back(SeedDist2(l, half), k);
  }
  // Nearest to the seed first, ties by cloud index (the crop is in the tree's order).
  const std::vector<int>& id = ws->indices;
  std::sort(ws->order.begin(), ws->order.end(), [&](const auto& x, const auto& y) {
    return x.first < y.first || (!(y.first < x.first) && id[x.second] < id[y.second]);
  });
  int moved = 0;
  for (const auto& entry : ws->order) {
    const Eigen::Vector3d& l = ws->local[entry.second];
    if (((l - lo).array() <= -shift).any() || ((l - hi).array() >= shift).any()) continue;
    // Candidate walls: side +1 of axis i can move to l_i − shift if the point is beyond the
    // seed on that side, but stops short of the seed.
    int best_axis = -1, best_side = 0;
    double best_value = 0.0, best_volume = -1.0;
    bool best_clamped = true;
    for (int i = 0; i < 3; ++i) {
      for (int side = 1; side >= -1; side -= 2) {
        const double q = side * l[i];     // point coordinate towards this wall
        const double e = seed_extent[i];  // seed extent towards this wall
        if (!(q > e)) continue;
        const double current = side > 0 ? hi[i] : -lo[i];
        const double floor = e + std::min(tol, 0.5 * (q - e));
        const double wall = std::min(current, std::max(q - shift, floor));
        const bool clamped = wall > q - shift;
        Eigen::Vector3d size = hi - lo;
        size[i] -= current - wall;
        const double volume = size.prod();
        // Any unclamped wall beats a clamped one; then the largest box.
        const bool better = best_axis < 0 || (best_clamped && !clamped) ||
                            (best_clamped == clamped && volume > best_volume);
        if (better) {
          best_axis = i, best_side = side, best_value = wall, best_volume = volume;
          best_clamped = clamped;
        }
      }
    }
    if (best_axis < 0) continue;  // only a point on the seed has none (rejected earlier)
    if (best_side > 0) {
      hi[best_axis] = best_value;
    } else {
      lo[best_axis] = -best_value;
    }
    ++moved;
    if (best_clamped) {
      ++region->clamped_planes;
      region->min_clearance =
          std::min(region->min_clearance, best_side * l[best_axis] - best_value);
    }
  }
  region->obstacle_planes = moved;
  *lo_out = lo;
  *hi_out = hi;
}

void BuildOne(const KdTreeCloud& cloud, const LinkSeed& seed, const RegionOptions& options,
              Scratch* ws, Region* region) {
  const auto t0 = std::chrono::steady_clock::now();
  {
    // A default Region, keeping the storage of the last build's (no allocation per tick when
    // the sizes repeat); a region that is not usable is emptied in finish().
    Region last = std::move(*region);
    *region = Region();
    region->A = std::move(last.A);
    region->b = std::move(last.b);
    region->vertices = std::move(last.vertices);
    region->faces = std::move(last.faces);
    region->message = std::move(last.message);
  }
  region->method = options.method;
  const LocalBox box = MakeLocalBox(seed);
  const double shift = options.PlaneShift();
  region->min_clearance = shift;
  auto finish = [&](RegionStatus status, const std::string& message) {
    region->status = status;
    region->message = message;
    if (!region->usable()) {
      region->A.resize(0, 3);
      region->b.resize(0);
      region->vertices.resize(3, 0);
      region->faces.clear();
    }
    region->build_time_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  };

  if (options.use_bounds) {
    for (const Eigen::Vector3d& p : {seed.p1, seed.p2}) {
      if (!((p - options.bounds.min()).array() > 0.0).all() ||
          !((options.bounds.max() - p).array() > 0.0).all()) {
        std::ostringstream msg;
        msg << "seed end (" << p.transpose() << ") is not strictly inside the bounds ["
            << options.bounds.min().transpose() << "] - [" << options.bounds.max().transpose()
            << "]";
        return finish(RegionStatus::kSeedOutOfBounds, msg.str());
      }
    }
  }

  // Crop to the local box grown by the shift: a sample farther out is ≥ shift from the region,
  // so the surface around it (within resolution/√2) cannot reach inside.
  cloud.PointsInBox(box.center, box.axes, box.half_extents.array() + shift, &ws->indices,
                    &ws->world, &ws->local);
  const int n_points = static_cast<int>(ws->indices.size());
  region->cloud_points = n_points;
  const double half = 0.5 * box.seed_length;
  const double tol2 = options.seed_tolerance * options.seed_tolerance;
  int on_seed = -1;  // the lowest cloud index on the seed
  for (int k = 0; k < n_points; ++k) {
    const double dist2 = SeedDist2(ws->local[k], half);
    if (dist2 <= tol2 && (on_seed < 0 || ws->indices[k] < ws->indices[on_seed])) on_seed = k;
  }
  if (on_seed >= 0) {
    const Eigen::Vector3d& l = ws->local[on_seed];
    const double dist = std::sqrt(SeedDist2(l, half));
    std::ostringstream msg;
    msg << "cloud point " << ws->indices[on_seed] << " (" << ws->world[on_seed].transpose()
        << ") is on the seed (distance " << dist << " <= seed_tolerance " << options.seed_tolerance
        << ")";
    return finish(RegionStatus::kObstacleOnSeed, msg.str());
  }

  ws->planes.clear();
  Eigen::Vector3d lo = -box.half_extents, hi = box.half_extents;  // walls, segment frame
  if (options.method == RegionMethod::kEllipsoid) {
    if (!EllipsoidPlanes(box, seed, options, ws, region)) {
      std::ostringstream msg;
      msg << "max_planes = " << options.max_planes << " reached with cloud points left";
      return finish(RegionStatus::kPlaneLimit, msg.str());
    }
    region->obstacle_planes = static_cast<int>(ws->planes.size());
    for (const Plane& p : ws->planes)
      region->min_clearance = std::min(region->min_clearance, p.c - p.b);
  } else {
    BoxWalls(box, options, ws, region, &lo, &hi);
  }

  // H-representation: obstacle planes that can cut the box, the box walls, the bounds.
  int rows = 0;
  const auto need = static_cast<Eigen::Index>(ws->planes.size()) + 12;
  if (ws->A.rows() < need) {  // grow only: the links of a tick share the workspace
    ws->A.resize(need, 3);
    ws->b.resize(need);
  }
  auto add = [&](const Eigen::Vector3d& n, double b) {
    ws->A.row(rows) = n.transpose();
    ws->b[rows++] = b;
  };
  for (const Plane& p : ws->planes) {
    if (BoxSupport(box, p.n) > p.b) add(p.n, p.b);
  }
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d axis = box.axes.col(i);
    add(axis, axis.dot(box.center) + hi[i]);
    add(-axis, -axis.dot(box.center) - lo[i]);
  }
  if (options.use_bounds) {
    for (int i = 0; i < 3; ++i) {
      add(Eigen::Vector3d::Unit(i), options.bounds.max()[i]);
      add(-Eigen::Vector3d::Unit(i), -options.bounds.min()[i]);
    }
  }
  std::string why;
  if (rows == 6) {
    // Only the walls: the region is the box, no hull needed (the common case in sparse scenes).
    BoxPolytope(box.center, box.axes, lo, hi, &ws->polytope);
  } else if (!IntersectHalfspaces(ws->A.topRows(rows), ws->b.head(rows), box.center, &ws->polytope,
                                  &why)) {
    return finish(RegionStatus::kDegenerate, "polytope: " + why);
  }
  region->A = ws->polytope.A;
  region->b = ws->polytope.b;
  region->vertices = ws->polytope.vertices;
  region->faces = ws->polytope.faces;
  region->volume = ws->polytope.volume;
  region->center = ws->polytope.center;
  if (region->clamped_planes > 0) {
    std::ostringstream msg;
    msg << region->clamped_planes << " plane(s) clamped to the seed: clearance "
        << region->min_clearance << " < shift " << shift;
    return finish(RegionStatus::kClearanceClamped, msg.str());
  }
  finish(RegionStatus::kOk, "");
}

}  // namespace

Region RegionBuilder::Build(const KdTreeCloud& cloud, const LinkSeed& seed) {
  if (workspaces_.empty()) workspaces_.push_back(std::make_unique<Workspace>());
  Region region;
  BuildOne(cloud, seed, options_, workspaces_[0].get(), &region);
  return region;
}

void RegionBuilder::BuildAll(const KdTreeCloud& cloud, const std::vector<LinkSeed>& seeds,
                             std::vector<Region>* out) {
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    std::string why;
    if (!seeds[i].IsValid(&why)) {
      throw std::invalid_argument("LinkSeed " + std::to_string(i) + ": " + why);
    }
  }
  out->resize(seeds.size());
  const int n = static_cast<int>(seeds.size());
  const int threads = std::max(1, std::min(options_.threads, n));
  while (static_cast<int>(workspaces_.size()) < threads) {
    workspaces_.push_back(std::make_unique<Workspace>());
  }
  if (threads == 1) {
    for (int i = 0; i < n; ++i)
      BuildOne(cloud, seeds[i], options_, workspaces_[0].get(), &(*out)[i]);
    return;
  }
  // Static assignment (link i → thread i mod T); each link only reads shared data.
  std::vector<std::exception_ptr> errors(threads);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      try {
        for (int i = t; i < n; i += threads) {
          BuildOne(cloud, seeds[i], options_, workspaces_[t].get(), &(*out)[i]);
        }
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (std::thread& th : pool) th.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

Region BuildRegion(const KdTreeCloud& cloud, const LinkSeed& seed, const RegionOptions& options) {
  RegionBuilder builder(options);
  return builder.Build(cloud, seed);
}

std::vector<Region> BuildRegions(const KdTreeCloud& cloud, const std::vector<LinkSeed>& seeds,
                                 const RegionOptions& options) {
  RegionBuilder builder(options);
  std::vector<Region> out;
  builder.BuildAll(cloud, seeds, &out);
  return out;
}

}  // namespace spatialchain
