// The only translation unit that includes CGAL (compile time, licence boundary).
//
// Half-space intersection by duality: with the strictly interior point o moved to the origin,
// {x : n_j·x ≤ β_j} (β_j = b_j − n_j·o > 0) maps to the dual point y_j = n_j/β_j. The polytope is
// bounded iff o is strictly inside conv{y_j}; the irredundant rows are the hull's vertices and
// each hull facet is a polytope vertex (where its three rows meet). CGAL's convex_hull_3 uses
// exact predicates, so redundancy and the combinatorics are decided robustly.
#include "spatialchain/regions/polytope.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>

#include <Eigen/Dense>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_3.h>

namespace spatialchain {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;

// [begin, end) of ints, for range-for.
struct Span {
  const int* b;
  const int* e;
  const int* begin() const { return b; }
  const int* end() const { return e; }
};

// Per-thread buffers of IntersectHalfspaces, reused call after call (no allocation once warm).
struct HullScratch {
  std::vector<int> src, by_coords, hull_row, facet_vertex, vertex_id;
  std::vector<Eigen::Vector3d> normal, verts, used;
  std::vector<double> offset;
  std::vector<Point3> dual, hull_points;
  std::vector<std::array<std::size_t, 3>> hull_faces;
  std::vector<int> incident_start, incident_size, incident;  // per hull vertex, flat
  std::vector<std::size_t> kept;
  std::vector<std::pair<double, int>> angle;
  // Incremental hull.
  struct Face {
    int v[3];   // input indices, oriented alike (the hull on the non-negative side)
    int nb[3];  // nb[i]: the face across the edge v[i] → v[i + 1]
    bool alive;
  };
  std::vector<Face> faces;
  std::vector<char> visible;
  std::vector<int> visible_list, new_faces, starts_at, position;
};

// Convex hull of `pts` by incremental insertion with CGAL's exact orientation predicate: for
// the few dozen points here a linear scan of the faces per point beats convex_hull_3 (whose
// quickhull uses dynamically filtered plane predicates). Fills `rows` (the input index of each
// hull vertex) and `faces` (triples of positions in `rows`, all oriented alike). False when
// every point is coplanar (the caller falls back to convex_hull_3).
bool IncrementalHull(const std::vector<Point3>& pts, HullScratch* ws, std::vector<int>* rows,
                     std::vector<std::array<std::size_t, 3>>* out_faces) {
  using Face = HullScratch::Face;
  const int n = static_cast<int>(pts.size());
  // A first tetrahedron: two distinct points, a third off their line, a fourth off their plane.
  int i1 = 1;
  while (i1 < n && pts[i1] == pts[0]) ++i1;
  int i2 = i1 + 1;
  while (i2 < n && CGAL::collinear(pts[0], pts[i1], pts[i2])) ++i2;
  int i3 = i2 + 1;
  while (i3 < n && CGAL::orientation(pts[0], pts[i1], pts[i2], pts[i3]) == CGAL::COPLANAR) ++i3;
  if (i3 >= n) return false;
  int a = 0, b = i1;
  if (CGAL::orientation(pts[a], pts[b], pts[i2], pts[i3]) == CGAL::NEGATIVE) std::swap(a, b);
  const int c = i2, d = i3;
  // orientation(a, b, c, d) > 0: faces with the tetrahedron on their positive side.
  std::vector<Face>& faces = ws->faces;
  faces.clear();
  faces.push_back(Face{{a, b, c}, {1, 2, 3}, true});
  faces.push_back(Face{{a, d, b}, {3, 2, 0}, true});
  faces.push_back(Face{{b, d, c}, {1, 3, 0}, true});
  faces.push_back(Face{{a, c, d}, {0, 2, 1}, true});
  std::vector<int>& starts_at = ws->starts_at;  // new face whose horizon edge starts at a vertex
  starts_at.assign(n, -1);
  for (int p = 1; p < n; ++p) {
    if (p == i1 || p == i2 || p == i3) continue;
    // Faces that see p strictly (a point on a face's plane does not see it).
    ws->visible.assign(faces.size(), 0);
    ws->visible_list.clear();
    for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
      const Face& face = faces[f];
      if (face.alive && CGAL::orientation(pts[face.v[0]], pts[face.v[1]], pts[face.v[2]], pts[p]) ==
                            CGAL::NEGATIVE) {
        ws->visible[f] = 1;
        ws->visible_list.push_back(f);
      }
    }
    if (ws->visible_list.empty()) continue;  // inside or on the hull
    // One new face (u, v, p) per horizon edge u → v, oriented as the visible face it replaces.
    ws->new_faces.clear();
    for (int f : ws->visible_list) {
      for (int i = 0; i < 3; ++i) {
        const int g = faces[f].nb[i];
        if (ws->visible[g]) continue;
        const int u = faces[f].v[i], v = faces[f].v[(i + 1) % 3];
        const int id = static_cast<int>(faces.size());
        faces.push_back(Face{{u, v, p}, {g, -1, -1}, true});
        for (int j = 0; j < 3; ++j) {
          if (faces[g].v[j] == v && faces[g].v[(j + 1) % 3] == u) faces[g].nb[j] = id;
        }
        starts_at[u] = id;
        ws->new_faces.push_back(id);
      }
    }
    for (int f : ws->visible_list) faces[f].alive = false;
    // Around p: the edge v → p of (u, v, p) is the edge p → v of the face starting at v.
    for (int id : ws->new_faces) {
      const int next = starts_at[faces[id].v[1]];
      faces[id].nb[1] = next;
      faces[next].nb[2] = id;
    }
  }
  // Hull vertices in input order, faces as positions among them.
  std::vector<int>& position = ws->position;
  position.assign(n, -1);
  for (const Face& face : faces) {
    if (!face.alive) continue;
    for (int v : face.v) position[v] = 0;
  }
  rows->clear();
  for (int i = 0; i < n; ++i) {
    if (position[i] < 0) continue;
    position[i] = static_cast<int>(rows->size());
    rows->push_back(i);
  }
  out_faces->clear();
  for (const Face& face : faces) {
    if (!face.alive) continue;
    out_faces->push_back({static_cast<std::size_t>(position[face.v[0]]),
                          static_cast<std::size_t>(position[face.v[1]]),
                          static_cast<std::size_t>(position[face.v[2]])});
  }
  return true;
}

