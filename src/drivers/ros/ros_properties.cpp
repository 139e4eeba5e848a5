// The itasc::RosDriver registry entry's properties (what a model's Driver file may set) and
// the factory that turns the checked values into RosDriverOptions.
#include "itasc/runtime/properties.hpp"

#include <algorithm>

#include "itasc/core/suggest.hpp"
#include "itasc/drivers/ros.hpp"
#include "itasc/runtime/registry.hpp"

namespace itasc::drivers {

using runtime::PropertySpec;
using runtime::ValueType;

std::vector<PropertySpec> ros_driver_properties() {
  const RosDriverOptions d;
  return {
      PropertySpec("joint_states_topic", ValueType::Text)
          .default_to(d.joint_states_topic)
          .described("sensor_msgs/JointState in; any order, any split, names as in the URDF"),
      PropertySpec("command", ValueType::Text)
          .default_to("per_joint")
          .one_of({"per_joint", "group", "joint_state"})
          .described("per_joint: std_msgs/Float64 per joint (PR2); group: "
                     "std_msgs/Float64MultiArray (JointGroupVelocityController); joint_state: "
                     "sensor_msgs/JointState velocities"),
      PropertySpec("joint_command_topic", ValueType::Text)
          .default_to(d.joint_command_topic)
          .described("per_joint: the topic of each joint, {joint} replaced by its name"),
      PropertySpec("group_command_topic", ValueType::Text)
          .default_to(d.group_command_topic)
          .described("group and joint_state: the one command topic"),
      PropertySpec("group_joints", ValueType::TextArray)
          .no_default()
          .described("group: the controller's joint order (default: the robots' joints)"),
      PropertySpec("base_command_topic", ValueType::Text)
          .default_to("")
          .described("geometry_msgs/Twist for a planar base (e.g. /cmd_vel); needs base_joints"),
      PropertySpec("base_joints", ValueType::TextArray)
          .no_default()
          .described("the base's x, y and yaw joints of the URDF, commanded through the Twist"),
      PropertySpec("timeout_periods", ValueType::Count)
          .default_to(d.timeout_periods)
          .at_least(2)
          .described("periods of silence (or of stamp age) of any joint that stop the run"),
      PropertySpec("connect_timeout", ValueType::Real)
          .default_to(d.connect_timeout)
          .at_least(0.0)
          .described("s, how long to wait for the robot's first joint states and subscribers"),
      PropertySpec("tf", ValueType::Boolean)
          .default_to(1.0)
          .described("broadcast every task frame and entity root on /tf"),
      PropertySpec("tf_period", ValueType::Real)
          .default_to(d.tf_period)
          .at_least(0.0)
          .described("s, at most one /tf message per this"),
      PropertySpec("world_frame", ValueType::Text).default_to(d.world_frame).described("TF parent"),
      PropertySpec("tf_prefix", ValueType::Text)
          .default_to(d.tf_prefix)
          .described("frames go out as <tf_prefix>/<entity>/<link>"),
      PropertySpec("tf_root_links", ValueType::Boolean)
          .default_to(1.0)
          .described("also world -> <root link> of each robot, so robot_state_publisher's tree "
                     "hangs under world"),
      PropertySpec("events_in_topic", ValueType::Text)
          .default_to(d.events_in_topic)
          .described("std_msgs/String events raised in the statecharts"),
      PropertySpec("events_out_topic", ValueType::Text)
          .default_to(d.events_out_topic)
          .described("std_msgs/String: the events the statecharts send the driver"),
      PropertySpec("transitions_topic", ValueType::Text)
          .default_to(d.transitions_topic)
          .described("std_msgs/String: each statechart transition, \"chart: from -> to\""),
      PropertySpec("state_topic", ValueType::Text)
          .default_to(d.state_topic)
          .described("std_msgs/String, latched: every chart's active state"),
      PropertySpec("diagnostics_topic", ValueType::Text)
          .default_to(d.diagnostics_topic)
          .described("diagnostic_msgs/DiagnosticArray: each task's errors, each solver level's "
                     "status (\"\": none)"),
      PropertySpec("diagnostics_period", ValueType::Real)
          .default_to(d.diagnostics_period)
          .at_least(0.0)
          .described("s, at most one diagnostics message per this"),
      PropertySpec("pose_timeout", ValueType::Real)
          .default_to(d.pose_timeout)
          .at_least(0.0)
          .described("s: a SceneElement's External pose (TF or PoseStamped) older than this "
                     "stops the run"),
      PropertySpec("grasp_distance", ValueType::Real)
          .default_to(d.grasp_distance)
          .at_least(0.0)
          .described("m: e_grasp succeeds (e_grasped) this close to the object frame"),
      PropertySpec("node_name", ValueType::Text).default_to(d.node_name).described("ROS node name"),
      PropertySpec("initial_positions", ValueType::RealMap)
          .no_default()
          .described("where the application expects the robot to start, by joint name"),
      PropertySpec("initial_tolerance", ValueType::Real)
          .default_to(d.initial_tolerance)
          .at_least(0.0)
          .described("rad or m: open() fails when a joint starts farther than this from it"),
  };
}

RosDriverOptions ros_driver_options(const runtime::Config& c) {
  RosDriverOptions o;
  auto text = [&](const char* name, std::string& out) {
    if (c.find(name) != nullptr) out = c.text(name);
  };
  auto texts = [&](const char* name, std::vector<std::string>& out) {
    if (c.find(name) != nullptr) {
      const auto v = c.texts(name);
      out.assign(v.begin(), v.end());
    }
  };
  auto real = [&](const char* name, double& out) {
    if (c.find(name) != nullptr) out = c.real(name);
  };
  text("joint_states_topic", o.joint_states_topic);
  std::string command = "per_joint";
  text("command", command);
  o.command = command == "group"         ? RosCommandForm::Group
              : command == "joint_state" ? RosCommandForm::JointState
                                         : RosCommandForm::PerJoint;
  text("joint_command_topic", o.joint_command_topic);
  text("group_command_topic", o.group_command_topic);
  texts("group_joints", o.group_joints);
  text("base_command_topic", o.base_command_topic);
  texts("base_joints", o.base_joints);
  real("period", o.period);  // the engine sets it from the common `period` (make_ros_driver)
  if (c.find("timeout_periods") != nullptr)
    o.timeout_periods = static_cast<int>(c.integer("timeout_periods"));
  real("connect_timeout", o.connect_timeout);
  if (c.find("tf") != nullptr) o.tf = c.boolean("tf");
  real("tf_period", o.tf_period);
  text("world_frame", o.world_frame);
  text("tf_prefix", o.tf_prefix);
  if (c.find("tf_root_links") != nullptr) o.tf_root_links = c.boolean("tf_root_links");
  text("events_in_topic", o.events_in_topic);
  text("events_out_topic", o.events_out_topic);
  text("transitions_topic", o.transitions_topic);
  text("state_topic", o.state_topic);
  text("diagnostics_topic", o.diagnostics_topic);
  real("diagnostics_period", o.diagnostics_period);
  real("pose_timeout", o.pose_timeout);
  real("grasp_distance", o.grasp_distance);
  text("node_name", o.node_name);
  if (c.find("initial_positions") != nullptr) {
    const auto names = c.texts("initial_positions");
    const auto values = c.reals("initial_positions");
    for (std::size_t i = 0; i < names.size() && i < values.size(); ++i)
      o.initial_positions.emplace_back(names[i], values[i]);
  }
  real("initial_tolerance", o.initial_tolerance);
  return o;
}

std::unique_ptr<runtime::Driver> make_ros_driver(const runtime::Config& config,
                                                 const runtime::DriverContext& context) {
  RosDriverOptions o = ros_driver_options(config);
  o.period = context.period;  // the engine's: the driver's `period`, or `itasc run --period`
  return std::make_unique<RosDriver>(std::move(o), context);
}

void check_ros_driver(const runtime::Config& config, const runtime::DriverContext& context,
                      Diagnostics& diags) {
  // Every joint a property names must be one of the robots' (by its URDF name).
  const std::vector<std::string> joints = ros_joint_names(context);
  auto check = [&](const char* property, std::span<const std::string> names) {
    const runtime::ConfigValue* v = config.find(property);
    for (const std::string& n : names) {
      if (std::find(joints.begin(), joints.end(), n) != joints.end()) continue;
      diags.error(
          v != nullptr && !v->model_path.empty() ? v->model_path : context.path + "." + property,
          "'" + n + "' is no joint of the robots", v != nullptr ? v->where : SourceRegion{},
          did_you_mean(n, joints));
    }
  };
  check("group_joints", config.texts("group_joints"));
  check("base_joints", config.texts("base_joints"));
  check("initial_positions", config.texts("initial_positions"));
  if (config.given("base_joints") && config.texts("base_joints").size() != 3) {
    const runtime::ConfigValue* v = config.find("base_joints");
    diags.error(v->model_path.empty() ? context.path + ".base_joints" : v->model_path,
                "a planar base needs three joints (x, y, yaw), got " +
                    std::to_string(config.texts("base_joints").size()),
                v->where);
  }
  if (config.given("base_joints") != (config.find("base_command_topic") != nullptr &&
                                      !config.text("base_command_topic").empty())) {
    diags.error(context.path,
                "base_joints and base_command_topic go together: give both or neither", {},
                "base_command_topic is the base's geometry_msgs/Twist topic, e.g. /cmd_vel");
  }
}

runtime::ComponentType ros_driver_type() {
  runtime::ComponentType t{
      "itasc::RosDriver", model::ComponentKind::Driver,
      "a robot over ROS 1: sensor_msgs/JointState in, joint velocities out (per joint, group or "
      "JointState; a planar base as geometry_msgs/Twist), TF, events",
      runtime::driver_properties(ros_driver_properties())};
  t.make_driver = &make_ros_driver;
  t.check_driver = &check_ros_driver;
  return t;
}

}  // namespace itasc::drivers
