// Typed settings of the controllers (parsed from scenario text once, when the file is loaded:
// nothing in a control step parses a string).
#pragma once

#include <string>

#include "spatialchain/regions/region_options.h"
#include "spatialchain/sos/alpha.h"
#include "spatialchain/sos/collision_constraint.h"

namespace spatialchain {

// What a controller assumes of its perception: the radius it sees to and the resolution its
// cloud samples surfaces at (the region planes are shifted by resolution/√2 + margin).
struct PerceptionSettings {
  double radius = 3.0;
  double resolution = 0.05;
  // Bound on the speed of any obstacle [m/s] (0: a static world). Every region plane is
  // shifted by the distance an obstacle can cover until the next command has taken effect,
  // max_obstacle_speed · dt · (1 + command_delay_steps).
  double max_obstacle_speed = 0.0;
  // Moving obstacles tracked from consecutive clouds (obstacle_tracker.h): the local guide
  // sees each moving one where it is and where it will be over the next track_horizon [s]
  // (its footprint swept along its estimated velocity), and does not remember its trail.
  bool track_obstacles = false;
  double track_horizon = 1.5;
  // The regions (and the tool guide) also use the points seen within the last `memory` seconds
  // (cloud_memory.h: one per voxel of `resolution`, within `radius`) — for a sensor that does
  // not see everything around the robot every tick (a lidar's blind cone, occlusion). 0: this
  // tick's cloud only (the paper's ideal sensor needs none). Static worlds: a moved obstacle's
  // points stay remembered until they age out (tracked moving obstacles are never remembered).
  double memory = 0.0;
  bool IsValid(std::string* why) const;
};

struct ControllerSettings {
  std::string id = "spatial-chain";  // controller registry id (controller.h)
  double dt = 0.05;
  std::string backend = "alddp";     // solver registry id
  CollisionForm collision_form = CollisionForm::kVertices;
  AlphaOptions alpha;  // closed form or SOS (ParseAlphaMethod: closed | sos-csdp | sos-dsdp)
  double alpha_margin = 0.0;
  // Faces form: smooth over-estimate of the link shapes' support functions [m] (removes the
  // kinks of boxes, capsules and cylinders that stall smooth solvers; see sos/support.h).
  double collision_smoothing = 0.0;
  RegionMethod region_method = RegionMethod::kEllipsoid;
  double region_margin = 0.02;  // m between true surfaces and regions
  // Arm links keep this far above the floor z = 0 (a plane added to their regions) [m];
  // negative: no floor plane (the session-3 behaviour, for ablations).
  double floor_margin = 0.02;
  // Arm links clear of the base at home keep this from the base's box (base_clearance.h: one
  // face plane per link and tick, grown by what the base moves in a command); negative: none.
  // Off by default: one face plane is too tight for an arm working beside its base (the Panda
  // never reaches the multifaceted under-bar stage with it); the base-goal scenarios set 0.02.
  double base_clearance = -1.0;
  // Regions keep the link's whole present shape inside (LinkSeed keep balls), not only its
  // skeleton segment: standing still then stays feasible whenever the link clears the cloud.
  bool keep_link_inside = true;
  // A link already across its new region (an obstacle moved into it) must win back this
  // share of the lost clearance per tick (0: it is only held where it is; 1: at once).
  double recovery_fraction = 0.5;
  // A link already within the planes' shift of a cloud point (regions/region_options.h).
  BandPolicy region_band_policy = BandPolicy::kKeepShift;
  // Local guide of the base carrot (local_guide.h): grid path through the perceived cloud to
  // the reference point this far ahead [m] (0: off, the plain carrot on the reference).
  double guide_distance = 2.5;
  double guide_resolution = 0.1;      // grid cell [m]
  double guide_margin = 0.1;          // added to the base radius and the heights [m]
  double guide_arm_half_width = 0.2;  // inflation of points above the base [m]
  double guide_memory = 30.0;         // the guide remembers perceived obstacles this long [s]
  // Local guide of the tool carrot (tool_guide.h, tool tasks).
  bool tool_guide = true;
  double tool_guide_resolution = 0.05;  // grid cell [m]
  double tool_guide_inflation = 0.1;    // clearance the plan keeps from perceived points [m]
  double tool_guide_margin = 0.5;       // grid box beyond tool and goal [m]
  int max_iterations = 100;
  // A solve cut short by its iteration or time limit: the next tick warm starts from where it
  // stopped (true), or starts over as after a failure (false: the ablation of README
  // "Cut-short solves"; alddp still answers with its best feasible iterate).
  bool cut_short_resume = true;
  // Stuck detection (every task): progress along the reference below stuck_progress [m] for
  // stuck_time [s] while commands are not stops. Recovery (base tasks): the pocket ahead of
  // the base becomes an obstacle of the guide (radius pocket_radius [m], for guide_memory),
  // and the base backs off backoff_distance [m] along its own path for recovery_time [s].
  double stuck_time = 4.0;
  double stuck_progress = 0.1;
  double recovery_time = 3.0;
  double backoff_distance = 1.0;
  double pocket_radius = 0.4;
  // Periods between computing a command and its taking effect (the robot's known actuation
  // latency; the scenario sets it from simulation.delay_steps).
  int command_delay_steps = 0;
  // Real time: every solve gets what is left of the period minus this reserve [s] as its time
  // limit (0 reserve: the whole rest of the period); enforce_period false leaves solves unlimited.
  bool enforce_period = true;
  double period_reserve = 0.005;
  // Weights: carrot tracking of the base (xy) or of the tool (pose), control effort.
  double base_weight = 50.0;
  double tool_position_weight = 200.0;
  double tool_orientation_weight = 10.0;
  double control_weight = 1e-3;
  double posture_weight = 0.0;  // pull of the joints towards the start posture

  bool IsValid(std::string* why) const;
};

}  // namespace spatialchain