bool Fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

// Every dual point coplanar (the intersection is unbounded): convex_hull_3's flat hull, its
// points mapped back to their rows by exact coordinates, for the checks that follow.
bool FlatHull(const std::vector<Point3>& dual, HullScratch* ws, std::vector<int>* hull_row,
              std::vector<std::array<std::size_t, 3>>* hull_faces, std::string* why) {
  std::vector<Point3>& hull_points = ws->hull_points;
  hull_points.clear();
  hull_faces->clear();
  CGAL::convex_hull_3(dual.begin(), dual.end(), hull_points, *hull_faces);
  std::vector<int>& by_coords = ws->by_coords;
  by_coords.resize(dual.size());
  std::iota(by_coords.begin(), by_coords.end(), 0);
  auto less = [&](int i, int j) {
    if (dual[i] != dual[j]) return CGAL::lexicographically_xyz_smaller(dual[i], dual[j]);
    return i < j;
  };
  std::sort(by_coords.begin(), by_coords.end(), less);
  hull_row->resize(hull_points.size());
  for (std::size_t h = 0; h < hull_points.size(); ++h) {
    auto it = std::lower_bound(
        by_coords.begin(), by_coords.end(), hull_points[h],
        [&](int i, const Point3& p) { return CGAL::lexicographically_xyz_smaller(dual[i], p); });
    if (it == by_coords.end() || dual[*it] != hull_points[h]) {
      return Fail(why, "internal error: a hull vertex is not an input point");
    }
    (*hull_row)[h] = *it;
  }
  return true;
}

}  // namespace

