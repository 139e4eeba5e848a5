<?xml version="1.0"?>
<!-- itasc as a ROS 1 package, so that roslaunch finds its launch files and its node
     (`roslaunch itasc drawer.launch`); itasc itself is built with CMake (see the README). -->
<package format="2">
  <name>itasc</name>
  <version>0.1.0</version>
  <description>Constraint-based robot task specification and execution after iTaSC: the
    simulated robot (itasc sim-node) and applications run with itasc::RosDriver.</description>
  <maintainer email="itasc@localhost">itasc</maintainer>
  <license>unspecified</license>
  <exec_depend>roscpp</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
</package>
