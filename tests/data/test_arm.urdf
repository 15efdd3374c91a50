<?xml version="1.0"?>
<!-- A second robot for the tests: a lift + 3-joint arm with non-z axes on a holonomic base. -->
<robot name="test_arm">
  <link name="chassis">
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0.2"/>
      <geometry><box size="0.6 0.4 0.3"/></geometry>
    </collision>
  </link>
  <joint name="lidar_mount" type="fixed">
    <parent link="chassis"/>
    <child link="lidar"/>
    <origin xyz="0.25 0 0.35" rpy="0 0 0"/>
  </joint>
  <link name="lidar">
    <collision><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="lift" type="prismatic">
    <parent link="chassis"/>
    <child link="carriage"/>
    <origin xyz="-0.1 0.05 0.3" rpy="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="100" velocity="0.2"/>
  </joint>
  <link name="carriage">
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="carriage"/>
    <child link="upper_arm"/>
    <origin xyz="0.05 0 0.1" rpy="0.1 -0.2 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="1.0"/>
  </joint>
  <link name="upper_arm">
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.3 0 0" rpy="0 0.5 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="1.5"/>
  </joint>
  <link name="forearm">
    <collision>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.05 0.05"/></geometry>
    </collision>
  </link>
  <joint name="wrist_roll" type="continuous">
    <parent link="forearm"/>
    <child link="hand"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="5" velocity="2.0"/>
  </joint>
  <link name="hand">
    <collision><origin xyz="0.03 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="hand"/>
    <child link="camera"/>
    <origin xyz="0 0.03 0.02" rpy="0 0 0"/>
  </joint>
  <link name="camera"/>
  <joint name="tcp_joint" type="fixed">
    <parent link="hand"/>
    <child link="tcp"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>
</robot>
