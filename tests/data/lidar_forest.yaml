# Smoke test of the ray sensors in the closed loop: forest_d07 (pair 1) seen by the default lidar
# (scanner on the base top, occlusion) with 1 cm range noise and 5 % dropout.
name: lidar_forest
robot:
  urdf: robots/gen3_mobile.urdf
world:
  forest: {density: 0.7, size: [20.0, 10.0], height: 3.0, cube: 0.2, z_range: [0.1, 2.9],
           mode: floating, keep_out: 1.0, seed: 1}
task:
  kind: base_goal
  start: {base: [0.5, 5.0, 0.0], joints: [0, 0, 0, 0, 0, 0]}
  goal: [19.5, 5.0]
  goal_tolerance: 0.2
  lookahead: 0.6
  time_limit: 120.0
perception:
  radius: 3.0
  resolution: 0.05
  sensor: {kind: lidar, range_noise: 0.01, dropout: 0.05}
controller: {dt: 0.05, backend: alddp, collision_form: vertices, region_margin: 0.02}
simulation: {substeps: 5, seed: 1}
