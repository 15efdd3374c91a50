# spatialchain sidecar for panda_mobile.urdf: what URDF cannot express (schema: the comment at
# the top of gen3_mobile.sidecar.yaml; README "Robot files").
# The controller's shapes: capsules whose segment is the URDF cylinder's axis, so that each
# covers its cylinder (the URDF primitives stay the ground truth's shapes); the hand keeps its
# two URDF boxes.
base:
  velocity_limits: [0.5, 0.5, 1.0]
  height: 0.0
tip: panda_hand_tcp
# Folded like the Panda's "ready" pose: the hand hangs 0.75 m above the floor over the base,
# the whole arm inside the base's footprint (x -0.28 .. 0.26 m).
home: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
postures:
  # Upper arm and forearm horizontal forward at the shoulder's height (0.59 m), gripper
  # horizontal pointing +x (TCP (0.866, 0, 0.544) m in the base frame); the highest point is the
  # shoulder capsule's top at 0.658 m, 0.09 m under the multifaceted bar (underside 0.75 m).
  # Found by a search over the planar postures (q1 = q3 = q5 = 0) for the gripper-forward
  # orientation with every link below 0.665 m and every joint ≥ 0.15 rad inside its limits.
  folded: [0.0, 1.5707963267948966, 0.0, -0.35, 0.0, 3.49, 0.7853981633974483]
links:
  base_link:
    region_box: [0.8, 0.8, 0.8]
  panda_link0:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.08, length: 0.14, origin: {xyz: [-0.04, 0, 0.07]}}
  panda_link1:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.065, length: 0.2, origin: {xyz: [0, 0, -0.1]}}
  panda_link2:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.065, length: 0.2, origin: {xyz: [0, -0.1, 0], rpy: [1.5707963267948966, 0, 0]}}
  panda_link3:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.06, length: 0.14, origin: {xyz: [0, 0, -0.07]}}
  panda_link4:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.065, length: 0.13}
  panda_link5:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.06, length: 0.32, origin: {xyz: [0, 0, -0.22]}}
  panda_link6:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.06, length: 0.12}
      - {type: capsule, radius: 0.05, length: 0.088, origin: {xyz: [0.044, 0, 0], rpy: [0, 1.5707963267948966, 0]}}
  panda_link7:
    replace_urdf_shapes: true
    shapes:
      - {type: capsule, radius: 0.055, length: 0.14, origin: {xyz: [0, 0, 0.04]}}
