# The forest of forest_d07.yaml (paper Table I, 0.7 cubes/m², pair 1) with the second robot,
# data/robots/panda_mobile.urdf: the arm starts in its home posture (the sidecar's `home`,
# folded over the base). The forest protocol runs this robot with
# `spatialchain experiment --protocol forest --robot data/robots/panda_mobile.urdf`.
# Schema: README "Scenario files".
name: forest_panda
robot:
  urdf: robots/panda_mobile.urdf   # 7-DOF Panda kinematics on the same base: 10 stages
world:
  forest:
    density: 0.7
    size: [20.0, 10.0]
    height: 3.0
    cube: 0.2
    z_range: [0.1, 2.9]
    mode: floating
    keep_out: 1.0
    seed: 1
task:
  kind: base_goal
  start:
    base: [0.5, 5.0, 0.0]
  goal: [19.5, 5.0]
  goal_tolerance: 0.2
  lookahead: 0.6
  time_limit: 120.0
perception:
  radius: 3.0
  resolution: 0.05
controller:
  dt: 0.05
  backend: alddp
  base_clearance: 0.02       # arm links kept off the robot's own base (README)
  collision_form: vertices   # exact smooth split of the paper's alpha constraint (README)
  alpha_method: closed
  region_method: ellipsoid
  region_margin: 0.02
simulation:
  substeps: 5
  seed: 1
