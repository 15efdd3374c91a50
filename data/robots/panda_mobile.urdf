<?xml version="1.0"?>
<!--
  Second robot of spatialchain: the omnidirectional base of gen3_mobile carrying a 7-DOF arm with
  the published Franka Emika Panda kinematics and a parallel gripper (3 base + 7 arm = 10 stages).
  Written for this project from the published modified-DH table (Craig convention, joint i:
  a_{i-1}, d_i, alpha_{i-1}):
     joint  a [m]     d [m]   alpha [rad]        limits [rad]           |qdot| [rad/s]
       1    0         0.333    0                 -2.8973 ..  2.8973     2.1750
       2    0         0       -pi/2              -1.7628 ..  1.7628     2.1750
       3    0         0.316    pi/2              -2.8973 ..  2.8973     2.1750
       4    0.0825    0        pi/2              -3.0718 .. -0.0698     2.1750
       5   -0.0825    0.384   -pi/2              -2.8973 ..  2.8973     2.6100
       6    0         0        pi/2              -0.0175 ..  3.7525     2.6100
       7    0.088     0        pi/2              -2.8973 ..  2.8973     2.6100
     flange 0         0.107    0
  Joint i's URDF origin is Rx(alpha) then Tx(a) then Tz(d): xyz = (a, -d sin alpha, d cos alpha),
  rpy = (alpha, 0, 0), axis z. The hand sits on the flange turned -pi/4 about z; its tool centre
  point is 0.1034 m beyond the flange. At q = 0 the flange is at (0.088, 0, 0.926) in link0.
  Collision primitives are simple cylinders, spheres and boxes sized to the Panda's links (radius
  0.06-0.065 m); panda_mobile.sidecar.yaml beside this file turns the cylinders into capsules and
  the hand into a rounded box, and gives a compact home posture.
-->
<robot name="panda_mobile">
  <!-- Mobile base of gen3_mobile: x ±0.381, y ±0.306, z 0 .. 0.26 m. Base frame on the floor. -->
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><box size="0.762 0.612 0.26"/></geometry>
    </collision>
  </link>

  <!-- The arm stands 0.05 m behind the base centre: folded at home it stays over the base. -->
  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="panda_link0"/>
    <origin xyz="-0.05 0 0.26" rpy="0 0 0"/>
  </joint>
  <!-- Arm foot, up to the bottom of link 1 (z 0.14). -->
  <link name="panda_link0">
    <collision>
      <origin xyz="-0.04 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.14"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <!-- Shoulder column below joint 2. -->
  <link name="panda_link1">
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <!-- Upper arm, lower half: from joint 2 along -y (towards joint 3). -->
  <link name="panda_link2">
    <collision>
      <origin xyz="0 -0.1 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <!-- Upper arm, upper half: below joint 3, up to the elbow. -->
  <link name="panda_link3">
    <collision>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <!-- Elbow knuckle around the joint 4 axis. -->
  <link name="panda_link4">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.13"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <!-- Forearm tube along the joint 5 axis, from the elbow to below the wrist. -->
  <link name="panda_link5">
    <collision>
      <origin xyz="0 0 -0.22" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.32"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <!-- Wrist: the joint 6 housing and the arm over to joint 7. -->
  <link name="panda_link6">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.044 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.088"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <!-- Joint 7 housing up to the flange (z 0.107). -->
  <link name="panda_link7">
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.14"/></geometry>
    </collision>
  </link>

  <joint name="panda_flange" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0.107" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <!-- Gripper: the hand body (0.205 m across the fingers' travel) and the closed fingers. -->
  <link name="panda_hand">
    <collision>
      <origin xyz="0 0 0.0375" rpy="0 0 0"/>
      <geometry><box size="0.065 0.205 0.075"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.025 0.08 0.05"/></geometry>
    </collision>
  </link>

  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>
  <link name="panda_hand_tcp"/>
</robot>
