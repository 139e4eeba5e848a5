<?xml version="1.0"?>
<!--
  KUKA youBot, kinematic skeleton for itasc: the omnidirectional base as three joints (x, y along
  the odometry frame, then yaw), the base plate and the 5-DOF arm up to arm_link_5 and the `pen`
  frame at its flange. Joint origins, axes and limits are those of the published youbot_description;
  geometry and inertia are left out.
-->
<robot name="youbot">
  <initial_configuration>
    <!-- the candle pose: the arm stretched straight up (each joint cancels its origin rotation) -->
    <position joint="arm_joint_1" value="2.96705722222"/>
    <position joint="arm_joint_2" value="1.13446305556"/>
    <position joint="arm_joint_3" value="-2.54817855556"/>
    <position joint="arm_joint_4" value="1.78896097222"/>
    <position joint="arm_joint_5" value="2.92342402778"/>
  </initial_configuration>
  <link name="odom"/>
  <link name="base_x_link"/>
  <link name="base_y_link"/>
  <link name="base_footprint"/>
  <link name="base_link"/>
  <link name="plate_link"/>
  <link name="arm_link_0"/>
  <link name="arm_link_1"/>
  <link name="arm_link_2"/>
  <link name="arm_link_3"/>
  <link name="arm_link_4"/>
  <link name="arm_link_5"/>
  <link name="pen"/>
  <joint name="base_x_joint" type="prismatic">
    <parent link="odom"/>
    <child link="base_x_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/>
  </joint>
  <joint name="base_y_joint" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_y_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/>
  </joint>
  <joint name="base_yaw_joint" type="continuous">
    <parent link="base_y_link"/>
    <child link="base_footprint"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
  </joint>
  <joint name="plate_join&" type="fixed">
    <parent link="base_link"/>
    <child link="plate_link"/>
    <origin xyz="-0.159 0 0.055" rpy="0 0 0"/>
  </joint>
  <joint name="armOjoint_0" type="fixed">
    <parent link="base_link"/>
    <child link="arm_link_0"/>
    <origin xyz="0.143 0 0.046" rpy="0 0 0"/>
  </joint>
  <joint name="arm_joint_1" type="revolute">
    <parent link="arm_link_0"/>
    <child link="arm_link_1"/>
    <origin xyz="0.024 0 0.095" rpy="0 0 2.96705722222"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="5.89920788889" effort="10000" velocity="1.570795"/>
  </joint>
  <joint name="arm_joint_2" type="revolute">
    <parent link="arm_link_1"/>
    <child link="arm_link_2"/>
    <origin xyz="0.033 0 0.02" rpy="0 -1.13446305556 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.70525805556" effort="10000" velocity="1.570795"/>
  </joint>
  <joint name="arm_joint_3" type="revolute">
    <parent link="arm_link_2"/>
    <child link="arm_link_3"/>
    <origin xyz="0 0 0.155" rpy="0 2.54817855556 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-5.1836235" upper="0" effort="10000" velocity="1.570795"/>
  </joint>
  <joint name="arm_joint_4" type="revolute">
    <parent link="arm_link_3"/>
    <child link="arm_link_4"/>
    <origin xyz="0 0 0.135" rpy="0 -1.78896097222 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.57792194444" effort="10000" velocity="1.570795"/>
  </joint>
  <joint name="arm_joint_5" type="revolute">
    <parent link="arm_link_4"/>
    <child link="arm_link_5"/>
    <origin xyz="0 0 0.114" rpy="0 0 2.92342402778"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="5.84684805556" effort="10000" velocity="1.570795"/>
  </joint>
  <joint name="pen_joint" type="fixed">
    <parent link="arm_link_5"/>
    <child link="pen"/>
  </joint>
</robot>
