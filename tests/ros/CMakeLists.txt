# The ROS driver's tests: each test process starts its own rosmaster on a free loopback port
# (ros_harness) and a robot in a second process (robot_double, built as C++17 like every
# translation unit that includes Debian's ROS message headers).
pkg_check_modules(ROSCPP_TEST REQUIRED IMPORTED_TARGET roscpp)
add_executable(ros_robot_double robot_double.cpp)
set_target_properties(ros_robot_double PROPERTIES CXX_STANDARD 17)
target_link_libraries(ros_robot_double PRIVATE PkgConfig::ROSCPP_TEST)

itasc_add_test(test_ros
  SOURCES test_ros_driver.cpp ros_harness.cpp robot_double_client.cpp
  LIBS itasc_ros)
target_compile_definitions(test_ros PRIVATE ITASC_ROBOT_DOUBLE="$<TARGET_FILE:ros_robot_double>")
add_dependencies(test_ros ros_robot_double itasc)

# The drawer application over ROS, end to end (itasc run, itasc sim-node, a master per test).
itasc_add_test(test_ros_drawer
  SOURCES test_ros_drawer.cpp ros_harness.cpp robot_double_client.cpp
  LIBS itasc_kinematics)
target_compile_definitions(test_ros_drawer PRIVATE ITASC_ROBOT_DOUBLE="$<TARGET_FILE:ros_robot_double>")
add_dependencies(test_ros_drawer ros_robot_double itasc)

# The latency measurement (scripts/bench_ros.sh), not a test.
add_executable(ros_latency ros_latency.cpp ros_harness.cpp robot_double_client.cpp)
target_link_libraries(ros_latency PRIVATE itasc_ros)
target_compile_definitions(ros_latency PRIVATE ITASC_ROBOT_DOUBLE="$<TARGET_FILE:ros_robot_double>")
add_dependencies(ros_latency ros_robot_double)

# ros/itasc/launch/drawer.launch through roslaunch against the test's own master.
itasc_add_test(test_ros_launch
  SOURCES test_ros_launch.cpp ros_harness.cpp robot_double_client.cpp)
target_compile_definitions(test_ros_launch PRIVATE ITASC_ROBOT_DOUBLE="$<TARGET_FILE:ros_robot_double>")
add_dependencies(test_ros_launch ros_robot_double itasc)
