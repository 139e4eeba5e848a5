-- The drawer application on a ROS robot: app.lua with its Driver's file replaced by
-- pr2driver_ros.lua (itasc::RosDriver). ros/itasc/launch/drawer.launch runs it against the
-- simulated PR2.
local app = include "app.lua"
app.drivers[1].file = "file://pr2driver_ros.lua"
return app
