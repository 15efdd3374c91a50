#include "spatialchain/regions/kdtree_cloud.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

// Equal distances: lower index first, so results do not depend on the traversal order.
#define NANOFLANN_FIRST_MATCH
#include <nanoflann.hpp>

namespace spatialchain {

namespace {

// nanoflann dataset adaptor over the owned cloud (no copy).
struct CloudAdaptor {
  const PointCloud* cloud = nullptr;
  size_t kdtree_get_point_count() const { return static_cast<size_t>(cloud->cols()); }
  double kdtree_get_pt(size_t i, size_t dim) const {
    return (*cloud)(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(i));
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>,
                                                 CloudAdaptor, 3, uint32_t>;

// nanoflann 1.4.x names; 1.5 renamed the tree members with a trailing underscore.
#if NANOFLANN_VERSION >= 0x150
#define SC_KD_ROOT(t) (t).root_node_
#define SC_KD_VACC(t) (t).vAcc_
#else
#define SC_KD_ROOT(t) (t).root_node
#define SC_KD_VACC(t) (t).vAcc
#endif

void SortByDistanceThenIndex(std::vector<std::pair<uint32_t, double>>* matches) {
  std::sort(matches->begin(), matches->end(), [](const auto& x, const auto& y) {
    return x.second < y.second || (x.second == y.second && x.first < y.first);
  });
}

// Distinct indices in [0, n) into ascending order. Many of them (a crop of a dense cloud): one
// bitmap pass (per-thread buffer, n/64 words) instead of a comparison sort.
void SortDistinctIndices(int n, std::vector<int>* v) {
  if (v->size() < 64) {
    std::sort(v->begin(), v->end());
    return;
  }
  thread_local std::vector<std::uint64_t> bits;
  bits.assign((static_cast<std::size_t>(n) + 63) / 64, 0);
  for (int i : *v) bits[static_cast<std::size_t>(i) >> 6] |= std::uint64_t{1} << (i & 63);
  std::size_t k = 0;
  for (std::size_t w = 0; w < bits.size(); ++w) {
    for (std::uint64_t b = bits[w]; b != 0; b &= b - 1) {
      (*v)[k++] = static_cast<int>(w * 64 + static_cast<std::size_t>(__builtin_ctzll(b)));
    }
  }
}

}  // namespace

struct KdTreeCloud::Impl {
  PointCloud cloud;
  CloudAdaptor adaptor;
  std::unique_ptr<Tree> tree;
  std::vector<Eigen::Vector3d> ordered;  // ordered[i] = cloud.col(vAcc[i]): leaves contiguous

  void Build() {
    if (!cloud.allFinite()) {
      throw std::invalid_argument("KdTreeCloud: expected finite points, got a NaN/inf coordinate");
    }
    adaptor.cloud = &cloud;
    tree.reset();
    if (cloud.cols() > 0) {
      tree = std::make_unique<Tree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    }
    ordered.clear();
    if (!tree) return;
    const auto& vacc = SC_KD_VACC(*tree);
    ordered.resize(vacc.size());
    for (std::size_t i = 0; i < ordered.size(); ++i) ordered[i] = cloud.col(vacc[i]);
  }

  // Calls leaf(begin, end) for the vAcc range of every leaf whose cell meets [lo, hi].
  template <class Leaf>
  void ForLeaves(const typename Tree::Node* node, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, const Leaf& leaf) const {
    if (node->child1 == nullptr && node->child2 == nullptr) {
      leaf(node->node_type.lr.left, node->node_type.lr.right);
      return;
    }
    const int f = node->node_type.sub.divfeat;
    if (lo[f] <= node->node_type.sub.divlow) ForLeaves(node->child1, lo, hi, leaf);
    if (hi[f] >= node->node_type.sub.divhigh) ForLeaves(node->child2, lo, hi, leaf);
  }

