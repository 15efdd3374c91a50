# Dynamic obstacles (the paper's real-world test, SPEC §5): the base drives 10 m along y = 0
# while three 0.4 × 0.4 × 1.2 m boxes cross its path sideways at 0.2–0.4 m/s, timed to meet
# the robot, plus one static floating cube. Velocities are constant (WorldBox::CenterAt).
# Schema: README "Scenario files".
name: dynamic
robot:
  urdf: robots/gen3_mobile.urdf
world:
  obstacles:
    - {center: [3.0, -2.2, 0.6], size: [0.4, 0.4, 1.2], velocity: [0.0, 0.3, 0.0], label: walker_1}
    - {center: [5.5, 3.4, 0.6], size: [0.4, 0.4, 1.2], velocity: [0.0, -0.25, 0.0], label: walker_2}
    - {center: [7.5, -5.0, 0.6], size: [0.4, 0.4, 1.2], velocity: [0.0, 0.4, 0.0], label: walker_3}
    - {center: [6.5, 0.3, 1.1], size: [0.2, 0.2, 0.2], label: cube}
task:
  kind: base_goal
  start:
    base: [0.0, 0.0, 0.0]
    joints: [0, 0, 0, 0, 0, 0]
  goal: [10.0, 0.0]
  goal_tolerance: 0.2
  lookahead: 0.6
  time_limit: 60.0
perception:
  track_obstacles: true     # velocities of moving obstacles from consecutive clouds (guide)
  radius: 3.0
  resolution: 0.05
  max_obstacle_speed: 0.4   # bound on the walkers' speed: regions keep what they can cover
controller:
  dt: 0.05
  backend: alddp
  base_clearance: 0.02       # arm links kept off the robot's own base (README)
simulation:
  substeps: 5
  seed: 1
