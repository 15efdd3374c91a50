// Scaling factor α (value + gradient) per method and link shape, and the collision constraints.
//
// One link shape (about 0.1–0.2 m) inside a 10-face region (a box plus 4 oblique faces) at a
// fixed pose with α ≈ 0.6. Closed form: expected well below 1 µs. SOS: one SDP per face
// (CSDP or DSDP), milliseconds. Run with --benchmark_repetitions=N and read the medians.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "spatialchain/sos/alpha.h"
#include "spatialchain/sos/collision_constraint.h"
#include "spatialchain/sos/polynomial.h"
#include "spatialchain/sos/region.h"

namespace spatialchain {
namespace {

ConvexRegion BenchRegion() {
  std::mt19937 rng(7);
  std::normal_distribution<double> n;
  Eigen::MatrixX3d A(10, 3);
  Eigen::VectorXd b(10);
  const Eigen::Vector3d c(1.0, 0.5, 0.8);
  for (int i = 0; i < 3; ++i) {
    A.row(2 * i) = Eigen::Vector3d::Unit(i).transpose();
    A.row(2 * i + 1) = -Eigen::Vector3d::Unit(i).transpose();
    b[2 * i] = c[i] + 0.4;
    b[2 * i + 1] = -c[i] + 0.4;
  }
  for (int k = 6; k < 10; ++k) {
    const Eigen::Vector3d u = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    A.row(k) = u.transpose();
    b[k] = u.dot(c) + 0.35;
  }
  return ConvexRegion::FromHalfspaces(A, b, c);
}

Eigen::VectorXd BenchPose() {
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  Eigen::VectorXd x(7);
  x << 1.05, 0.45, 0.85, q.x(), q.y(), q.z(), q.w();
  return x;
}

Shape NonConvexQuartic() {
  const Eigen::Vector3d a(0.2, 0.15, 0.1);
  const Polynomial X = Polynomial::Monomial({1, 0, 0}, 1 / a[0]);
  const Polynomial Y = Polynomial::Monomial({0, 1, 0}, 1 / a[1]);
  const Polynomial Z = Polynomial::Monomial({0, 0, 1}, 1 / a[2]);
  const Polynomial f =
      Polynomial::Constant(1) - X.Pow(4) - Y.Pow(4) - Z.Pow(4) + 1.5 * X.Pow(2) * Y.Pow(2);
  return Shape::PolynomialSet({f.ToTerms()}, Eigen::Vector3d(1.5 * a[0], 1.5 * a[1], a[2]));
}

struct ShapeCase {
  std::string name;
  Shape shape;
  int degree;  // SOS degree
};

const std::vector<ShapeCase>& Cases() {
  static const std::vector<ShapeCase> cases = [] {
    Eigen::Matrix3Xd v(3, 8);
    for (int k = 0; k < 8; ++k) {
      v.col(k) =
          Eigen::Vector3d((k & 1) ? 0.1 : -0.1, (k & 2) ? 0.05 : -0.05, (k & 4) ? 0.2 : -0.2) *
          (1.0 + 0.1 * k / 8.0);
    }
    return std::vector<ShapeCase>{
        {"box", Shape::Box({0.1, 0.05, 0.2}), 0},
        {"sphere", Shape::Sphere(0.1), 2},
        {"cylinder", Shape::Cylinder(0.05, 0.3), 2},
        {"capsule", Shape::Capsule(0.05, 0.25), -1},
        {"ellipsoid", Shape::Ellipsoid({0.1, 0.15, 0.05}), 2},
        {"superellipsoid4", Shape::Superellipsoid({0.1, 0.15, 0.08}, 4), 4},
        {"polytope8", Shape::Polytope(v), 0},
        {"nonconvex_quartic", NonConvexQuartic(), 4},
    };
  }();
  return cases;
}

void BM_AlphaClosedForm(benchmark::State& state) {
  const ShapeCase& c = Cases()[state.range(0)];
  const AlphaModel model({{"link", "bench", c.shape, Eigen::Isometry3d::Identity()}}, {});
  const ConvexRegion region = BenchRegion();
  const Eigen::VectorXd x = BenchPose();
  for (auto _ : state) {
    AlphaResult r = model.Evaluate(region, x);
    const double alpha_copy =
        r.alpha;  // a const copy: libbenchmark 1.7.1 + GCC 12 can clobber a non-const double
    benchmark::DoNotOptimize(alpha_copy);
    benchmark::DoNotOptimize(r.gradient.data());
  }
  state.SetLabel(c.name);
}
BENCHMARK(BM_AlphaClosedForm)->DenseRange(0, 6);  // the convex shapes

void BM_AlphaSos(benchmark::State& state, const std::string& backend) {
  const ShapeCase& c = Cases()[state.range(0)];
  AlphaOptions o = ParseAlphaMethod("sos-" + backend);
  o.sos.degree = c.degree;
  const AlphaModel model({{"link", "bench", c.shape, Eigen::Isometry3d::Identity()}}, o);
  const ConvexRegion region = BenchRegion();
  const Eigen::VectorXd x = BenchPose();
  for (auto _ : state) {
    AlphaResult r = model.Evaluate(region, x);
    if (r.status == AlphaStatus::kSdpFailed) state.SkipWithError(r.message.c_str());
    const double alpha_copy =
        r.alpha;  // a const copy: libbenchmark 1.7.1 + GCC 12 can clobber a non-const double
    benchmark::DoNotOptimize(alpha_copy);
  }
  state.SetLabel(c.name + " degree " + std::to_string(model.program(0)->degree()) + ", " +
                 std::to_string(region.num_faces()) + " SDPs");
}
BENCHMARK_CAPTURE(BM_AlphaSos, csdp, std::string("csdp"))
    ->Arg(0)
    ->Arg(4)
    ->Arg(5)
    ->Arg(6)
    ->Arg(7)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_AlphaSos, dsdp, std::string("dsdp"))
    ->Arg(0)
    ->Arg(4)
    ->Arg(5)
    ->Arg(6)
    ->Arg(7)
    ->Unit(benchmark::kMillisecond);

// One Calc + CalcDiff of the closed-form constraints for a link with two shapes.
void BM_CollisionConstraint(benchmark::State& state) {
  const auto form = state.range(0) == 0 ? CollisionForm::kAlpha : CollisionForm::kFaces;
  std::vector<PlacedShape> shapes = {
      {"link", "bench", Shape::Capsule(0.05, 0.25), Eigen::Isometry3d::Identity()},
      {"link", "bench", Shape::Box({0.04, 0.04, 0.06}), Eigen::Isometry3d::Identity()}};
  shapes[1].origin.translation() = Eigen::Vector3d(0, 0, 0.15);
  const auto model = std::make_shared<const AlphaModel>(shapes, AlphaOptions{});
  CollisionConstraintOptions o;
  o.form = form;
  o.smoothing = state.range(1) ? 0.002 : 0.0;
  const auto c = MakeCollisionConstraint(model, BenchRegion(), 1, o);
  auto data = c->CreateData();
  const Eigen::VectorXd x = BenchPose();
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(1);
  for (auto _ : state) {
    c->Calc(data.get(), x, u);
    c->CalcDiff(data.get(), x, u);
    benchmark::DoNotOptimize(data->Cx.data());
  }
  state.SetLabel(std::string(CollisionFormName(form)) + (o.smoothing > 0 ? " smoothed" : "") +
                 ", " + std::to_string(c->nc()) + " rows");
}
BENCHMARK(BM_CollisionConstraint)->Args({0, 0})->Args({1, 0})->Args({1, 1});

}  // namespace
}  // namespace spatialchain
