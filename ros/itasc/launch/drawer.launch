<!-- The drawer application (examples/02_open_drawer/app_ros.lua) on the simulated PR2:
       roslaunch ros/itasc/launch/drawer.launch            (source tree, after scripts/build.sh)
       roslaunch itasc drawer.launch                       (installed: ROS_PACKAGE_PATH=<prefix>/share/itasc/ros)
     starts `itasc sim-node` (the robot the application's RosDriver expects, where its
     initial_positions say), robot_state_publisher with the PR2's URDF (its links on /tf under
     the driver's world -> base_footprint) and `itasc run`; when the application ends,
     everything stops (the run is required). -->
<launch>
  <!-- paths relative to this file hold in the source tree and in the installed tree alike -->
  <arg name="data" default="$(dirname)/../../.."/>
  <arg name="app" default="$(arg data)/examples/02_open_drawer/app_ros.lua"/>
  <arg name="urdf" default="$(arg data)/robots/pr2.urdf"/>
  <!-- simulated seconds per wall-clock second -->
  <arg name="speed" default="1"/>
  <!-- extra arguments of `itasc run` (e.g. "\-\-log /tmp/run.csv") -->
  <arg name="run_args" default=""/>

  <param name="robot_description" textfile="$(arg urdf)"/>

  <node name="itasc_sim" pkg="itasc" type="itasc_node" output="screen"
        args="sim-node --app $(arg app) --speed $(arg speed)"/>
  <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher"/>
  <node name="itasc" pkg="itasc" type="itasc_node" output="screen" required="true"
        args="run $(arg app) $(arg run_args)"/>
</launch>
