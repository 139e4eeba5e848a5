#include "ros_common.hpp"

#include <ros/master.h>
#include <ros/ros.h>

#include <cstdlib>

namespace itasc::drivers::detail {

bool join_ros(const std::string& node_name, std::string& error) {
  if (!ros::isInitialized()) {
    // No rosout: the driver logs through itasc's own diagnostics, not the ROS log topic.
    ros::init(ros::M_string{}, node_name,
              ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
  }
  if (!ros::master::check()) {
    const char* uri = std::getenv("ROS_MASTER_URI");
    error = "no ROS master answers at " + ros::master::getURI() +
            (uri == nullptr ? " (ROS_MASTER_URI is not set, so the default)" : "");
    return false;
  }
  return true;
}

std::string joint_topic(std::string_view pattern, std::string_view joint) {
  std::string out(pattern);
  const std::size_t at = out.find("{joint}");
  if (at == std::string::npos) {
    if (out.empty() || out.back() != '/') out += '/';
    out += joint;
  } else {
    out.replace(at, 7, joint);
  }
  return out;
}

}  // namespace itasc::drivers::detail
