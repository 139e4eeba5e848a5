<?xml version="1.0"?>
<!--
  A cupboard (an itasc Object: its joint is not controlled, it moves only when something pulls it).
  Root frame `cupboard`: on the floor, at the middle of the front face; x points into the cupboard
  (away from whoever stands in front of it), z up. Placed in a scene with identity rotation at
  (d, 0, 0), its front faces a robot standing at the origin.
  Body 0.6 m wide, 0.5 m deep, 0.9 m high; the upper drawer slides out along -x by 0..0.45 m.
  `handle`: a vertical bar 0.04 m in front of the drawer's front face at height 0.75 m, z along
  the bar (the axis of the paper's cylindrical task space TransZ RotZ TransX RotX RotY RotZ).
  For the PR2 (robots/pr2.urdf) at the origin, d = 0.8 puts the closed handle 0.76 m in front of
  the robot and the fully opened one 0.31 m in front: both inside the right arm's reach.
  `rim`: the lip along the top edge of the drawer's front panel, 0.775 m high and protruding
  0.02 m in front of the front face: an alternative grasp to the handle (the paper's section VI
  variant "a rim that is easier to grip": change only the task's o1 to upper_drawer.rim). x into
  the cupboard like the handle, z along the lip (the cupboard's -y), so the same cylindrical task
  space applies with the lip as its axis; the gripper grasps it rolled a quarter turn, its
  fingers closing on the lip from above and below.
  `door`: the hinged door of the lower compartment, 0.6 m wide and 0.6 m high (0.05..0.65 m),
  hinged on the front's right edge (y = -0.3, seen from in front) about the vertical; it swings
  out towards whoever stands in front by 0..1.75 rad (100 degrees). `door_handle`: a vertical bar
  0.04 m in front of the door, 0.2 m from its free edge, 0.63 m high (near the door's top, so
  that a PR2 at the origin reaches it with its elbow bent), axes as `handle`'s when the door is
  closed: 0.40 m from the hinge, the radius of the paper's cylindrical coordinates about the
  pivot (the "drawer that swivels open like a door" of its section VI). `door_hinge`: on the
  hinge's axis at the door's foot, fixed to the cupboard (it does not turn with the door), axes
  as `cupboard`'s: the origin of those cylindrical coordinates (RotZ about it is the door's
  opening angle).

  Physics (itasc::MujocoDriver; kinematics ignores it). No published figures exist for this
  cupboard; the values are assumed for a wooden kitchen drawer on runners: a 2 kg drawer box
  0.5 m deep, 0.55 m wide, 0.15 m high (centre of mass 0.25 m behind the front face, 0.05 m
  below the handle; inertia of a solid box of that size), 8 N of Coulomb friction along the
  slide and 10 N s/m of viscous damping: a gripper has to pull with more than 8 N to move it.
  The door (assumed likewise): a 3 kg panel 0.02 m thick (solid-box inertia), 0.5 N m of
  Coulomb friction and 0.5 N m s/rad of damping in its hinge.
-->
<robot name="cupboard">
  <link name="cupboard"/>
  <link name="upper_drawer">
    <inertial>
      <origin xyz="0.25 0 -0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0542" ixy="0" ixz="0" iyy="0.0454" iyz="0" izz="0.0921"/>
    </inertial>
  </link>
  <link name="handle"/>
  <link name="rim"/>
  <joint name="upper_drawer_joint" type="prismatic">
    <parent link="cupboard"/>
    <child link="upper_drawer"/>
    <origin xyz="0 0 0.75" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.45" effort="100" velocity="0.5"/>
    <dynamics damping="10" friction="8"/>
  </joint>
  <joint name="handle_joint" type="fixed">
    <parent link="upper_drawer"/>
    <child link="handle"/>
    <origin xyz="-0.04 0 0" rpy="0 0 0"/>
  </joint>
  <!-- The rim: the lip on the drawer front's top edge (see the comment at the top). -->
  <joint name="rim_joint" type="fixed">
    <parent link="upper_drawer"/>
    <child link="rim"/>
    <origin xyz="-0.02 0 0.025" rpy="1.5707963267948966 0 0"/>
  </joint>
  <!-- The door and its handle (see the comment at the top). -->
  <link name="door">
    <inertial>
      <origin xyz="0.01 0.3 0.3" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.18" ixy="0" ixz="0" iyy="0.0901" iyz="0" izz="0.0901"/>
    </inertial>
  </link>
  <link name="door_handle"/>
  <link name="door_hinge"/>
  <joint name="door_joint" type="revolute">
    <parent link="cupboard"/>
    <child link="door"/>
    <origin xyz="0 -0.3 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.75" effort="50" velocity="1.0"/>
    <dynamics damping="0.5" friction="0.5"/>
  </joint>
  <!-- The hinge's axis, fixed to the cupboard (it does not turn with the door): the origin of the
       door's cylindrical coordinates (RotZ about the hinge, then height and radius). -->
  <joint name="door_hinge_joint" type="fixed">
    <parent link="cupboard"/>
    <child link="door_hinge"/>
    <origin xyz="0 -0.3 0.05" rpy="0 0 0"/>
  </joint>
  <joint name="door_handle_joint" type="fixed">
    <parent link="door"/>
    <child link="door_handle"/>
    <origin xyz="-0.04 0.4 0.58" rpy="0 0 0"/>
  </joint>
</robot>
