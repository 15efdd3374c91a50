# Quick demo (README): a 6 × 4 m strip with a handful of 0.2 m cubes around the straight
# reference (0.5, 2) → (5.5, 2): one on the floor in the way of the base, others at base, arm
# and gripper height. A 20 s time limit keeps the episode short. Schema: README "Scenario files".
name: demo_forest
robot:
  urdf: robots/gen3_mobile.urdf
world:
  obstacles:
    - {center: [2.0, 2.05, 0.1], size: [0.2, 0.2, 0.2], label: cube}
    - {center: [2.3, 1.3, 0.5], size: [0.2, 0.2, 0.2], label: cube}
    - {center: [3.2, 2.25, 1.0], size: [0.2, 0.2, 0.2], label: cube}
    - {center: [3.6, 2.9, 0.3], size: [0.2, 0.2, 0.2], label: cube}
    - {center: [4.2, 1.6, 1.4], size: [0.2, 0.2, 0.2], label: cube}
    - {center: [4.4, 2.6, 0.7], size: [0.2, 0.2, 0.2], label: cube}
task:
  kind: base_goal
  start:
    base: [0.5, 2.0, 0.0]
    joints: [0, 0, 0, 0, 0, 0]
  goal: [5.5, 2.0]
  goal_tolerance: 0.2
  lookahead: 0.6
  time_limit: 20.0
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
