# itasc::RosDriver and the simulated ROS robot, on Debian's ROS 1 (roscpp, std_msgs,
# sensor_msgs, geometry_msgs, tf2_msgs: scripts/deps.sh installs them).
pkg_check_modules(ROSCPP REQUIRED IMPORTED_TARGET roscpp)
# tf2's BufferCore: SceneElements located from TF (External{tf = ...}).
pkg_check_modules(TF2 REQUIRED IMPORTED_TARGET tf2)

# Debian's generated ROS message headers use std::allocator<void>::rebind, gone in C++20: the
# code that includes them is C++17 and sees the rest of itasc only through ros_options.hpp.
add_library(itasc_ros_link OBJECT ros_common.cpp ros_link.cpp sim_node.cpp)
set_target_properties(itasc_ros_link PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(itasc_ros_link PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(itasc_ros_link PUBLIC Eigen3::Eigen PkgConfig::ROSCPP PkgConfig::TF2)

add_library(itasc_ros ros_driver.cpp ros_properties.cpp $<TARGET_OBJECTS:itasc_ros_link>)
target_link_libraries(itasc_ros PUBLIC itasc_runtime Eigen3::Eigen PkgConfig::ROSCPP PkgConfig::TF2)

# The ROS package (ros/itasc: package.xml, the launch file, the node wrapper) and the drawer
# application it launches, installed so that the launch file's paths relative to itself hold
# as in the source tree: <data>/ros/itasc/launch/../../.. is <data> with robots/ and examples/.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/ros/itasc DESTINATION ${ITASC_DATA_SUBDIR}/ros
  USE_SOURCE_PERMISSIONS)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/02_open_drawer
  DESTINATION ${ITASC_DATA_SUBDIR}/examples)