  // Collects the indices of the points in [lo, hi] below `node` (nanoflann: child1 holds the
  // points with x_f ≤ divlow, child2 those with x_f ≥ divhigh).
  void CollectAligned(const typename Tree::Node* node, const Eigen::Vector3d& lo,
                      const Eigen::Vector3d& hi, std::vector<int>* out) const {
    if (node->child1 == nullptr && node->child2 == nullptr) {
      const auto& vacc = SC_KD_VACC(*tree);
      for (auto i = node->node_type.lr.left; i < node->node_type.lr.right; ++i) {
        const uint32_t idx = vacc[i];
        const auto p = cloud.col(idx);
        if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) {
          out->push_back(static_cast<int>(idx));
        }
      }
      return;
    }
    const int f = node->node_type.sub.divfeat;
    if (lo[f] <= node->node_type.sub.divlow) CollectAligned(node->child1, lo, hi, out);
    if (hi[f] >= node->node_type.sub.divhigh) CollectAligned(node->child2, lo, hi, out);
  }
};

KdTreeCloud::KdTreeCloud() : KdTreeCloud(PointCloud(3, 0)) {}

KdTreeCloud::KdTreeCloud(PointCloud cloud) : impl_(std::make_unique<Impl>()) {
  impl_->cloud = std::move(cloud);
  impl_->Build();
}

KdTreeCloud::~KdTreeCloud() = default;
KdTreeCloud::KdTreeCloud(KdTreeCloud&&) noexcept = default;
KdTreeCloud& KdTreeCloud::operator=(KdTreeCloud&&) noexcept = default;

void KdTreeCloud::Rebuild(PointCloud cloud) {
  impl_->tree.reset();
  impl_->cloud = std::move(cloud);
  impl_->Build();
}

const PointCloud& KdTreeCloud::cloud() const { return impl_->cloud; }
int KdTreeCloud::size() const { return static_cast<int>(impl_->cloud.cols()); }
Eigen::Vector3d KdTreeCloud::point(int i) const { return impl_->cloud.col(i); }

int KdTreeCloud::Nearest(const Eigen::Vector3d& query, int k, std::vector<int>* indices,
                         std::vector<double>* sq_dists) const {
  if (k < 0)
    throw std::invalid_argument("KdTreeCloud::Nearest: expected k >= 0, got " + std::to_string(k));
  indices->clear();
  if (sq_dists) sq_dists->clear();
  const int n = std::min(k, size());
  if (n == 0) return 0;
  std::vector<uint32_t> idx(static_cast<size_t>(n));
  std::vector<double> d2(static_cast<size_t>(n));
  nanoflann::KNNResultSet<double, uint32_t> result(static_cast<size_t>(n));
  result.init(idx.data(), d2.data());
  impl_->tree->findNeighbors(result, query.data(), nanoflann::SearchParams());
  const int found = static_cast<int>(result.size());
  for (int i = 0; i < found; ++i) {
    indices->push_back(static_cast<int>(idx[i]));
    if (sq_dists) sq_dists->push_back(d2[i]);
  }
  return found;
}

void KdTreeCloud::RadiusSearch(const Eigen::Vector3d& query, double radius,
                               std::vector<int>* indices, std::vector<double>* sq_dists) const {
  if (!(radius >= 0.0)) {
    throw std::invalid_argument("KdTreeCloud::RadiusSearch: expected radius >= 0, got " +
                                std::to_string(radius));
  }
  indices->clear();
  if (sq_dists) sq_dists->clear();
  if (empty()) return;
  // nanoflann keeps d² < r²; nudge r² up one ulp-ish so that points exactly at r are kept, then
  // filter exactly.
  const double r2 = radius * radius;
  std::vector<std::pair<uint32_t, double>> matches;
  nanoflann::SearchParams params;
  params.sorted = false;
  impl_->tree->radiusSearch(query.data(), std::nextafter(r2, HUGE_VAL), matches, params);
  SortByDistanceThenIndex(&matches);
  for (const auto& m : matches) {
    if (m.second > r2) continue;
    indices->push_back(static_cast<int>(m.first));
    if (sq_dists) sq_dists->push_back(m.second);
  }
}

void KdTreeCloud::PointsInAlignedBox(const Eigen::AlignedBox3d& box,
                                     std::vector<int>* indices) const {
  indices->clear();
  if (empty() || box.isEmpty()) return;
  impl_->CollectAligned(SC_KD_ROOT(*impl_->tree), box.min(), box.max(), indices);
  SortDistinctIndices(size(), indices);
}

void KdTreeCloud::PointsInBox(const Eigen::Vector3d& center, const Eigen::Matrix3d& axes,
                              const Eigen::Vector3d& half_extents,
                              std::vector<int>* indices) const {
  indices->clear();
  if (empty()) return;
  // World AABB of the oriented box, then the exact test in the box frame.
  const Eigen::Vector3d reach = axes.cwiseAbs() * half_extents;
  impl_->CollectAligned(SC_KD_ROOT(*impl_->tree), center - reach, center + reach, indices);
  const Eigen::Matrix3d axes_t = axes.transpose();
  size_t kept = 0;
  for (size_t i = 0; i < indices->size(); ++i) {
    const Eigen::Vector3d local = axes_t * (impl_->cloud.col((*indices)[i]) - center);
    if ((local.cwiseAbs().array() <= half_extents.array()).all())
      (*indices)[kept++] = (*indices)[i];
  }
  indices->resize(kept);
  SortDistinctIndices(size(), indices);
}

void KdTreeCloud::PointsInBox(const Eigen::Vector3d& center, const Eigen::Matrix3d& axes,
                              const Eigen::Vector3d& half_extents, std::vector<int>* indices,
                              std::vector<Eigen::Vector3d>* world,
                              std::vector<Eigen::Vector3d>* local) const {
  indices->clear();
  world->clear();
  local->clear();
  if (empty()) return;
  const Eigen::Vector3d reach = axes.cwiseAbs() * half_extents;
  const Eigen::Vector3d lo = center - reach, hi = center + reach;
  const auto& vacc = SC_KD_VACC(*impl_->tree);
  const std::vector<Eigen::Vector3d>& ordered = impl_->ordered;
  // Leaves first, then one pass into outputs sized for all their points (no push_back).
  thread_local std::vector<std::pair<std::size_t, std::size_t>> leaves;
  leaves.clear();
  std::size_t bound = 0;
  impl_->ForLeaves(SC_KD_ROOT(*impl_->tree), lo, hi, [&](std::size_t begin, std::size_t end) {
    leaves.emplace_back(begin, end);
    bound += end - begin;
  });
  indices->resize(bound);
  world->resize(bound);
  local->resize(bound);
  std::size_t n = 0;
  for (const auto& leaf : leaves) {
    for (std::size_t i = leaf.first; i < leaf.second; ++i) {
      const Eigen::Vector3d& p = ordered[i];
      if (!((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())) continue;
      // The same tests, in the same arithmetic, as the sorted PointsInBox above (and
      // LocalBox::ToLocal), in scalars: Eigen's temporaries stall on store forwarding here.
      const double d0 = p.x() - center.x(), d1 = p.y() - center.y(), d2 = p.z() - center.z();
      double y[3];
      for (int r = 0; r < 3; ++r) y[r] = axes(0, r) * d0 + axes(1, r) * d1 + axes(2, r) * d2;
      if (!(std::abs(y[0]) <= half_extents.x() && std::abs(y[1]) <= half_extents.y() &&
            std::abs(y[2]) <= half_extents.z())) {
        continue;
      }
      (*indices)[n] = static_cast<int>(vacc[i]);
      (*world)[n] = p;
      (*local)[n] = Eigen::Vector3d(y[0], y[1], y[2]);
      ++n;
    }
  }
  indices->resize(n);
  world->resize(n);
  local->resize(n);
}

}  // namespace spatialchain
