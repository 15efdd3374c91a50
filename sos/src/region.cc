#include "spatialchain/sos/region.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

namespace spatialchain {
namespace {

bool Fail(std::string* why, const std::string& m) {
  if (why) *why = m;
  return false;
}

}  // namespace

namespace {

// IsBoundedPolyhedron with the unit normals in an `Normals` matrix (a fixed-capacity type keeps
// the check of a usual region, tens of faces, off the heap: it runs per link and tick).
template <class Normals, class LuMatrix>
bool BoundedWithNormals(const Eigen::Ref<const Eigen::MatrixX3d>& A, std::string* why) {
  const int m = static_cast<int>(A.rows());
  Normals N(m, 3);
  for (int i = 0; i < m; ++i) {
    const double n = A.row(i).norm();
    if (!(n > 0.0)) return Fail(why, "region: face " + std::to_string(i) + " has a zero normal");
    N.row(i) = A.row(i) / n;
  }
  Eigen::FullPivLU<LuMatrix> lu(N);
  lu.setThreshold(1e-10);
  if (lu.rank() < 3) {
    return Fail(why, "region is unbounded: the face normals span only " +
                         std::to_string(lu.rank()) + " dimension(s)");
  }
  // A nonzero recession cone {d : N d ≤ 0} of a pointed polyhedron has an extreme ray on which
  // two independent faces are active.
  constexpr double kTol = 1e-10;
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      Eigen::Vector3d d = N.row(i).transpose().cross(N.row(j).transpose());
      const double n = d.norm();
      if (n < 1e-9) continue;
      d /= n;
      // max and min of N d row by row: no temporary vector per pair.
      double most = -std::numeric_limits<double>::infinity();
      double least = std::numeric_limits<double>::infinity();
      for (int r = 0; r < m; ++r) {
        const double v = N.row(r).dot(d);
        most = std::max(most, v);
        least = std::min(least, v);
      }
      for (double sign : {1.0, -1.0}) {
        if ((sign > 0.0 ? most : -least) <= kTol) {
          std::ostringstream os;
          const Eigen::Vector3d dir = sign * d + Eigen::Vector3d::Zero();  // no "-0"
          os << "region is unbounded along direction (" << dir.x() + 0.0 << ", " << dir.y() + 0.0
             << ", " << dir.z() + 0.0 << ")";
          return Fail(why, os.str());
        }
      }
    }
  }
  return true;
}

constexpr int kInlineFaces = 64;  // regions up to this many faces are checked without the heap

}  // namespace

bool IsBoundedPolyhedron(const Eigen::Ref<const Eigen::MatrixX3d>& A, std::string* why) {
  using Inline = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::ColMajor, kInlineFaces, 3>;
  if (A.rows() <= kInlineFaces) return BoundedWithNormals<Inline, Inline>(A, why);
  return BoundedWithNormals<Eigen::MatrixX3d, Eigen::MatrixXd>(A, why);
}

bool IsValidRegion(const Eigen::Ref<const Eigen::MatrixX3d>& A,
                   const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::Vector3d& center,
                   std::string* why) {
  if (A.rows() != b.size()) {
    return Fail(why, "region: expected as many b entries as rows of A (" +
                         std::to_string(A.rows()) + "), got " + std::to_string(b.size()));
  }
  if (A.rows() < 4) {
    return Fail(why, "region: expected at least 4 faces for a bounded region, got " +
                         std::to_string(A.rows()));
  }
  if (!A.allFinite() || !b.allFinite() || !center.allFinite()) {
    return Fail(why, "region: expected finite A, b and center");
  }
  for (int j = 0; j < A.rows(); ++j) {
    const double gj = b[j] - A.row(j).dot(center);
    if (!(gj > 0.0)) {
      std::ostringstream os;
      os << "region does not contain its centre (" << center.x() << ", " << center.y() << ", "
         << center.z() << ") strictly: face " << j << " has b - A c = " << gj << ", expected > 0";
      return Fail(why, os.str());
    }
  }
  return IsBoundedPolyhedron(A, why);
}

bool ConvexRegion::IsValid(std::string* why) const { return IsValidRegion(A, b, center, why); }

ConvexRegion ConvexRegion::FromHalfspaces(const Eigen::MatrixX3d& A, const Eigen::VectorXd& b,
                                          const Eigen::Vector3d& center) {
  ConvexRegion r{A, b, center};
  std::string why;
  if (!r.IsValid(&why)) throw std::invalid_argument(why);
  return r;
}

