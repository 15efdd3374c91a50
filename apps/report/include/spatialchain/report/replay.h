// The per-episode replay file (replay.json, README "File formats"): what the report page needs
// to redraw an episode in 3-D. Plain data in, one file out; the simulator fills ReplayData.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace spatialchain::report {

using Vec3 = std::array<double, 3>;

// A rigid transform: position and unit quaternion (x, y, z, w).
struct ReplayPose {
  Vec3 p = {0.0, 0.0, 0.0};
  std::array<double, 4> q = {0.0, 0.0, 0.0, 1.0};
};

// One shape of a link, in the link frame. kind: box (size = half extents), sphere (radius),
// cylinder and capsule (radius, length along shape z), ellipsoid (size = semi-axes),
// polytope (vertices; drawn as their convex hull), bounds (size = half extents of a box that
// contains a shape the page cannot draw exactly, e.g. a superellipsoid; drawn as wireframe).
struct ReplayShape {
  std::string kind = "box";
  Vec3 size = {0.0, 0.0, 0.0};
  double radius = 0.0;
  double length = 0.0;
  std::vector<Vec3> vertices;
  ReplayPose origin;  // link frame <- shape frame
};

struct ReplayLink {
  std::string name;
  std::vector<ReplayShape> shapes;
};

// A box of the true world at t = 0, moving with constant velocity.
struct ReplayObstacle {
  Vec3 center = {0.0, 0.0, 0.0};
  Vec3 half_extents = {0.1, 0.1, 0.1};
  double yaw = 0.0;
  Vec3 velocity = {0.0, 0.0, 0.0};
  std::string label;
};

// A link's free region as a convex polytope: vertices and facets (each facet a polygon of
// vertex indices, counter-clockwise seen from outside). No vertices: no region this tick.
struct ReplayPolytope {
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
};

struct ReplayFrame {
  double t = 0.0;
  std::vector<ReplayPose> link_poses;  // one per ReplayData::links, world <- link
  Vec3 carrot = {0.0, 0.0, 0.0};
  std::vector<Vec3> cloud;              // perceived points (the writer subsamples)
  std::vector<ReplayPolytope> regions;  // empty: not recorded this tick; else one per link
  double clearance = std::numeric_limits<double>::quiet_NaN();  // ground truth [m]
  bool contact = false;
  int closest_link = -1;      // index into links of the closest (or touching) pair, -1: none
  int closest_obstacle = -1;  // index into obstacles
};

struct ReplayData {
  std::string scenario, robot;
  double dt = 0.05;     // control period [s]
  double margin = 0.0;  // region margin [m] (the clearance plot's margin line)
  std::vector<ReplayLink> links;
  std::vector<ReplayObstacle> obstacles;
  std::vector<Vec3> reference;  // the reference path (polyline)
  std::vector<ReplayFrame> frames;
};

struct ReplayOptions {
  int max_cloud_points = 400;  // per tick, uniform subsample beyond
  int region_every = 1;        // store regions at most every k-th tick (at least)
  double quantum = 0.002;      // grid of cloud and region vertices [m] (int16 per coordinate)
  std::size_t max_bytes = 20u << 20;  // the file budget: strides grow, the cloud bound shrinks
  bool IsValid(std::string* why) const;
};

struct ReplayStats {
  std::size_t bytes = 0;
  int region_stride = 1;  // regions stored every this many ticks (or fewer, when unchanged)
  int cloud_bound = 0;    // points per tick actually kept at most
  int region_frames = 0;  // region sets stored
  double quantum = 0.0;   // grid actually used (coarser than asked for a huge scene)
};

// Encodes the replay (JSON with base64 typed-array streams). Throws std::invalid_argument on
// inconsistent data (a frame with the wrong number of poses, a face index out of range, ...)
// and std::runtime_error when even the coarsest setting exceeds options.max_bytes.
std::string EncodeReplay(const ReplayData& data, const ReplayOptions& options = {},
                         ReplayStats* stats = nullptr);
ReplayStats WriteReplay(const ReplayData& data, const std::string& path,
                        const ReplayOptions& options = {});

// Reads what EncodeReplay wrote: cloud and region vertices on the file's grid, region facets
// as triangles, regions only on the ticks that stored them (the others have none). Throws
// std::invalid_argument naming what is malformed.
ReplayData DecodeReplay(const std::string& text, ReplayStats* stats = nullptr);

}  // namespace spatialchain::report
