# Forest variant with columns: 0.2 m cubes stacked from the floor to 3 m (15 per column) at
# uniform floor positions, 0.3 columns/m² (60 columns) — walls for base and arm alike. Start–goal
# pair 1 of the forest protocol. Schema: README "Scenario files".
name: forest_columns
robot:
  urdf: robots/gen3_mobile.urdf
world:
  forest:
    density: 0.3          # columns per m² in columns mode
    size: [20.0, 10.0]
    height: 3.0
    cube: 0.2
    mode: columns
    keep_out: 1.0
    seed: 1
task:
  kind: base_goal
  start:
    base: [0.5, 5.0, 0.0]
    joints: [0, 0, 0, 0, 0, 0]
  goal: [19.5, 5.0]
  goal_tolerance: 0.2
  lookahead: 0.6
  time_limit: 150.0
perception:
  radius: 3.0
  resolution: 0.05
controller:
  dt: 0.05
  backend: alddp
  base_clearance: 0.02       # arm links kept off the robot's own base (README)
simulation:
  substeps: 5
  seed: 1
