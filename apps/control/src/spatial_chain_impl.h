// SpatialChainController's state (private to control/). Its member functions are defined by
// concept: spatial_chain_controller.cc (construction, the step, safety),
// spatial_chain_perception.cc (cloud memory, k-d tree), spatial_chain_guide.cc (carrot, local
// guides, stuck recovery, the task's costs), spatial_chain_links.cc (link regions and their
// collision constraints), spatial_chain_problem.cc (the problem kept across ticks).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/control/cloud_memory.h"
#include "spatialchain/control/local_guide.h"
#include "spatialchain/control/obstacle_tracker.h"
#include "spatialchain/control/spatial_chain_controller.h"
#include "spatialchain/control/stuck_monitor.h"
#include "spatialchain/control/tool_guide.h"
#include "spatialchain/formulation/spatial_chain.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/region_builder.h"
#include "spatialchain/sos/collision_constraint.h"
#include "warm_start_cache.h"

namespace spatialchain {

namespace internal {
// The rows of `models` (the collision constraints the controller made) as (first row, count)
// in the stacked order of ProblemData::constraints, into *out (its storage reused).
void CollisionRows(const StagewiseProblem& problem,
                   const std::vector<SpatialChainTask::KnotConstraint>& models,
                   std::vector<std::pair<int, int>>* out);
// The largest value of those rows.
double CollisionViolation(const std::vector<std::pair<int, int>>& rows, const ProblemData& data);
}  // namespace internal

struct SpatialChainController::Impl {
  const RobotModel& robot;
  ControllerSettings settings;
  PerceptionSettings perception;
  std::unique_ptr<Solver> solver;
  SolverOptions solver_options;
  RegionBuilder builder;
  CollisionConstraintOptions collision;
  std::vector<std::shared_ptr<const AlphaModel>> alpha_models;  // per body (null: no shape)
  // Per body: balls (body frame) whose hull holds its shapes, kept inside its region.
  std::vector<Eigen::Matrix3Xd> keep_points;
  std::vector<Eigen::VectorXd> keep_radii;
  ReferenceTracker tracker;
  Eigen::VectorXd posture;
  KdTreeCloud tree;
  // perception.memory: this tick's cloud with the points remembered from earlier ticks.
  CloudMemory memory;
  PointCloud remembered_cloud;
  std::vector<LinkSeed> seeds;
  std::vector<int> seed_body;
  std::vector<Region> regions;
  // Per seed: its link's collision constraint, kept across ticks and updated in place (issue
  // #16) with the planes of its region and its relaxation; a data for the standing check.
  struct LinkConstraint {
    std::shared_ptr<CollisionConstraint> model;
    std::unique_ptr<ConstraintData> data;
    Eigen::MatrixX3d A;  // the region's planes in the first `rows` rows (storage kept)
    Eigen::VectorXd b;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    int rows = 0;
    Eigen::Matrix3Xd points, local;  // LinkRegion's scratch: the keep balls' centres
    Eigen::VectorXd relaxation;      // model->nc() values
    bool relaxed = false;
  };
  std::vector<LinkConstraint> links;
  SpatialChainTask task;  // this tick's (kept for its storage and for SnapshotProblem)
  ChainConfiguration measured;
  internal::WarmStartCache warm;
  // The problem, updated in place while its structure stays (SpatialChainProblem), and its data
  // (the safety check evaluates it); has_problem: built for this tick.
  std::optional<SpatialChainProblem> chain;
  std::optional<ProblemData> data;
  bool has_problem = false;
  std::vector<std::pair<int, int>> collision_rows;  // of the problem: CollisionRows
  std::vector<char> active_rows;                    // RowActive per stacked row of the problem
  SolveResult result;                               // of the last solve (its storage reused)
  Eigen::VectorXd lo, hi, u, zero;                  // the safety check's scratch
  Eigen::VectorXd guess;
  LocalGuideWorkspace guide;
  ToolGuideWorkspace tool_guide;
  // The guide's memory of perceived obstacles (static scenes: what left the perception sphere
  // is still there): per floor cell at the guide resolution, the last time a point was seen at
  // base height (low) and at arm height (high). Without it the carrot oscillates at the edge of
  // perception. Regions and constraints never use it.
  struct SeenCell {
    double low = -1e300, high = -1e300;
  };
  std::unordered_map<std::int64_t, SeenCell> seen;
  PointCloud guide_cloud;
  ObstacleTracker obstacles;  // perception.track_obstacles
  // Stuck detection and recovery (settings.h): pockets the guide avoids (centre, time seen).
  StuckMonitor monitor;
  std::vector<std::pair<Eigen::Vector2d, double>> pockets;
  double recover_until = -1e300;
  Eigen::Vector2d backoff_target = Eigen::Vector2d::Zero();
  // The base carrot of the last tick that was not a back-off: where the base was heading. A
  // pocket lies that way, which after a guided detour is not the reference's direction.
  Eigen::Vector2d heading_carrot = Eigen::Vector2d::Zero();
  bool has_heading = false;
  bool last_moving = false;
  // The base shapes' box (base frame) and the arm bodies that keep clear of it (base_clearance.h).
  Eigen::AlignedBox3d base_box;
  std::vector<char> clear_of_base;
  double base_radius = 0.0;  // of the base shapes about the base axis, in the floor plane
  double base_top = 0.0;     // highest point of the base shapes above the floor
  // This tick's link poses.
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();

