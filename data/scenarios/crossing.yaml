# Crossing (moving obstacles): the base drives 12 m along +x while people-sized boxes
# (0.45 × 0.45 × 1.6 m) cross its way from random sides at random speeds up to 0.4 m/s, timed
# to meet it, plus static floating cubes at arm height. `experiment --protocol crossing` runs
# it with k ∈ {3, 5} people. The controller knows only a bound on obstacle speed.
# Schema: README "Scenario files".
name: crossing
robot:
  urdf: robots/gen3_mobile.urdf
world:
  crossing: {people: 3, length: 12.0, max_speed: 0.4, cubes: 4, seed: 1}
task:
  kind: base_goal
  start:
    base: [0.0, 0.0, 0.0]
    joints: [0, 0, 0, 0, 0, 0]
  goal: [12.0, 0.0]
  goal_tolerance: 0.2
  lookahead: 0.6
  time_limit: 90.0
perception:
  track_obstacles: true     # velocities of moving obstacles from consecutive clouds (guide)
  radius: 3.0
  resolution: 0.05
  max_obstacle_speed: 0.4
controller:
  dt: 0.05
  backend: alddp
  base_clearance: 0.02       # arm links kept off the robot's own base (README)
simulation:
  seed: 1
