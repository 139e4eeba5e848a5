<?xml version="1.0"?>
<!--
  PR2 (Willow Garage), kinematic skeleton for itasc: the base is fixed (base_footprint is the
  root; a scene places it with SceneElement.location), the torso lift, both 7-DOF arms up to the
  gripper tool frames, and the head pan/tilt. Joint origins, axes and limits are the published
  pr2_description values; velocity limits of the arms carry pr2_description's scale of 0.6, and
  the right side uses reflect = -1 in the shoulder-pan and upper-arm-roll limits. Geometry and
  the grippers' fingers are left out: itasc's kinematics does not need them.

  Inertial data (for physics, e.g. itasc::MujocoDriver; kinematics ignores it): mass, centre of
  mass and inertia of every moving link are pr2_description's published values (the *_v0 xacros,
  whose head figures cite Willow Garage's 100505_link_data); the upper arm takes the right- or
  left-side values. pr2_description's 0.1 kg placeholder masses on the roll links are kept as
  published. Each gripper palm carries the palm plus its four finger links (fingers closed),
  lumped into one rigid body: 1.0136 kg, combined centre of mass and inertia by the parallel
  axis theorem. pr2_description's joint damping values (Gazebo tuning) are not carried over: a
  velocity-servoed joint's controller absorbs its drive's damping.

  Reach of the right arm (for placing objects in a scene), in base_footprint coordinates:
    r_shoulder_pan axis at  x = -0.05, y = -0.188, z from 0.790675 (torso down) to 1.120675 (up);
    r_shoulder_lift axis 0.1 m in front of it (along the pan-rotated x);
    r_gripper_tool_frame at most 0.4 + 0.321 + 0.18 = 0.901 m from the shoulder_lift axis,
    i.e. at most 0.951 m in front of base_footprint (x = 0.951 with the arm stretched forward).
  A drawer handle comfortably inside that reach, with room to pull it 0.45 m towards the robot,
  sits about 0.75-0.85 m in front of the robot at a height of 0.6-0.9 m (see robots/cupboard.urdf).
  The paper's drawer at (2.8, 0, 0.5) is out of reach of a fixed-base PR2.

  initial_configuration (read by itasc, ignored by other URDF tools): torso 0.2 m up, the right
  arm reaching forward with the elbow bent and the gripper horizontal, about 0.8 m in front of the
  robot at a height of 0.6 m, every joint well inside its limits; the left arm folded aside.
