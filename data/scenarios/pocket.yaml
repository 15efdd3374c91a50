# A staged pocket (issue 11, "stuck and recovery"): a U of 1.6 m walls, 2.2 m wide inside, 2 m
# deep, open towards the robot, across the straight way to the goal. Without stuck detection the
# local guide alternates between "into the U" and "back around it" and the base oscillates at
# its mouth until the time limit; with it (the default: no progress for controller.stuck_time)
# the stuck event marks the pocket for the guide and the base backs off, then drives around the
# U to the goal. Known limit: for a U 3 m wide or more inside, the base keeps getting stuck at
# the outer corner of a side wall (several stuck events, time limit). Schema: README
# "Scenario files".
name: pocket
robot:
  urdf: robots/gen3_mobile.urdf
world:
  obstacles:
    - {center: [4.0, 0.0, 0.8], size: [0.2, 2.6, 1.6], label: back}
    - {center: [3.0, 1.2, 0.8], size: [2.0, 0.2, 1.6], label: left}
    - {center: [3.0, -1.2, 0.8], size: [2.0, 0.2, 1.6], label: right}
task:
  kind: base_goal
  start:
    base: [0.0, 0.0, 0.0]
    joints: [0, 0, 0, 0, 0, 0]
  goal: [8.0, 0.0]
  goal_tolerance: 0.2
  lookahead: 0.6
  time_limit: 60.0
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
