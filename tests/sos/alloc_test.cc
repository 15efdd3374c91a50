// The closed-form collision constraints must not allocate in Calc/CalcDiff: count every
// operator new of this binary while they run.
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "spatialchain/sos/collision_constraint.h"
#include "test_util.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// GCC pairs the replaced operator new with free() below and warns; both are ours and match.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace spatialchain {
namespace {

TEST(CollisionConstraintAllocation, ClosedFormCalcAndCalcDiffDoNotAllocate) {
  std::mt19937 rng(71);
  Eigen::Matrix3Xd v(3, 5);
  v << 0.1, -0.1, 0, 0, 0.02, 0, 0.02, 0.1, -0.1, 0.01, 0.01, 0, 0.02, 0.03, 0.15;
  std::vector<PlacedShape> shapes;
  for (const Shape& s :
       {Shape::Box({0.1, 0.05, 0.2}), Shape::Ellipsoid({0.1, 0.2, 0.1}), Shape::Capsule(0.05, 0.2),
        Shape::Polytope(v), Shape::Superellipsoid({0.1, 0.1, 0.2}, 4)}) {
    PlacedShape ps{"l", "t", s, Eigen::Isometry3d::Identity()};
    ps.origin.translation() = 0.03 * test::RandomUnit(rng);
    shapes.push_back(ps);
  }
  const auto model = std::make_shared<const AlphaModel>(shapes, AlphaOptions{});
  const ConvexRegion region = test::RandomRegion(rng, Eigen::Vector3d::Zero(), 6);
  for (CollisionForm form : {CollisionForm::kAlpha, CollisionForm::kFaces}) {
    for (double smoothing : {0.0, 0.01}) {
      if (form == CollisionForm::kAlpha && smoothing > 0.0) continue;
      CollisionConstraintOptions o;
      o.form = form;
      o.smoothing = smoothing;
      const auto c = MakeCollisionConstraint(model, region, 2, o);
      auto data = c->CreateData();
      const Eigen::VectorXd x =
          test::PoseVector(0.1 * test::RandomUnit(rng), test::RandomQuat(rng));
      const Eigen::VectorXd u = Eigen::VectorXd::Zero(2);
      const long before = g_allocations.load();
      for (int k = 0; k < 10; ++k) {
        c->Calc(data.get(), x, u);
        c->CalcDiff(data.get(), x, u);
      }
      EXPECT_EQ(g_allocations.load() - before, 0) << CollisionFormName(form) << " " << smoothing;
      EXPECT_TRUE(data->c.allFinite());
    }
  }
  // The counter works.
  const long before = g_allocations.load();
  auto* p = new std::vector<int>(10);
  delete p;
  EXPECT_GE(g_allocations.load() - before, 2);
}

}  // namespace
}  // namespace spatialchain
