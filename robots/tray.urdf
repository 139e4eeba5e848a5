<?xml version="1.0"?>
<!--
  A tray carried by two hands (itasc::Tray, the comanipulation example): 0.30 m deep (x), 0.50 m
  wide (y). Its frames: `tray` at the centre of its top face (z up, x away from whoever holds the
  handles), and two handles on the near edge, 0.20 m left and right of the centre, sticking out
  towards the robot: a gripper grasps one head-on with its tool frame on the handle's frame (x
  along the handle into the tray, z up). No joints: it moves as the grippers carry it (the
  `carried` property).
-->
<robot name="tray">
  <link name="tray">
    <visual>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><box size="0.30 0.50 0.02"/></geometry>
    </visual>
  </link>
  <link name="left_handle"/>
  <link name="right_handle"/>
  <joint name="left_handle_mount" type="fixed">
    <parent link="tray"/>
    <child link="left_handle"/>
    <origin xyz="-0.17 0.188 0" rpy="0 -0.3 0"/>
  </joint>
  <joint name="right_handle_mount" type="fixed">
    <parent link="tray"/>
    <child link="right_handle"/>
    <origin xyz="-0.17 -0.188 0" rpy="0 -0.3 0"/>
  </joint>
</robot>