  Impl(const RobotModel& r, const ControllerSettings& c, const PerceptionSettings& p);

  // --- perception (spatial_chain_perception.cc)
  // This tick's cloud (with what perception.memory remembers) into the k-d tree; the tracked
  // obstacles updated first (perception.track_obstacles): the memory leaves out their points.
  void UpdatePerception(const Observation& obs);
  // Remembers this tick's cloud (perception.memory) and returns what the regions and the tool
  // guide use: Cloud(obs).
  const PointCloud& Perceive(const Observation& obs);
  const PointCloud& Cloud(const Observation& obs) const {
    return perception.memory > 0.0 ? remembered_cloud : obs.cloud;
  }
  bool OnMovingObstacle(const Eigen::Vector3d& p) const;

  // --- guidance and the task's costs (spatial_chain_guide.cc)
  static ToolGuideOptions MakeToolGuideOptions(const ControllerSettings& c);
  void AddPockets(double time, double res, double low, double high, int* count);
  void AddMovingObstacles(double res, double low_top, double high_top, int* count);
  void AddGuidePoint(const Eigen::Vector3d& p, int* count);
  void WatchProgress(const Observation& obs, const Eigen::Vector2d& point,
                     const Eigen::Vector2d& plain_carrot, ControlCommand* cmd);
  void GuideBase(const Observation& obs, Eigen::Vector2d* carrot, ControlCommand* cmd,
                 const Eigen::Vector2d& guide_goal);
  void GuideTool(const Observation& obs, Eigen::Isometry3d* pose, ControlCommand* cmd,
                 const Eigen::Vector3d& guide_goal);
  void EffortTask(const Observation& obs);
  void TrackCarrot(const Observation& obs, const Task& goal, ControlCommand* cmd);

  // --- link regions and collision constraints (spatial_chain_links.cc)
  // Per body its keep balls and alpha model, the base's box, radius and top, and clear_of_base.
  void PrepareBodies();
  void ChooseClearOfBase();
  bool BuildRegions(const ChainConfiguration& measured, ControlCommand* cmd);
  void LinkRegion(const Region& r, int body, LinkConstraint* out) const;
  void UpdateLinkConstraint(int body, int knot, LinkConstraint* link) const;
  bool AddCollisionConstraints(ControlCommand* cmd);
  void RelaxCrossedLinks(double recovery, ControlCommand* cmd);

  // --- the problem kept across ticks (spatial_chain_problem.cc)
  void BuildOrUpdateProblem();
  void ActiveRows();
  bool BuildProblem(ControlCommand* cmd, double recovery);

  // --- safety (spatial_chain_controller.cc)
  void ApplySafeCommand(const SolveResult& res, ControlCommand* cmd);
};

}  // namespace spatialchain