bool IntersectHalfspaces(const Eigen::MatrixX3d& A, const Eigen::VectorXd& b,
                         const Eigen::Vector3d& interior, Polytope* out, std::string* why,
                         double merge_tolerance) {
  if (A.rows() != b.size()) {
    std::ostringstream msg;
    msg << "expected as many offsets as rows, got " << A.rows() << " rows and " << b.size()
        << " offsets";
    return Fail(why, msg.str());
  }
  if (!A.allFinite() || !b.allFinite() || !interior.allFinite()) {
    return Fail(why, "expected finite half-spaces and interior point, got NaN/inf");
  }

  // Unit rows and their slack at the interior point.
  const int m = static_cast<int>(A.rows());
  thread_local HullScratch ws;
  std::vector<int>& src = ws.src;
  std::vector<Eigen::Vector3d>& normal = ws.normal;
  std::vector<double>& offset = ws.offset;
  src.clear();
  normal.clear();
  offset.clear();
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector3d a = A.row(i).transpose();
    const double norm = a.norm();
    if (norm == 0.0) {
      if (b[i] >= 0.0) continue;
      std::ostringstream msg;
      msg << "row " << i << " is 0·x <= " << b[i] << ": the intersection is empty";
      return Fail(why, msg.str());
    }
    const Eigen::Vector3d n = a / norm;
    const double beta = b[i] / norm - n.dot(interior);
    if (!(beta > 0.0)) {
      std::ostringstream msg;
      msg << "expected the interior point strictly inside every half-space, got slack " << beta
          << " in row " << i;
      return Fail(why, msg.str());
    }
    // Parallel duplicates (the same plane found from several points) would give coincident
    // dual points: keep the tighter one.
    bool duplicate = false;
    for (std::size_t j = 0; j < normal.size(); ++j) {
      if (normal[j].dot(n) > 1.0 - 1e-12) {
        if (b[i] / norm < offset[j]) {
          offset[j] = b[i] / norm;
          src[j] = i;
        }
        duplicate = true;
        break;
      }
    }
    if (duplicate) continue;
    src.push_back(i);
    normal.push_back(n);
    offset.push_back(b[i] / norm);
  }
  const int k = static_cast<int>(src.size());
  if (k < 4) return Fail(why, "the intersection is unbounded (fewer than 4 half-spaces)");

  std::vector<Point3>& dual = ws.dual;
  dual.resize(k);
  for (int i = 0; i < k; ++i) {
    const Eigen::Vector3d y = normal[i] / (offset[i] - normal[i].dot(interior));
    dual[i] = Point3(y.x(), y.y(), y.z());
  }
  std::vector<std::array<std::size_t, 3>>& hull_faces = ws.hull_faces;
  std::vector<int>& hull_row = ws.hull_row;  // the input row of each hull vertex
  if (!IncrementalHull(dual, &ws, &hull_row, &hull_faces) &&
      !FlatHull(dual, &ws, &hull_row, &hull_faces, why)) {
    return false;
  }
  if (hull_faces.size() < 4) return Fail(why, "the intersection is unbounded (flat dual hull)");
  const std::size_t n_hull = hull_row.size();

  // One polytope vertex per hull facet; facets of one dual plane give the same vertex (merged).
  std::vector<Eigen::Vector3d>& verts = ws.verts;
  std::vector<int>& facet_vertex = ws.facet_vertex;
  verts.clear();
  facet_vertex.resize(hull_faces.size());
  CGAL::Orientation first_side = CGAL::COPLANAR;
  for (std::size_t f = 0; f < hull_faces.size(); ++f) {
    const int r0 = hull_row[hull_faces[f][0]];
    const int r1 = hull_row[hull_faces[f][1]];
    const int r2 = hull_row[hull_faces[f][2]];
    const Eigen::Vector3d y0(dual[r0].x(), dual[r0].y(), dual[r0].z());
    const Eigen::Vector3d y1(dual[r1].x(), dual[r1].y(), dual[r1].z());
    const Eigen::Vector3d y2(dual[r2].x(), dual[r2].y(), dual[r2].z());
    const Eigen::Vector3d w = (y1 - y0).cross(y2 - y0);
    // Bounded iff the origin is strictly on the inner side of every hull facet (exact
    // predicate; the facets are consistently oriented, but the side is not relied upon).
    const CGAL::Orientation side =
        CGAL::orientation(dual[r0], dual[r1], dual[r2], Point3(CGAL::ORIGIN));
    if (side == CGAL::COPLANAR || (f > 0 && side != first_side)) {
      return Fail(why, "the intersection is unbounded");
    }
    first_side = side;
    Eigen::Matrix3d N;
    N.row(0) = normal[r0].transpose();
    N.row(1) = normal[r1].transpose();
    N.row(2) = normal[r2].transpose();
    Eigen::Vector3d v;
    if (std::abs(N.determinant()) > 1e-12) {
      v = N.partialPivLu().solve(Eigen::Vector3d(offset[r0], offset[r1], offset[r2]));
    } else {
      v = interior + w / w.dot(y0);  // nearly parallel rows: the dual plane w·y = w·y0
    }
    int id = -1;
    for (std::size_t u = 0; u < verts.size(); ++u) {
      // |dx| > max(2 tol, 1e-100) implies a norm > tol (no underflow): skips the square root.
      const double dx = std::abs(verts[u].x() - v.x());
      if (dx > 2.0 * merge_tolerance && dx > 1e-100) continue;
      if ((verts[u] - v).norm() <= merge_tolerance) {
        id = static_cast<int>(u);
        break;
      }
    }
    if (id < 0) {
      id = static_cast<int>(verts.size());
      verts.push_back(v);
    }
    facet_vertex[f] = id;
  }

  // Facet of each hull vertex (row): the distinct polytope vertices of its incident hull
  // facets, ordered counter-clockwise about the row's normal. Fewer than 3: the row only touches
  // the polytope (weakly redundant) and is dropped.
  // (Flat lists: hull vertex h owns incident[start[h], start[h] + size[h]), in order of first
  // appearance over the hull facets.)
  std::vector<int>& start = ws.incident_start;
  std::vector<int>& count = ws.incident_size;
  std::vector<int>& incident = ws.incident;
  start.assign(n_hull + 1, 0);
  for (const auto& face : hull_faces) {
    for (std::size_t c = 0; c < 3; ++c) ++start[face[c] + 1];
  }
  for (std::size_t h = 0; h < n_hull; ++h) start[h + 1] += start[h];
  count.assign(n_hull, 0);
  incident.resize(static_cast<std::size_t>(start[n_hull]));
  for (std::size_t f = 0; f < hull_faces.size(); ++f) {
    for (std::size_t c = 0; c < 3; ++c) {
      const std::size_t h = hull_faces[f][c];
      int* list = incident.data() + start[h];
      if (std::find(list, list + count[h], facet_vertex[f]) == list + count[h]) {
        list[count[h]++] = facet_vertex[f];
      }
    }
  }
  std::vector<std::size_t>& kept = ws.kept;
  kept.clear();
  for (std::size_t h = 0; h < n_hull; ++h) {
    if (count[h] >= 3) kept.push_back(h);
  }
  std::sort(kept.begin(), kept.end(),
            [&](std::size_t x, std::size_t y) { return hull_row[x] < hull_row[y]; });
  if (kept.size() < 4) return Fail(why, "degenerate intersection (fewer than 4 facets)");

  std::vector<int>& vertex_id = ws.vertex_id;
  std::vector<Eigen::Vector3d>& used = ws.used;
  vertex_id.assign(verts.size(), -1);
  used.clear();
  out->A.resize(static_cast<Eigen::Index>(kept.size()), 3);
  out->b.resize(static_cast<Eigen::Index>(kept.size()));
  out->rows.clear();
  out->faces.resize(kept.size());  // (inner lists keep their capacity)
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  std::vector<std::pair<double, int>>& angle = ws.angle;
  for (std::size_t j = 0; j < kept.size(); ++j) {
    const int row = hull_row[kept[j]];
    const Eigen::Vector3d& n = normal[row];
    out->A.row(static_cast<Eigen::Index>(j)) = n.transpose();
    out->b[static_cast<Eigen::Index>(j)] = offset[row];
    out->rows.push_back(src[row]);
    const int* ids_begin = incident.data() + start[kept[j]];
    const int n_ids = count[kept[j]];
    const Span ids{ids_begin, ids_begin + n_ids};
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int id : ids) mean += verts[id];
    mean /= static_cast<double>(n_ids);
    int far = ids_begin[0];
    for (int id : ids) {
      if ((verts[id] - mean).squaredNorm() > (verts[far] - mean).squaredNorm()) far = id;
    }
    const Eigen::Vector3d u = (verts[far] - mean).normalized();
    const Eigen::Vector3d t = n.cross(u);
    angle.clear();
    for (int id : ids) {
      const Eigen::Vector3d r = verts[id] - mean;
      angle.emplace_back(std::atan2(r.dot(t), r.dot(u)), id);
    }
    std::sort(angle.begin(), angle.end());
    std::vector<int>& face = out->faces[j];
    face.clear();
    for (const auto& a : angle) {
      if (vertex_id[a.second] < 0) {
        vertex_id[a.second] = static_cast<int>(used.size());
        used.push_back(verts[a.second]);
      }
      face.push_back(vertex_id[a.second]);
    }
    // Volume and centroid: tetrahedra from the interior point over a fan of the facet.
    const Eigen::Vector3d& v0 = used[face[0]];
    for (std::size_t q = 1; q + 1 < face.size(); ++q) {
      const Eigen::Vector3d& v1 = used[face[q]];
      const Eigen::Vector3d& v2 = used[face[q + 1]];
      const double vol = std::abs((v0 - interior).dot((v1 - interior).cross(v2 - interior))) / 6.0;
      volume += vol;
      moment += vol * 0.25 * (interior + v0 + v1 + v2);
    }
  }
  out->vertices.resize(3, static_cast<Eigen::Index>(used.size()));
  for (std::size_t i = 0; i < used.size(); ++i) {
    out->vertices.col(static_cast<Eigen::Index>(i)) = used[i];
  }
  if (!(volume > 0.0)) return Fail(why, "degenerate intersection (zero volume)");
  out->volume = volume;
  out->center = moment / volume;
  const Eigen::VectorXd slack = out->b - out->A * out->center;
  if (!(slack.minCoeff() > 0.0)) {
    std::ostringstream msg;
    msg << "degenerate intersection: centroid not strictly inside (slack " << slack.minCoeff()
        << ")";
    return Fail(why, msg.str());
  }
  return true;
}

