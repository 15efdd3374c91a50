<?xml version="1.0"?>
<robot name="planar">
  <link name="base"/>
  <joint name="slide_plane" type="planar">
    <parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
  </joint>
  <link name="a"/>
</robot>