-->
<robot name="pr2">
  <initial_configuration>
    <position joint="torso_lift_joint" value="0.2"/>
    <position joint="r_shoulder_pan_joint" value="0.0"/>
    <position joint="r_shoulder_lift_joint" value="0.9"/>
    <position joint="r_upper_arm_roll_joint" value="0.0"/>
    <position joint="r_elbow_flex_joint" value="-0.7"/>
    <position joint="r_forearm_roll_joint" value="0.0"/>
    <position joint="r_wrist_flex_joint" value="-0.2"/>
    <position joint="r_wrist_roll_joint" value="0.0"/>
    <position joint="l_shoulder_pan_joint" value="1.2"/>
    <position joint="l_shoulder_lift_joint" value="1.0"/>
    <position joint="l_upper_arm_roll_joint" value="1.5"/>
    <position joint="l_elbow_flex_joint" value="-2.0"/>
    <position joint="l_forearm_roll_joint" value="0.0"/>
    <position joint="l_wrist_flex_joint" value="-1.2"/>
    <position joint="l_wrist_roll_joint" value="0.0"/>
    <position joint="head_pan_joint" value="0.0"/>
    <position joint="head_tilt_joint" value="0.5"/>
  </initial_configuration>
  <link name="base_footprint"/>
  <link name="base_link"/>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.051" rpy="0 0 0"/>
  </joint>
  <link name="torso_lift_link">
    <inertial>
      <origin xyz="-0.1 0 -0.0885" rpy="0 0 0"/>
      <mass value="36.248046"/>
      <inertia ixx="2.771653750257" ixy="0.004284522609" ixz="-0.160418504506" iyy="2.510019507959" iyz="0.029664468704" izz="0.526432355569"/>
    </inertial>
  </link>
  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="torso_lift_link"/>
    <origin xyz="-0.05 0 0.739675" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.33" effort="10000" velocity="0.013"/>
  </joint>
  <!-- right arm (reflect = -1) -->
  <link name="r_shoulder_pan_link">
    <inertial>
      <origin xyz="-0.001201 0.024513 -0.098231" rpy="0 0 0"/>
      <mass value="25.799322"/>
      <inertia ixx="0.866179142480" ixy="-0.06086507933" ixz="-0.12118061183" iyy="0.87421714893" iyz="-0.05886609911" izz="0.27353821674"/>
    </inertial>
  </link>
  <link name="r_shoulder_lift_link">
    <inertial>
      <origin xyz="0.02195 -0.02664 -0.03127" rpy="0 0 0"/>
      <mass value="2.74988"/>
      <inertia ixx="0.02105584615" ixy="0.00496704022" ixz="-0.00194808955" iyy="0.02127223737" iyz="0.00110425490" izz="0.01975753814"/>
    </inertial>
  </link>
  <link name="r_upper_arm_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="r_upper_arm_link">
    <inertial>
      <origin xyz="0.21398 -0.01621 -0.00020" rpy="0 0 0"/>
      <mass value="6.01769"/>
      <inertia ixx="0.01537748957" ixy="0.00375711247" ixz="-0.00070852914" iyy="0.07473670440" iyz="-0.00017936450" izz="0.07608763307"/>
    </inertial>
  </link>
  <link name="r_elbow_flex_link">
    <inertial>
      <origin xyz="0.01014 0.00032 -0.01211" rpy="0 0 0"/>
      <mass value="1.90327"/>
      <inertia ixx="0.00346541989" ixy="0.00004066825" ixz="0.00043171614" iyy="0.00441606455" iyz="-0.00003968914" izz="0.00359156824"/>
    </inertial>
  </link>
  <link name="r_forearm_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="r_forearm_link">
    <inertial>
      <origin xyz="0.18791 -0.00017 -0.00912" rpy="0 0 0"/>
      <mass value="2.57968"/>
      <inertia ixx="0.00364857222" ixy="0.00005215877" ixz="0.00071534842" iyy="0.01507736897" iyz="-0.00001310770" izz="0.01659310749"/>
    </inertial>
  </link>
  <link name="r_wrist_flex_link">
    <inertial>
      <origin xyz="-0.00157 0.0 -0.00075" rpy="0 0 0"/>
      <mass value="0.61402"/>
      <inertia ixx="0.00065165722" ixy="0.00000028864" ixz="0.00000303477" iyy="0.00019824443" iyz="-0.00000022645" izz="0.00064450498"/>
    </inertial>
  </link>
  <link name="r_wrist_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="r_gripper_palm_link">
    <inertial>
      <origin xyz="0.09135 0.00022 -0.00112" rpy="0 0 0"/>
      <mass value="1.0136"/>
      <inertia ixx="0.00080998" ixy="-0.00000796" ixz="-0.00002688" iyy="0.00219956" iyz="0.00000207" izz="0.00265117"/>
    </inertial>
  </link>
  <link name="r_gripper_tool_frame"/>
  <joint name="r_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="r_shoulder_pan_link"/>
    <origin xyz="0 -0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2853981633974483" upper="0.7146018366025517" effort="30" velocity="2.088"/>
  </joint>
  <joint name="r_shoulder_lift_joint" type="revolute">
    <parent link="r_shoulder_pan_link"/>
    <child link="r_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
  </joint>
  <joint name="r_upper_arm_roll_joint" type="revolute">
    <parent link="r_shoulder_lift_link"/>
    <child link="r_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.9" upper="0.8" effort="30" velocity="3.27"/>
  </joint>
  <joint name="r_upper_arm_joint" type="fixed">
    <parent link="r_upper_arm_roll_link"/>
    <child link="r_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="r_elbow_flex_joint" type="revolute">
    <parent link="r_upper_arm_link"/>
    <child link="r_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0" effort="30" velocity="3.3"/>
  </joint>
  <joint name="r_forearm_roll_joint" type="continuous">
    <parent link="r_elbow_flex_link"/>
    <child link="r_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <joint name="r_forearm_joint" type="fixed">
    <parent link="r_forearm_roll_link"/>
    <child link="r_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="r_wrist_flex_joint" type="revolute">
    <parent link="r_forearm_link"/>
    <child link="r_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.18" upper="0" effort="10" velocity="3.078"/>
  </joint>
  <joint name="r_wrist_roll_joint" type="continuous">
    <parent link="r_wrist_flex_link"/>
    <child link="r_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3.6"/>
  </joint>
  <joint name="r_gripper_palm_joint" type="fixed">
    <parent link="r_wrist_roll_link"/>
    <child link="r_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="r_gripper_tool_joint" type="fixed">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <!-- left arm (reflect = 1) -->
  <link name="l_shoulder_pan_link">
    <inertial>
      <origin xyz="-0.001201 0.024513 -0.098231" rpy="0 0 0"/>
      <mass value="25.799322"/>
      <inertia ixx="0.866179142480" ixy="-0.06086507933" ixz="-0.12118061183" iyy="0.87421714893" iyz="-0.05886609911" izz="0.27353821674"/>
    </inertial>
  </link>
  <link name="l_shoulder_lift_link">
    <inertial>
      <origin xyz="0.02195 -0.02664 -0.03127" rpy="0 0 0"/>
      <mass value="2.74988"/>
      <inertia ixx="0.02105584615" ixy="0.00496704022" ixz="-0.00194808955" iyy="0.02127223737" iyz="0.00110425490" izz="0.01975753814"/>
    </inertial>
  </link>
  <link name="l_upper_arm_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="l_upper_arm_link">
    <inertial>
      <origin xyz="0.21405 0.01658 -0.00057" rpy="0 0 0"/>
      <mass value="6.01769"/>
      <inertia ixx="0.01530603856" ixy="-0.00339324862" ixz="0.00060765455" iyy="0.07473694455" iyz="-0.00019953729" izz="0.07601594191"/>
    </inertial>
  </link>
  <link name="l_elbow_flex_link">
    <inertial>
      <origin xyz="0.01014 0.00032 -0.01211" rpy="0 0 0"/>
      <mass value="1.90327"/>
      <inertia ixx="0.00346541989" ixy="0.00004066825" ixz="0.00043171614" iyy="0.00441606455" iyz="-0.00003968914" izz="0.00359156824"/>
    </inertial>
  </link>
  <link name="l_forearm_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="l_forearm_link">
    <inertial>
      <origin xyz="0.18791 -0.00017 -0.00912" rpy="0 0 0"/>
      <mass value="2.57968"/>
      <inertia ixx="0.00364857222" ixy="0.00005215877" ixz="0.00071534842" iyy="0.01507736897" iyz="-0.00001310770" izz="0.01659310749"/>
    </inertial>
  </link>
  <link name="l_wrist_flex_link">
    <inertial>
      <origin xyz="-0.00157 0.0 -0.00075" rpy="0 0 0"/>
      <mass value="0.61402"/>
      <inertia ixx="0.00065165722" ixy="0.00000028864" ixz="0.00000303477" iyy="0.00019824443" iyz="-0.00000022645" izz="0.00064450498"/>
    </inertial>
  </link>
  <link name="l_wrist_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="l_gripper_palm_link">
    <inertial>
      <origin xyz="0.09135 0.00022 -0.00112" rpy="0 0 0"/>
      <mass value="1.0136"/>
      <inertia ixx="0.00080998" ixy="-0.00000796" ixz="-0.00002688" iyy="0.00219956" iyz="0.00000207" izz="0.00265117"/>
    </inertial>
  </link>
  <link name="l_gripper_tool_frame"/>
  <joint name="l_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="l_shoulder_pan_link"/>
    <origin xyz="0 0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7146018366025517" upper="2.2853981633974483" effort="30" velocity="2.088"/>
  </joint>
  <joint name="l_shoulder_lift_joint" type="revolute">
    <parent link="l_shoulder_pan_link"/>
    <child link="l_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
  </joint>
  <joint name="l_upper_arm_roll_joint" type="revolute">
    <parent link="l_shoulder_lift_link"/>
    <child link="l_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="3.9" effort="30" velocity="3.27"/>
  </joint>
  <joint name="l_upper_arm_joint" type="fixed">
    <parent link="l_upper_arm_roll_link"/>
    <child link="l_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="l_elbow_flex_joint" type="revolute">
    <parent link="l_upper_arm_link"/>
    <child link="l_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0" effort="30" velocity="3.3"/>
  </joint>
  <joint name="l_forearm_roll_joint" type="continuous">
    <parent link="l_elbow_flex_link"/>
    <child link="l_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <joint name="l_forearm_joint" type="fixed">
    <parent link="l_forearm_roll_link"/>
    <child link="l_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="l_wrist_flex_joint" type="revolute">
    <parent link="l_forearm_link"/>
    <child link="l_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.18" upper="0" effort="10" velocity="3.078"/>
  </joint>
  <joint name="l_wrist_roll_joint" type="continuous">
    <parent link="l_wrist_flex_link"/>
    <child link="l_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3.6"/>
  </joint>
  <joint name="l_gripper_palm_joint" type="fixed">
    <parent link="l_wrist_roll_link"/>
    <child link="l_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="l_gripper_tool_joint" type="fixed">
    <parent link="l_gripper_palm_link"/>
    <child link="l_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <!-- head -->
  <link name="head_pan_link">
    <inertial>
      <origin xyz="0.010907 0.031693 0.090507" rpy="0 0 0"/>
      <mass value="6.339"/>
      <inertia ixx="0.032497592" ixy="0.00063604088" ixz="0.0025851534" iyy="0.046545627" iyz="-0.0024534295" izz="0.057652724"/>
    </inertial>
  </link>
  <link name="head_tilt_link">
    <inertial>
      <origin xyz="0.001716 -0.019556 0.055002" rpy="0 0 0"/>
      <mass value="4.479"/>
      <inertia ixx="0.024223222" ixy="0.00062063507" ixz="-0.000096909696" iyy="0.054723086" iyz="0.00279702400" izz="0.067306377"/>
    </inertial>
  </link>
  <link name="head_plate_frame"/>
  <joint name="head_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="head_pan_link"/>
    <origin xyz="-0.01707 0 0.38145" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.007" upper="3.007" effort="2.645" velocity="6"/>
  </joint>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/>
    <child link="head_tilt_link"/>
    <origin xyz="0.068 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.471238" upper="1.39626" effort="18" velocity="5"/>
  </joint>
  <joint name="head_plate_frame_joint" type="fixed">
    <parent link="head_tilt_link"/>
    <child link="head_plate_frame"/>
    <origin xyz="0.0232 0 0.0645" rpy="0 0 0"/>
  </joint>
</robot>
