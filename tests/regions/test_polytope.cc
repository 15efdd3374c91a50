// Half-space intersection (CGAL): vertices, facets, redundancy, volume and centroid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "spatialchain/regions/polytope.h"

namespace spatialchain {
namespace {

// Rows ±axes of the rotated box centre + R·[−h, h].
void BoxRows(const Eigen::Vector3d& c, const Eigen::Matrix3d& R, const Eigen::Vector3d& h,
             Eigen::MatrixX3d* A, Eigen::VectorXd* b) {
  A->resize(6, 3);
  b->resize(6);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d n = R.col(i);
    A->row(2 * i) = n.transpose();
    (*b)[2 * i] = n.dot(c) + h[i];
    A->row(2 * i + 1) = -n.transpose();
    (*b)[2 * i + 1] = -n.dot(c) + h[i];
  }
}

void ExpectWellFormed(const Polytope& p, double tol = 1e-9) {
  ASSERT_EQ(p.faces.size(), static_cast<std::size_t>(p.A.rows()));
  ASSERT_EQ(p.rows.size(), static_cast<std::size_t>(p.A.rows()));
  for (Eigen::Index v = 0; v < p.vertices.cols(); ++v) {
    EXPECT_LE((p.A * p.vertices.col(v) - p.b).maxCoeff(), tol) << "vertex " << v << " outside";
    int on = 0;
    for (Eigen::Index j = 0; j < p.A.rows(); ++j) {
      on += std::abs(p.A.row(j).dot(p.vertices.col(v)) - p.b[j]) <= tol;
    }
    EXPECT_GE(on, 3) << "vertex " << v << " is on fewer than 3 facets";
  }
  for (std::size_t j = 0; j < p.faces.size(); ++j) {
    const auto& f = p.faces[j];
    ASSERT_GE(f.size(), 3u);
    Eigen::Vector3d area = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < f.size(); ++k) {
      const Eigen::Vector3d a = p.vertices.col(f[k]);
      EXPECT_NEAR(p.A.row(j).dot(a), p.b[j], tol) << "facet " << j;
      area += a.cross(p.vertices.col(f[(k + 1) % f.size()]));
    }
    // Counter-clockwise seen from outside: the polygon's area vector points along the normal.
    EXPECT_GT(area.dot(p.A.row(static_cast<Eigen::Index>(j)).transpose()), 0.0) << "facet " << j;
    EXPECT_NEAR(p.A.row(j).norm(), 1.0, 1e-12);
  }
  EXPECT_GT((p.b - p.A * p.center).minCoeff(), 0.0);
}

TEST(Polytope, RotatedBoxVolumeCentreVertices) {
  const Eigen::Vector3d c(0.4, -1.0, 2.0), h(0.3, 0.2, 0.7);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::MatrixX3d A;
  Eigen::VectorXd b;
  BoxRows(c, R, h, &A, &b);
  Polytope p;
  std::string why;
  ASSERT_TRUE(
      IntersectHalfspaces(3.0 * A, 3.0 * b, c + R * Eigen::Vector3d(0.2, 0.1, -0.5), &p, &why))
      << why;
  EXPECT_EQ(p.A.rows(), 6);
  EXPECT_EQ(p.vertices.cols(), 8);
  EXPECT_NEAR(p.volume, 8.0 * h.prod(), 1e-12);
  EXPECT_LT((p.center - c).norm(), 1e-12);
  for (const auto& f : p.faces) EXPECT_EQ(f.size(), 4u);
  ExpectWellFormed(p);
}

TEST(Polytope, BoxPolytopeMatchesTheHalfspaceIntersection) {
  const Eigen::Vector3d o(1.0, 2.0, -0.5), lo(-0.3, -0.1, -0.7), hi(0.5, 0.2, 0.1);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(-1.1, Eigen::Vector3d(0.3, -1, 2).normalized()).toRotationMatrix();
  const Polytope box = BoxPolytope(o, R, lo, hi);
  ExpectWellFormed(box);
  EXPECT_NEAR(box.volume, (hi - lo).prod(), 1e-15);
  Polytope p;
  std::string why;
  ASSERT_TRUE(IntersectHalfspaces(box.A, box.b, o, &p, &why)) << why;
  EXPECT_NEAR(p.volume, box.volume, 1e-12);
  EXPECT_LT((p.center - box.center).norm(), 1e-12);
  EXPECT_EQ(p.rows, box.rows);
  EXPECT_TRUE(p.A.isApprox(box.A, 1e-15));
  ASSERT_EQ(p.vertices.cols(), 8);
  for (int k = 0; k < 8; ++k) {
    EXPECT_LT((p.vertices.colwise() - box.vertices.col(k)).colwise().norm().minCoeff(), 1e-12);
  }
}