Polytope BoxPolytope(const Eigen::Vector3d& origin, const Eigen::Matrix3d& axes,
                     const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Polytope p;
  BoxPolytope(origin, axes, lo, hi, &p);
  return p;
}

void BoxPolytope(const Eigen::Vector3d& origin, const Eigen::Matrix3d& axes,
                 const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Polytope* out) {
  Polytope& p = *out;
  p.A.resize(6, 3);
  p.b.resize(6);
  p.rows.resize(6);
  for (int j = 0; j < 6; ++j) p.rows[j] = j;
  p.vertices.resize(3, 8);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d y((k & 1) ? hi[0] : lo[0], (k & 2) ? hi[1] : lo[1],
                            (k & 4) ? hi[2] : lo[2]);
    p.vertices.col(k) = origin + axes * y;
  }
  p.faces.resize(6);
  for (auto& f : p.faces) f.clear();  // keeps the storage of an earlier box
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d n = axes.col(i);
    p.A.row(2 * i) = n.transpose();
    p.b[2 * i] = n.dot(origin) + hi[i];
    p.A.row(2 * i + 1) = -n.transpose();
    p.b[2 * i + 1] = -n.dot(origin) - lo[i];
    // Counter-clockwise about +axis_i in the (j, k) plane: (−,−), (+,−), (+,+), (−,+).
    const int bj = 1 << ((i + 1) % 3), bk = 1 << ((i + 2) % 3), bi = 1 << i;
    const int quad[4] = {0, bj, bj | bk, bk};
    for (int q = 0; q < 4; ++q) p.faces[2 * i].push_back(quad[q] | bi);
    for (int q = 3; q >= 0; --q) p.faces[2 * i + 1].push_back(quad[q]);
  }
  p.volume = (hi - lo).prod();
  p.center = origin + axes * (0.5 * (lo + hi));
}

}  // namespace spatialchain
