#include "spatialchain/regions/link_seed.h"

#include <algorithm>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

namespace spatialchain {

bool LinkSeed::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (!p1.allFinite() || !p2.allFinite()) {
    msg << "expected finite segment ends, got (" << p1.transpose() << ") and (" << p2.transpose()
        << ")";
  } else if (!box.allFinite() || box.x() < 0.0 || box.y() <= 0.0 || box.z() <= 0.0) {
    msg << "expected box (a, b, c) with a >= 0, b > 0, c > 0, got (" << box.transpose() << ")";
  } else if ((p2 - p1).norm() < kPointSeedLength && box.x() <= 0.0) {
    msg << "expected a > 0 for a point seed (zero-length segment), got a = " << box.x();
  } else if (keep_radii.size() != keep_points.cols()) {
    msg << "expected one keep radius per keep point (" << keep_points.cols() << "), got "
        << keep_radii.size();
  } else if (!keep_points.allFinite() || !keep_radii.allFinite() ||
             (keep_radii.array() < 0.0).any()) {
    msg << "expected finite keep points and radii >= 0";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

double LinkSeed::Support(const Eigen::Vector3d& n, Eigen::Vector3d* argmax) const {
  double h = n.dot(p1);
  Eigen::Vector3d best = p1;
  if (n.dot(p2) > h) {
    h = n.dot(p2);
    best = p2;
  }
  for (int i = 0; i < keep_points.cols(); ++i) {
    const double v = n.dot(keep_points.col(i)) + keep_radii[i];
    if (v > h) {
      h = v;
      best = keep_points.col(i) + keep_radii[i] * n;
    }
  }
  if (argmax) *argmax = best;
  return h;
}

namespace {

// Closest point to q of conv(points) by Wolfe's minimum-norm-point algorithm (exact up to
// round-off; at most 4 points in the corral in 3-D). Max bounds the number of points: with a
// fixed bound every buffer lives on the stack (the regions call this per cloud point and tick),
// Eigen::Dynamic for more points.
template <int Max>
Eigen::Vector3d ClosestInHull(const Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, Max>& pts,
                              const Eigen::Vector3d& q) {
  constexpr int kMaxK = Max == Eigen::Dynamic ? Eigen::Dynamic : Max + 1;
  using Indices = Eigen::Matrix<int, Eigen::Dynamic, 1, 0, Max, 1>;
  using Weights = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, Max, 1>;
  using System = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxK, kMaxK>;
  using Rhs = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxK, 1>;
  const int m = static_cast<int>(pts.cols());
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, Max> y(3, m);
  double scale = 0.0;
  int start = 0;
  for (int i = 0; i < m; ++i) {
    y.col(i) = pts.col(i) - q;
    scale = std::max(scale, y.col(i).squaredNorm());
    if (y.col(i).squaredNorm() < y.col(start).squaredNorm()) start = i;
  }
  // The corral (its points, weights) in the first `size` entries; a subset of distinct points.
  Indices corral(m), keep_c(m);
  Weights w(m), keep_w(m);
  int size = 1;
  corral[0] = start;
  w[0] = 1.0;
  Eigen::Vector3d x = pts.col(start) - q;  // = y.col(start), read from pts (m >= 1)
  const double eps = 1e-12 * std::max(scale, 1e-30);
  for (int major = 0; major < 100; ++major) {
    int j = 0;
    for (int i = 1; i < m; ++i) {
      if (x.dot(y.col(i)) < x.dot(y.col(j))) j = i;
    }
    if (x.squaredNorm() - x.dot(y.col(j)) <= eps) break;  // optimal
    if (std::find(corral.data(), corral.data() + size, j) != corral.data() + size)
      break;  // round-off
    corral[size] = j;
    w[size++] = 0.0;
    for (int minor = 0; minor < 10; ++minor) {
      // Affine minimiser: [YᵀY 1; 1ᵀ 0] [a; μ] = [0; 1].
      const int k = size;
      System K = System::Zero(k + 1, k + 1);
      Rhs rhs = Rhs::Zero(k + 1);
      for (int a = 0; a < k; ++a) {
        for (int b = 0; b < k; ++b) K(a, b) = y.col(corral[a]).dot(y.col(corral[b]));
        K(a, k) = K(k, a) = 1.0;
      }
      rhs[k] = 1.0;
      const Rhs sol = K.colPivHouseholderQr().solve(rhs);
      bool interior = sol.allFinite();
      for (int a = 0; a < k && interior; ++a) interior = sol[a] > 1e-14;
      if (interior) {
        for (int a = 0; a < k; ++a) w[a] = sol[a];
        break;
      }
      // Step from w towards the affine minimiser until a weight reaches zero; drop it.
      double theta = 1.0;
      for (int a = 0; a < k; ++a) {
        if (sol.allFinite() && sol[a] <= 1e-14 && w[a] - sol[a] > 0.0) {
          theta = std::min(theta, w[a] / (w[a] - sol[a]));
        }
      }
      if (!sol.allFinite()) theta = 0.0;
      int kept = 0;
      for (int a = 0; a < k; ++a) {
        const double wa = sol.allFinite() ? w[a] + theta * (sol[a] - w[a]) : w[a];
        if (wa > 1e-14) {
          keep_c[kept] = corral[a];
          keep_w[kept++] = wa;
        }
      }
      if (kept == 0) {  // degenerate: restart from the newest point
        keep_c[0] = j;
        keep_w[0] = 1.0;
        kept = 1;
      }
      corral.head(kept) = keep_c.head(kept);
      w.head(kept) = keep_w.head(kept);
      size = kept;
    }
    double sum = 0.0;
    for (int a = 0; a < size; ++a) sum += w[a];
    x.setZero();
    for (int a = 0; a < size; ++a) x += (w[a] / sum) * y.col(corral[a]);
  }
  return x + q;
}

// The segment ends and keep centres (the points Separation's hull is of) into *pts.
template <class Points>
void HullPoints(const LinkSeed& seed, Points* pts) {
  pts->resize(3, 2 + seed.keep_points.cols());
  pts->col(0) = seed.p1;
  pts->col(1) = seed.p2;
  pts->rightCols(seed.keep_points.cols()) = seed.keep_points;
}

}  // namespace

double LinkSeed::Separation(const Eigen::Vector3d& q, Eigen::Vector3d* n) const {
  // hull(∪ balls ∪ segment) ⊆ conv(centres, ends) ⊕ ball(r_max): the direction from the
  // closest point of conv(centres, ends) separates by at least dist − r_max.
  constexpr int kInline = 64;  // points handled without the heap (a link's keep balls)
  Eigen::Vector3d closest;
  if (2 + keep_points.cols() <= kInline) {
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kInline> pts;
    HullPoints(*this, &pts);
    closest = ClosestInHull<kInline>(pts, q);
  } else {
    Eigen::Matrix3Xd pts;
    HullPoints(*this, &pts);
    closest = ClosestInHull<Eigen::Dynamic>(pts, q);
  }
  const Eigen::Vector3d to_q = q - closest;
  const double dist = to_q.norm();
  if (!(dist > 1e-12)) return -std::numeric_limits<double>::infinity();
  *n = to_q / dist;
  return n->dot(q) - Support(*n);
}

Eigen::Matrix3d SegmentFrame(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  const Eigen::Vector3d delta = p2 - p1;
  const double length = delta.norm();
  const Eigen::Vector3d d =
      length < kPointSeedLength ? Eigen::Vector3d::UnitX().eval() : Eigen::Vector3d(delta / length);
  Eigen::Vector3d h(d.y(), -d.x(), 0.0);
  const double hn = h.norm();
  if (hn < 1e-9) {
    h = -Eigen::Vector3d::UnitX();
  } else {
    h /= hn;
  }
  Eigen::Matrix3d axes;
  axes.col(0) = d;
  axes.col(1) = h;
  axes.col(2) = d.cross(h).normalized();
  return axes;
}

LocalBox MakeLocalBox(const LinkSeed& seed) {
  std::string why;
  if (!seed.IsValid(&why)) throw std::invalid_argument("LinkSeed: " + why);
  LocalBox box;
  box.center = 0.5 * (seed.p1 + seed.p2);
  box.axes = SegmentFrame(seed.p1, seed.p2);
  box.seed_length = (seed.p2 - seed.p1).norm();
  box.half_extents =
      Eigen::Vector3d(0.5 * box.seed_length + seed.box.x(), seed.box.y(), seed.box.z());
  return box;
}

Eigen::Matrix<double, 3, 8> LocalBox::Corners(double grow) const {
  Eigen::Matrix<double, 3, 8> corners;
  const Eigen::Vector3d e = half_extents.array() + grow;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d s((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
    corners.col(k) = center + axes * s.cwiseProduct(e);
  }
  return corners;
}

}  // namespace spatialchain
