-- The drawer's driver on a ROS robot (app_ros.lua uses it): pr2driver.lua with one word
-- changed, so both start the robot at the same initial_positions. The robot publishes
-- sensor_msgs/JointState every 10 ms and takes one std_msgs/Float64 per joint on
-- /<joint>_velocity_controller/command (the PR2's convention; `itasc sim-node --app app_ros.lua`
-- plays it).
local driver = include "pr2driver.lua"
driver.type = "itasc::RosDriver"
driver.period = 0.01
return driver
