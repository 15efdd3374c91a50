# Paper Table II, the multifaceted task: a floating bar (0.1 × 3.0 × 0.1 m, underside 0.75 m)
# across the way at x ≈ 2.5 that the robot passes under only with the arm lowered, then a
# three-layer bookcase (0.9 W × 0.4 D × 1.2 H, open face at x ≈ 5.2 facing the robot, boards at
# z = 0.03, 0.43, 0.80, 1.19). Bar and bookcase move by up to ±jitter in x and y per seed.
# Stages (generated): under_bar (folded posture with the base 0.8 m past the bar), top_layer
# and middle_layer (tool tip 0.15 m inside, mid-height of the layer, gripper pointing +x), each
# 0.05 m / 0.1 rad. Reference: straight tool segments start → stages (unsafe on purpose).
# Schema: README "Scenario files".
name: multifaceted
robot:
  urdf: robots/gen3_mobile.urdf
world:
  multifaceted:
    jitter: 0.05
    seed: 1
    bar_x: 2.5
    bar_bottom: 0.75
    bookcase_x: 5.2
task:
  kind: tool_targets
  start:
    base: [0.0, 0.0, 0.0]
    # The robot's sidecar posture `folded` (gen3_mobile: bicep horizontal forward, forearm
    # down, gripper horizontal pointing +x at z ≈ 0.26 m, every link below 0.61 m; tool at
    # (0.858, 0.001, 0.262) in the base frame). Another robot (experiment --robot) starts in its
    # own `folded`, and the under_bar target follows its tool.
    posture: folded
  lookahead: 0.4
  time_limit: 90.0
perception:
  radius: 3.0
  resolution: 0.05
controller:
  dt: 0.05
  backend: alddp
  tool_position_weight: 200.0
  tool_orientation_weight: 10.0
simulation:
  substeps: 5
  seed: 1
