<?xml version="1.0"?>
<!-- A robot description without a moving joint: a base and a tool, rigidly joined. -->
<robot name="stiff">
  <link name="base"/>
  <link name="tool"/>
  <joint name="base_to_tool" type="fixed">
    <parent link="base"/>
    <child link="tool"/>
    <origin xyz="0 0 0.5"/>
  </joint>
</robot>
