<?xml version="1.0"?>
<!--
  Default robot of spatialchain: an omnidirectional base carrying a 6-DOF Kinova Gen3 with a
  0.12 m gripper. Written for this project from the published Gen3 6-DOF joint origins (SPEC §2).
  Collision primitives here are what plain URDF can express; precise shapes (capsules, rounded
  boxes) come from gen3_mobile.sidecar.yaml beside this file.
-->
<robot name="gen3_mobile">
  <!-- Mobile base: x ±0.381, y ±0.306, z 0 .. 0.26 m. The base frame sits on the floor. -->
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><box size="0.762 0.612 0.26"/></geometry>
    </collision>
  </link>

  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="arm_base_link"/>
    <origin xyz="0.2625 0 0.2745" rpy="0 0 0"/>
  </joint>
  <link name="arm_base_link">
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.15"/></geometry>
    </collision>
  </link>

  <joint name="joint_1" type="continuous">
    <parent link="arm_base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.15643" rpy="-3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="39" velocity="1.3963"/>
  </joint>
  <link name="shoulder_link">
    <collision>
      <origin xyz="0 0 -0.064" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.128"/></geometry>
    </collision>
  </link>

  <joint name="joint_2" type="revolute">
    <parent link="shoulder_link"/>
    <child link="bicep_link"/>
    <origin xyz="0 0.005375 -0.12838" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.24" upper="2.24" effort="39" velocity="1.3963"/>
  </joint>
  <link name="bicep_link">
    <collision>
      <origin xyz="0 -0.205 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.41"/></geometry>
    </collision>
  </link>

  <joint name="joint_3" type="revolute">
    <parent link="bicep_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 -0.41 0" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.57" upper="2.57" effort="39" velocity="1.3963"/>
  </joint>
  <link name="forearm_link">
    <collision>
      <origin xyz="0 0.104 -0.003" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.208"/></geometry>
    </collision>
  </link>

  <joint name="joint_4" type="continuous">
    <parent link="forearm_link"/>
    <child link="spherical_wrist_1_link"/>
    <origin xyz="0 0.20843 -0.006375" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="9" velocity="1.2218"/>
  </joint>
  <link name="spherical_wrist_1_link">
    <collision>
      <origin xyz="0 0 -0.053" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.106"/></geometry>
    </collision>
  </link>

  <joint name="joint_5" type="revolute">
    <parent link="spherical_wrist_1_link"/>
    <child link="spherical_wrist_2_link"/>
    <origin xyz="0 -0.000175 -0.10593" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09" upper="2.09" effort="9" velocity="1.2218"/>
  </joint>
  <link name="spherical_wrist_2_link">
    <collision>
      <origin xyz="0 0.053 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.106"/></geometry>
    </collision>
  </link>

  <joint name="joint_6" type="continuous">
    <parent link="spherical_wrist_2_link"/>
    <child link="bracelet_link"/>
    <origin xyz="0 0.10593 -0.000175" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="9" velocity="1.2218"/>
  </joint>
  <link name="bracelet_link">
    <collision>
      <origin xyz="0 0 -0.031" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.062"/></geometry>
    </collision>
  </link>

  <joint name="end_effector" type="fixed">
    <parent link="bracelet_link"/>
    <child link="end_effector_link"/>
    <origin xyz="0 0 -0.061525" rpy="3.141592653589793 0 3.141592653589793"/>
  </joint>
  <!-- Gripper of 0.12 m along the tool z axis. -->
  <link name="end_effector_link">
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.08 0.09 0.12"/></geometry>
    </collision>
  </link>

  <joint name="tool_center_point" type="fixed">
    <parent link="end_effector_link"/>
    <child link="tool_frame"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
  <link name="tool_frame"/>
</robot>