ConvexRegion ConvexRegion::FromHalfspaces(const Eigen::MatrixX3d& A, const Eigen::VectorXd& b) {
  ConvexRegion r{A, b, Eigen::Vector3d::Zero()};
  std::string why;
  if (A.rows() != b.size() || !A.allFinite() || !b.allFinite()) {
    r.IsValid(&why);
    throw std::invalid_argument(why.empty() ? "region: expected finite A and b" : why);
  }
  if (!IsBoundedPolyhedron(A, &why)) throw std::invalid_argument(why);
  r.center = ComputePolytopeGeometry(A, b).centroid;
  if (!r.IsValid(&why)) throw std::invalid_argument(why);
  return r;
}

PolytopeGeometry ComputePolytopeGeometry(const Eigen::MatrixX3d& A, const Eigen::VectorXd& b) {
  const int m = static_cast<int>(A.rows());
  if (b.size() != m) throw std::invalid_argument("polytope: expected b of size rows(A)");
  std::string why;
  if (!IsBoundedPolyhedron(A, &why)) throw std::invalid_argument(why);
  // Unit normals; drop repeated planes so that no facet is counted twice.
  std::vector<Eigen::Vector3d> n;
  std::vector<double> d;
  double scale = 1.0;
  for (int i = 0; i < m; ++i) {
    const double s = A.row(i).norm();
    const Eigen::Vector3d ni = A.row(i).transpose() / s;
    const double di = b[i] / s;
    bool dup = false;
    for (std::size_t k = 0; k < n.size(); ++k) {
      if ((n[k] - ni).norm() < 1e-12 && std::abs(d[k] - di) < 1e-12 * (1.0 + std::abs(di))) {
        dup = true;
      }
    }
    if (dup) continue;
    n.push_back(ni);
    d.push_back(di);
    scale = std::max(scale, std::abs(di));
  }
  const int mu = static_cast<int>(n.size());
  const double tol = 1e-9 * scale;
  std::vector<Eigen::Vector3d> verts;
  for (int i = 0; i < mu; ++i)
    for (int j = i + 1; j < mu; ++j)
      for (int k = j + 1; k < mu; ++k) {
        Eigen::Matrix3d M;
        M.row(0) = n[i].transpose();
        M.row(1) = n[j].transpose();
        M.row(2) = n[k].transpose();
        if (std::abs(M.determinant()) < 1e-10) continue;
        const Eigen::Vector3d v = M.partialPivLu().solve(Eigen::Vector3d(d[i], d[j], d[k]));
        bool inside = true;
        for (int l = 0; l < mu && inside; ++l) inside = n[l].dot(v) <= d[l] + tol;
        if (!inside) continue;
        bool dup = false;
        for (const auto& w : verts) dup = dup || (w - v).norm() <= 10 * tol;
        if (!dup) verts.push_back(v);
      }
  if (verts.size() < 4) {
    throw std::invalid_argument("polytope is empty or flat: " + std::to_string(verts.size()) +
                                " vertices");
  }
  PolytopeGeometry out;
  out.vertices.resize(3, static_cast<Eigen::Index>(verts.size()));
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < verts.size(); ++i) {
    out.vertices.col(i) = verts[i];
    q += verts[i];
  }
  q /= static_cast<double>(verts.size());
  // Tetrahedra (q, facet fan triangle) over every facet with >= 3 vertices.
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int f = 0; f < mu; ++f) {
    std::vector<Eigen::Vector3d> fv;
    for (const auto& v : verts) {
      if (std::abs(n[f].dot(v) - d[f]) <= 10 * tol) fv.push_back(v);
    }
    if (fv.size() < 3) continue;
    Eigen::Vector3d fc = Eigen::Vector3d::Zero();
    for (const auto& v : fv) fc += v;
    fc /= static_cast<double>(fv.size());
    const Eigen::Vector3d e1 = (fv[0] - fc).normalized();
    const Eigen::Vector3d e2 = n[f].cross(e1);
    std::sort(fv.begin(), fv.end(), [&](const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
      return std::atan2((a - fc).dot(e2), (a - fc).dot(e1)) <
             std::atan2((c - fc).dot(e2), (c - fc).dot(e1));
    });
    for (std::size_t t = 1; t + 1 < fv.size(); ++t) {
      Eigen::Matrix3d T;
      T.col(0) = fv[0] - q;
      T.col(1) = fv[t] - q;
      T.col(2) = fv[t + 1] - q;
      const double vol = std::abs(T.determinant()) / 6.0;
      volume += vol;
      moment += vol * (q + fv[0] + fv[t] + fv[t + 1]) / 4.0;
    }
  }
  if (!(volume > 0.0)) throw std::invalid_argument("polytope is flat (zero volume)");
  out.volume = volume;
  out.centroid = moment / volume;
  return out;
}

}  // namespace spatialchain
