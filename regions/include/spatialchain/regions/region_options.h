// Options of the free-region builder.
#pragma once

#include <string>

#include <Eigen/Geometry>

namespace spatialchain {

enum class RegionMethod {
  // Liu et al. 2017 ellipsoid decomposition clipped by the local box: the largest planes.
  kEllipsoid,
  // The local box with each wall pushed in to the nearest points (ablation): a box in the
  // segment frame, never more than 6 planes.
  kBox,
};
const char* ToString(RegionMethod method);
// "ellipsoid" | "box"; throws std::invalid_argument listing the names otherwise.
RegionMethod ParseRegionMethod(const std::string& name);

// A link (LinkSeed keep balls) already closer to a cloud point than PlaneShift(): where its
// plane goes.
enum class BandPolicy {
  // The plane keeps PlaneShift() from the point and cuts the link; the caller must hold the
  // link where it is across it (the controller relaxes those rows to their present values).
  // The region keeps its full clearance, so the true surface between samples stays outside.
  kKeepShift,
  // The plane is held just outside the link (counted as clamped): the link stays inside, but
  // the region's clearance drops below the shift and the true surface between samples may
  // reach into it (session-2 behaviour, for ablations).
  kHoldAtLink,
};
const char* ToString(BandPolicy policy);
// "keep_shift" | "hold_at_link"; throws std::invalid_argument listing the names otherwise.
BandPolicy ParseBandPolicy(const std::string& name);

struct RegionOptions {
  RegionMethod method = RegionMethod::kEllipsoid;
  // Surface sampling resolution of the cloud (m). Every obstacle plane is shifted towards the
  // seed by resolution/√2 (+ margin) so that the true surfaces between the samples stay outside.
  // 0: the cloud points are the obstacles themselves (no shift beyond `margin`).
  double resolution = 0.05;
  double margin = 0.0;           // extra clearance (m) between the true surfaces and the region
  int max_planes = 500;          // obstacle half-spaces per region before giving up
  double seed_tolerance = 1e-6;  // a point this close to the seed (m) is "on the seed"
  BandPolicy band = BandPolicy::kKeepShift;  // links inside the shift band of a point
  // Optional global box (map bounds, floor, ceiling) clipping every region; the seed must be
  // inside it.
  bool use_bounds = false;
  Eigen::AlignedBox3d bounds;
  // Links built in parallel by BuildAll (std::thread; the result does not depend on it).
  int threads = 1;

  bool IsValid(std::string* why) const;
  // Distance every obstacle plane is moved towards the seed.
  double PlaneShift() const;
};

}  // namespace spatialchain
