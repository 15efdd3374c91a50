#include <cmath>
#include <sstream>
#include <stdexcept>

#include "spatialchain/regions/obstacle_box.h"
#include "spatialchain/regions/region.h"
#include "spatialchain/regions/region_options.h"

namespace spatialchain {

const char* ToString(RegionMethod method) {
  switch (method) {
    case RegionMethod::kEllipsoid:
      return "ellipsoid";
    case RegionMethod::kBox:
      return "box";
  }
  return "?";
}

RegionMethod ParseRegionMethod(const std::string& name) {
  if (name == "ellipsoid") return RegionMethod::kEllipsoid;
  if (name == "box") return RegionMethod::kBox;
  throw std::invalid_argument("region method: expected one of ellipsoid, box, got '" + name + "'");
}

const char* ToString(BandPolicy policy) {
  switch (policy) {
    case BandPolicy::kKeepShift:
      return "keep_shift";
    case BandPolicy::kHoldAtLink:
      return "hold_at_link";
  }
  return "?";
}

BandPolicy ParseBandPolicy(const std::string& name) {
  if (name == "keep_shift") return BandPolicy::kKeepShift;
  if (name == "hold_at_link") return BandPolicy::kHoldAtLink;
  throw std::invalid_argument("band policy: expected one of keep_shift, hold_at_link, got '" +
                              name + "'");
}

bool RegionOptions::IsValid(std::string* why) const {
  std::ostringstream msg;
  if (!(resolution >= 0.0) || !std::isfinite(resolution)) {
    msg << "expected resolution >= 0, got " << resolution;
  } else if (!(margin >= 0.0) || !std::isfinite(margin)) {
    msg << "expected margin >= 0, got " << margin;
  } else if (max_planes < 1) {
    msg << "expected max_planes >= 1, got " << max_planes;
  } else if (!(seed_tolerance > 0.0) || !std::isfinite(seed_tolerance)) {
    msg << "expected seed_tolerance > 0, got " << seed_tolerance;
  } else if (use_bounds && (!bounds.min().allFinite() || !bounds.max().allFinite() ||
                            (bounds.min().array() >= bounds.max().array()).any())) {
    msg << "expected bounds with finite min < max, got min (" << bounds.min().transpose()
        << ") max (" << bounds.max().transpose() << ")";
  } else if (threads < 1) {
    msg << "expected threads >= 1, got " << threads;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

double RegionOptions::PlaneShift() const { return SurfaceCoveringRadius(resolution) + margin; }

const char* ToString(RegionStatus status) {
  switch (status) {
    case RegionStatus::kOk:
      return "ok";
    case RegionStatus::kClearanceClamped:
      return "clearance_clamped";
    case RegionStatus::kObstacleOnSeed:
      return "obstacle_on_seed";
    case RegionStatus::kSeedOutOfBounds:
      return "seed_out_of_bounds";
    case RegionStatus::kPlaneLimit:
      return "plane_limit";
    case RegionStatus::kDegenerate:
      return "degenerate";
  }
  return "?";
}

bool Region::Contains(const Eigen::Vector3d& x, double tolerance) const {
  if (!usable()) return false;
  return ((A * x - b).array() <= tolerance).all();
}

Eigen::VectorXd Region::CenteredOffsets() const { return b - A * center; }

}  // namespace spatialchain