TEST(Polytope, RedundantAndDuplicateRowsAreRemoved) {
  Eigen::MatrixX3d box;
  Eigen::VectorXd bb;
  BoxRows(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Ones(), &box, &bb);
  Eigen::MatrixX3d A(10, 3);
  Eigen::VectorXd b(10);
  A << 1, 1, 1,      // cuts a corner: x + y + z ≤ 2 (kept)
      box, 0, 0, 2,  // 2z ≤ 4: redundant
      1, 1, 1,       // duplicate of row 0
      1, 1, 0;       // x + y ≤ 2 touches the box edge only: weakly redundant
  b << 2, bb, 4, 2, 2;
  Polytope p;
  std::string why;
  ASSERT_TRUE(IntersectHalfspaces(A, b, Eigen::Vector3d::Zero(), &p, &why)) << why;
  EXPECT_EQ(p.A.rows(), 7);
  EXPECT_EQ(p.rows, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_NEAR(p.volume, 8.0 - 1.0 / 6.0, 1e-12);
  EXPECT_EQ(p.vertices.cols(), 10);
  ExpectWellFormed(p);
}

TEST(Polytope, TetrahedronCentroid) {
  // x, y, z ≥ 0, x + y + z ≤ 1.
  Eigen::MatrixX3d A(4, 3);
  A << -1, 0, 0, 0, -1, 0, 0, 0, -1, 1, 1, 1;
  Eigen::VectorXd b(4);
  b << 0, 0, 0, 1;
  Polytope p;
  std::string why;
  ASSERT_TRUE(IntersectHalfspaces(A, b, Eigen::Vector3d::Constant(0.1), &p, &why)) << why;
  EXPECT_EQ(p.vertices.cols(), 4);
  EXPECT_NEAR(p.volume, 1.0 / 6.0, 1e-14);
  EXPECT_LT((p.center - Eigen::Vector3d::Constant(0.25)).norm(), 1e-14);
  ExpectWellFormed(p);
}

TEST(Polytope, RandomPolytopesAgainstMonteCarlo) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const int m = 6 + trial * 3;
    Eigen::MatrixX3d A(m, 3);
    Eigen::VectorXd b(m);
    for (int j = 0; j < m; ++j) {
      const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      A.row(j) = n.transpose();
      b[j] = 0.3 + 0.7 * std::abs(u(rng));
    }
    // Bounded for sure: add the cube |x_i| ≤ 1.
    Eigen::MatrixX3d box;
    Eigen::VectorXd bb;
    BoxRows(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Ones(), &box,
            &bb);
    Eigen::MatrixX3d AA(m + 6, 3);
    Eigen::VectorXd ba(m + 6);
    AA << A, box;
    ba << b, bb;
    Polytope p;
    std::string why;
    ASSERT_TRUE(IntersectHalfspaces(AA, ba, Eigen::Vector3d::Zero(), &p, &why)) << why;
    ExpectWellFormed(p, 1e-9);
    // Dropped rows are implied by the vertices.
    for (int j = 0; j < m + 6; ++j) {
      EXPECT_LE((p.vertices.transpose() * AA.row(j).transpose()).maxCoeff(), ba[j] + 1e-9);
    }
    int inside = 0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    const int samples = 40000;
    for (int s = 0; s < samples; ++s) {
      const Eigen::Vector3d x(u(rng), u(rng), u(rng));
      if (((AA * x - ba).array() <= 0.0).all()) {
        ++inside;
        mean += x;
      }
    }
    const double mc = 8.0 * inside / samples;
    EXPECT_NEAR(p.volume, mc, 4.0 * 8.0 * std::sqrt(mc / 8.0 * (1 - mc / 8.0) / samples))
        << "trial " << trial;
    EXPECT_LT((p.center - mean / inside).norm(), 0.03) << "trial " << trial;
  }
}

TEST(Polytope, ErrorsAreReported) {
  Eigen::MatrixX3d box;
  Eigen::VectorXd bb;
  BoxRows(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d::Ones(), &box, &bb);
  Polytope p;
  std::string why;
  EXPECT_FALSE(IntersectHalfspaces(box, bb, Eigen::Vector3d(1.0, 0, 0), &p, &why));
  EXPECT_NE(why.find("strictly inside"), std::string::npos) << why;
  EXPECT_FALSE(IntersectHalfspaces(box.topRows(5), bb.head(5), Eigen::Vector3d::Zero(), &p, &why));
  EXPECT_NE(why.find("unbounded"), std::string::npos) << why;
  EXPECT_FALSE(IntersectHalfspaces(box, bb.head(5), Eigen::Vector3d::Zero(), &p, &why));
  Eigen::MatrixX3d A = box;
  A(0, 0) = std::nan("");
  EXPECT_FALSE(IntersectHalfspaces(A, bb, Eigen::Vector3d::Zero(), &p, &why));
  EXPECT_NE(why.find("finite"), std::string::npos) << why;
}

}  // namespace
}  // namespace spatialchain

