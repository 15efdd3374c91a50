<?xml version="1.0"?>
<robot name="two_arms">
  <link name="base"/>
  <joint name="left_1" type="revolute">
    <parent link="base"/><child link="left_a"/>
    <origin xyz="0 0.2 0.3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="left_a"/>
  <joint name="left_2" type="revolute">
    <parent link="left_a"/><child link="left_b"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="left_b"/>
  <joint name="right_1" type="revolute">
    <parent link="base"/><child link="right_a"/>
    <origin xyz="0 -0.2 0.3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="right_a"/>
  <joint name="right_2" type="revolute">
    <parent link="right_a"/><child link="right_b"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="right_b"/>
</robot>
