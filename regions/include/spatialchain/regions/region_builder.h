// Free regions for all links from one shared k-d tree, once per control tick.
//
// Per link (RegionMethod::kEllipsoid, Liu et al. 2017, "Planning dynamically feasible
// trajectories for quadrotors using safe flight corridors"):
//  1. crop the cloud to the local box (grown by PlaneShift()) through the k-d tree;
//  2. grow an ellipsoid about the seed: long semi-axis ‖p2 − p1‖/2 along it, short axes
//     shrunk until no cropped point is strictly inside (a point seed uses the Euclidean metric);
//  3. repeatedly take the remaining point p nearest in the ellipsoid metric, add the tangent
//     half-space n·x ≤ n·p of the ellipsoid scaled to touch p, and drop the points behind it;
//  4. move every such plane towards the seed by PlaneShift() = resolution/√2 + margin; if that
//     would cut the seed, stop at the seed (clamped, reported), never crossing the point;
//  5. clip by the local box's 6 planes (and the global bounds), remove redundant half-spaces,
//     compute vertices, volume and centroid.
// Guarantees for a usable() result: the seed segment lies in the region (strictly inside every
// obstacle half-space; on the box walls only when a = 0); no cloud point lies in its interior,
// nor on its boundary when PlaneShift() > 0 (checked for the cloud cropped to the grown box;
// the region is inside the box, so this holds for the whole cloud); when safe(),
// every cropped point is ≥ PlaneShift() away, hence every obstacle surface sampled at
// `resolution` (every surface point within resolution/√2 of a sample) is ≥ margin away from the
// region, provided the seed itself is not inside an obstacle.
//
// RegionMethod::kBox: the local box; points are taken nearest-to-the-seed first and each one
// still inside (grown by the shift) moves the wall that keeps the largest box, stopping at the
// seed. Same guarantees, region always a box in the segment frame.
#pragma once

#include <memory>
#include <vector>

#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/link_seed.h"
#include "spatialchain/regions/region.h"
#include "spatialchain/regions/region_options.h"

namespace spatialchain {

// Holds per-thread scratch buffers reused every tick; one builder per caller thread (BuildAll
// parallelises internally when options().threads > 1).
class RegionBuilder {
 public:
  // Throws std::invalid_argument when !options.IsValid().
  explicit RegionBuilder(const RegionOptions& options);
  ~RegionBuilder();
  RegionBuilder(RegionBuilder&&) noexcept;
  RegionBuilder& operator=(RegionBuilder&&) noexcept;

  const RegionOptions& options() const { return options_; }

  // One link. Throws std::invalid_argument for an invalid seed.
  Region Build(const KdTreeCloud& cloud, const LinkSeed& seed);
  // All links of one tick; out->size() == seeds.size(). Bit-identical output (apart from
  // build_time_us) for the same input whatever options().threads. Invalid seeds throw before
  // any work is done.
  void BuildAll(const KdTreeCloud& cloud, const std::vector<LinkSeed>& seeds,
                std::vector<Region>* out);

 private:
  struct Workspace;
  RegionOptions options_;
  std::vector<std::unique_ptr<Workspace>> workspaces_;  // one per thread, reused every tick
};

// Convenience wrappers (allocate a builder per call).
Region BuildRegion(const KdTreeCloud& cloud, const LinkSeed& seed, const RegionOptions& options);
std::vector<Region> BuildRegions(const KdTreeCloud& cloud, const std::vector<LinkSeed>& seeds,
                                 const RegionOptions& options);

}  // namespace spatialchain