namespace spatialchain {
namespace {

TEST(Polytope, ParallelDuplicateRowsAreMergedKeepingTheTighterOne) {
  std::mt19937 rng(7);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d c(0.3, -0.2, 0.5), h(1.0, 1.0, 1.0);
  Eigen::MatrixX3d cube;
  Eigen::VectorXd cb;
  BoxRows(c, R, h, &cube, &cb);
  Polytope plain;
  std::string why;
  ASSERT_TRUE(IntersectHalfspaces(cube, cb, c, &plain, &why)) << why;
  ASSERT_EQ(plain.A.rows(), 6);
  ASSERT_NEAR(plain.volume, 8.0, 1e-9);

  // Each face three times: the exact one, one 0.1 looser, one 1e-3 looser and scaled by 2.5
  // (still parallel); in shuffled order so that the tight copy is not always first.
  Eigen::MatrixX3d A(18, 3);
  Eigen::VectorXd b(18);
  std::vector<int> order(18);
  for (int i = 0; i < 18; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<int> tight_row(6, -1);
  for (int i = 0; i < 18; ++i) {
    const int face = i % 6, copy = i / 6;
    const int row = order[i];
    double scale = 1.0, offset = 0.0;
    if (copy == 1) offset = 0.1;
    if (copy == 2) scale = 2.5, offset = 1e-3;
    A.row(row) = scale * cube.row(face);
    b[row] = scale * (cb[face] + offset);
    if (copy == 0) tight_row[face] = row;
  }
  Polytope p;
  ASSERT_TRUE(IntersectHalfspaces(A, b, c, &p, &why)) << why;
  EXPECT_EQ(p.A.rows(), 6);
  EXPECT_NEAR(p.volume, plain.volume, 1e-9);
  EXPECT_LT((p.center - plain.center).norm(), 1e-9);
  EXPECT_EQ(p.vertices.cols(), 8);
  for (Eigen::Index k = 0; k < plain.vertices.cols(); ++k) {
    EXPECT_LT((p.vertices.colwise() - plain.vertices.col(k)).colwise().norm().minCoeff(), 1e-9);
  }
  // Each kept row is the tight copy of its face.
  std::vector<int> kept = p.rows;
  std::sort(kept.begin(), kept.end());
  std::vector<int> expected = tight_row;
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(kept, expected);
  for (Eigen::Index j = 0; j < p.A.rows(); ++j) {
    const int in = p.rows[j];
    EXPECT_LT((p.A.row(j) - A.row(in).normalized()).norm(), 1e-12);
    EXPECT_NEAR(p.b[j], b[in] / A.row(in).norm(), 1e-12);
  }
  ExpectWellFormed(p);

  // Only loose copies of one face (+x): the tightest of them bounds the polytope.
  Eigen::MatrixX3d L(8, 3);
  Eigen::VectorXd lb(8);
  L << cube, cube.row(0), 3.0 * cube.row(0);
  lb << cb, 0.0, 0.0;
  lb[0] = cb[0] + 0.3;
  lb[6] = cb[0] + 0.2;
  lb[7] = 3.0 * (cb[0] + 0.25);
  ASSERT_TRUE(IntersectHalfspaces(L, lb, c, &p, &why)) << why;
  EXPECT_EQ(p.A.rows(), 6);
  EXPECT_NEAR(p.volume, 2.2 * 2.0 * 2.0, 1e-9);
  EXPECT_NE(std::find(p.rows.begin(), p.rows.end(), 6), p.rows.end());
  ExpectWellFormed(p);
}

}  // namespace
}  // namespace spatialchain

namespace spatialchain {
namespace {

// Vertices by brute force: every feasible intersection of three rows (merged within 1e-9).
std::vector<Eigen::Vector3d> BruteVertices(const Eigen::MatrixX3d& A, const Eigen::VectorXd& b) {
  std::vector<Eigen::Vector3d> out;
  const int m = static_cast<int>(A.rows());
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      for (int k = j + 1; k < m; ++k) {
        Eigen::Matrix3d N;
        N << A.row(i), A.row(j), A.row(k);
        if (std::abs(N.determinant()) < 1e-9) continue;
        const Eigen::Vector3d v = N.partialPivLu().solve(Eigen::Vector3d(b[i], b[j], b[k]));
        if ((A * v - b).maxCoeff() > 1e-9) continue;
        bool seen = false;
        for (const auto& w : out) seen = seen || (w - v).norm() < 1e-9;
        if (!seen) out.push_back(v);
      }
    }
  }
  return out;
}

// The dual hull (incremental, exact orientation) on inputs with vertices of degree > 3 and rows
// that only touch the polytope: the vertices and the irredundant rows equal the brute force.
TEST(Polytope, DegenerateInputsAgainstBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int degenerate_vertices = 0;
  for (int trial = 0; trial < 24; ++trial) {
    // Cube |x_i| ≤ 1, the corner cuts ±x ± y ± z ≤ s (s = 2: through the cube's edge midpoints,
    // vertices of degree 4; s = 3: through the corners, rows only touching), an octahedron
    // alone (s = 1 without the cube, degree 4), and random extra rows in half of the trials.
    const int kind = trial % 3;
    std::vector<Eigen::Vector3d> rows;
    std::vector<double> offsets;
    if (kind != 2) {
      for (int i = 0; i < 3; ++i) {
        for (double sign : {1.0, -1.0}) {
          rows.push_back(sign * Eigen::Vector3d::Unit(i));
          offsets.push_back(1.0);
        }
      }
    }
    for (int s = 0; s < 8; ++s) {
      rows.emplace_back(s & 1 ? -1.0 : 1.0, s & 2 ? -1.0 : 1.0, s & 4 ? -1.0 : 1.0);
      offsets.push_back(kind == 0 ? 2.0 : kind == 1 ? 3.0 : 1.0);
    }
    if (trial % 2 == 1) {
      for (int e = 0; e < 6; ++e) {
        rows.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized());
        offsets.push_back(0.5 + 0.5 * std::abs(u(rng)));
      }
    }
    const Eigen::Matrix3d R =
        trial < 12 ? Eigen::Matrix3d::Identity()
                   : Eigen::Matrix3d(Eigen::AngleAxisd(
                         u(rng) * 3.0, Eigen::Vector3d(u(rng), u(rng), 1.0).normalized()));
    const int m = static_cast<int>(rows.size());
    Eigen::MatrixX3d A(m, 3);
    Eigen::VectorXd b(m);
    for (int j = 0; j < m; ++j) {
      A.row(j) = (R * rows[j]).transpose();
      b[j] = offsets[j];
    }
    const Eigen::Vector3d interior =
        trial % 4 < 2 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(0.05, -0.1, 0.08);
    Polytope p;
    std::string why;
    ASSERT_TRUE(IntersectHalfspaces(A, b, interior, &p, &why)) << why << ", trial " << trial;
    ExpectWellFormed(p, 1e-9);
    // Unit rows for the brute force (IntersectHalfspaces normalises too).
    Eigen::MatrixX3d U = A;
    Eigen::VectorXd c = b;
    for (int j = 0; j < m; ++j) {
      c[j] /= A.row(j).norm();
      U.row(j) /= A.row(j).norm();
    }
    const std::vector<Eigen::Vector3d> brute = BruteVertices(U, c);
    ASSERT_EQ(static_cast<std::size_t>(p.vertices.cols()), brute.size()) << "trial " << trial;
    for (const auto& v : brute) {
      double best = 1e9;
      for (Eigen::Index k = 0; k < p.vertices.cols(); ++k)
        best = std::min(best, (p.vertices.col(k) - v).norm());
      EXPECT_LT(best, 1e-9) << "trial " << trial;
      int on = 0;
      for (int j = 0; j < m; ++j) on += std::abs(U.row(j).dot(v) - c[j]) < 1e-9;
      degenerate_vertices += on > 3;
    }
    // A row is kept iff the brute-force vertices on it span a facet (≥ 3, not collinear).
    std::vector<int> expected;
    for (int j = 0; j < m; ++j) {
      std::vector<Eigen::Vector3d> on;
      for (const auto& v : brute) {
        if (std::abs(U.row(j).dot(v) - c[j]) < 1e-9) on.push_back(v);
      }
      bool facet = false;
      for (std::size_t q = 2; q < on.size() && !facet; ++q) {
        facet = (on[1] - on[0]).cross(on[q] - on[0]).norm() > 1e-9;
      }
      if (facet) expected.push_back(j);
    }
    std::vector<int> kept = p.rows;
    std::sort(kept.begin(), kept.end());
    EXPECT_EQ(kept, expected) << "trial " << trial;
  }
  EXPECT_GT(degenerate_vertices, 100);
}

}  // namespace
}  // namespace spatialchain
