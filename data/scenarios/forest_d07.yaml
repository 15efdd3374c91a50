# Paper Table I, density 0.7 cubes/m²: 20 × 10 × 3 m forest of floating 0.2 m cubes, start–goal
# pair 1 (the other pairs: spatialchain::ForestStartGoalPairs() with SetBaseStartGoal). The
# reference is the straight segment start → goal (unsafe on purpose). Each repetition runs with
# its own seed (--seed / seed override). Schema: README "Scenario files".
name: forest_d07
robot:
  urdf: robots/gen3_mobile.urdf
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
    joints: [0, 0, 0, 0, 0, 0]   # arm upright (the neutral posture)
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
