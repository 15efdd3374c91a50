# spatialchain sidecar for gen3_mobile.urdf: what URDF cannot express.
# Schema (all keys optional; unknown keys are errors):
#   base: {velocity_limits: [vx, vy, wz], height: z}
#   tip: LINK
#   home: [q1, ..., qn]                      # start posture (default: 0 / middle of limits)
#   postures: {NAME: [q1, ..., qn], ...}      # named postures (scenario task.start.posture)
#   allowed_collisions: [[LINK, LINK], ...]   # never reported as self-collision (ground truth)
#   links:
#     LINK:
#       replace_urdf_shapes: bool     # drop the URDF <collision> shapes of this link
#       shapes: [{type: ..., <parameters>, origin: {xyz: [...], rpy: [...]}}]
#       segment: [[x, y, z], [x, y, z]]   # skeleton segment in the link frame (region seed)
#       region_box: [a, b, c]             # local region bounding box (SPEC §4)
base:
  velocity_limits: [0.5, 0.5, 1.0]
  height: 0.0
tip: tool_frame
postures:
  # Bicep horizontal forward, forearm down, gripper horizontal pointing +x at z ≈ 0.26 m; every
  # link below 0.61 m: passes under the multifaceted bar (underside 0.75 m).
  folded: [0.0, 1.5707963267948966, -1.9, 0.0, 1.9, 0.0]
links:
  base_link:
    region_box: [0.8, 0.8, 0.8]
  shoulder_link:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.05, length: 0.078, origin: {xyz: [0, 0, -0.064]}}
  bicep_link:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.045, length: 0.32, origin: {xyz: [0, -0.205, 0], rpy: [1.5707963267948966, 0, 0]}}
  forearm_link:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.045, length: 0.118, origin: {xyz: [0, 0.104, -0.003], rpy: [-1.5707963267948966, 0, 0]}}
  spherical_wrist_1_link:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.04, length: 0.026, origin: {xyz: [0, 0, -0.053]}}
  spherical_wrist_2_link:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.04, length: 0.026, origin: {xyz: [0, 0.053, 0], rpy: [-1.5707963267948966, 0, 0]}}
  end_effector_link:
    replace_urdf_shapes: true
    shapes:
      # Rounded box Σ|x_i/a_i|^4 ≤ 1 around the gripper fingers.
      - {type: superellipsoid, semi_axes: [0.045, 0.05, 0.065], exponent: 4, origin: {xyz: [0, 0, 0.06]}}
