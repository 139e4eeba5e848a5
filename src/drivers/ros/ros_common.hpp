// What the ROS driver and the simulated robot node share: joining the ROS graph once per
// process, and the command topic of a joint under the PR2 convention.
#pragma once

#include <string>
#include <string_view>

namespace itasc::drivers::detail {

// ros::init (once per process, no SIGINT handler: the caller owns signals) and a check that a
// master answers at ROS_MASTER_URI. On failure `error` says what to do.
bool join_ros(const std::string& node_name, std::string& error);

// "/{joint}_velocity_controller/command" with joint "r_elbow_flex_joint" ->
// "/r_elbow_flex_joint_velocity_controller/command". A pattern without "{joint}" gets the joint
// name appended as a last path element.
std::string joint_topic(std::string_view pattern, std::string_view joint);

}  // namespace itasc::drivers::detail
