// The ROS driver's options and the simulated ROS robot, in plain C++17 types: Debian's ROS 1
// message headers do not compile as C++20 (they use std::allocator<void>::rebind), so the
// code that talks to roscpp is built as C++17 and shares only this header with the rest.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace itasc::drivers {

// How joint velocities reach the robot.
enum class RosCommandForm : std::uint8_t {
  PerJoint,    // std_msgs/Float64 on joint_command_topic with {joint} replaced (PR2)
  Group,       // std_msgs/Float64MultiArray on group_command_topic, group_joints order
  JointState,  // sensor_msgs/JointState (name + velocity) on group_command_topic
};

struct RosDriverOptions {
  std::string node_name = "itasc";
  std::string joint_states_topic = "/joint_states";
  RosCommandForm command = RosCommandForm::PerJoint;
  std::string joint_command_topic = "/{joint}_velocity_controller/command";
  std::string group_command_topic = "/joint_group_velocity_controller/command";
  std::vector<std::string> group_joints;  // Group/JointState order; empty: the commanded joints
  // A planar base modelled in the URDF as three joints (x, y along the world axes, yaw):
  // their velocities go out as one geometry_msgs/Twist in the base frame, not per joint.
  std::string base_command_topic;        // "" : no planar base
  std::vector<std::string> base_joints;  // x, y, yaw joint names
  double period = 0.01;                  // s, the robot's JointState period
  int timeout_periods = 10;              // silence (or stamp age) that stops the run
  double connect_timeout = 5.0;          // s, open() waits this long for the robot
  bool tf = true;                        // broadcast the engine's frames on /tf
  double tf_period = 0.02;               // s, at most one TF message per this
  std::string world_frame = "world";
  std::string tf_prefix = "itasc";  // frames go out as <prefix>/<entity>/<link>
  bool tf_root_links = true;        // also world -> <root link> of every robot
  std::string events_in_topic = "/itasc/common_events_in";
  std::string events_out_topic = "/itasc/common_events_out";
  // Each statechart transition as "chart: from -> to", and (latched) every chart's active state
  // as "application: root.running; itasc: root.running.opening; ...".
  std::string transitions_topic = "/itasc/transitions";
  std::string state_topic = "/itasc/state";
  // diagnostic_msgs/DiagnosticArray: each task's errors and each solver level's status
  // ("" : none), at most one message per diagnostics_period.
  std::string diagnostics_topic = "/diagnostics";
  double diagnostics_period = 0.1;  // s
  // SceneElements located by External{tf = ...} or External{topic = ...}: a pose older than this
  // (by its stamp, or by when it arrived for an unstamped one; a static TF never ages) stops
  // the run naming the SceneElement.
  double pose_timeout = 0.5;      // s
  double grasp_distance = 0.005;  // m: e_grasp succeeds this close to the object frame
  // Where the application expects the robot to start (the simulation driver's property of the
  // same name, so one driver file serves both): open() fails when a joint is farther than
  // initial_tolerance from it, rather than run trajectories planned from elsewhere.
  std::vector<std::pair<std::string, double>> initial_positions;
  double initial_tolerance = 0.05;  // rad or m
};

// The TF child frame the driver broadcasts for a DriverContext frame ("pr2.r_gripper_tool_frame"
// with prefix "itasc" -> "itasc/pr2/r_gripper_tool_frame").
std::string tf_frame_name(std::string_view prefix, std::string_view frame);

// The simulated ROS robot (`itasc sim-node`): integrates the velocity commands it receives
// (clamped to the velocity limits, then the positions to the position limits) and publishes
// sensor_msgs/JointState at `period`, until `stop` is set or ROS shuts down.
struct SimJoint {
  std::string name;
  double lower = 0.0, upper = 0.0, velocity_limit = 0.0;
  double q0 = 0.0;
};
struct SimNodeOptions {
  std::string node_name = "itasc_sim";
  std::vector<SimJoint> joints;
  RosDriverOptions topics;  // joint_states_topic, command form and topics, base joints
  double period = 0.01;
  // How the joint states go out: in `split` messages per period, joints in a seeded shuffled
  // order (real robots publish arms, grippers and bases separately, in any order).
  int split = 1;
  unsigned shuffle_seed = 0;  // 0: URDF order
  // Simulated time per wall-clock time: 2 publishes every period / 2 of wall time (stamps stay
  // wall-clock). Tests run the drawer application twice as fast.
  double speed = 1.0;
};
struct SimNodeReport {
  std::vector<double> q;            // final positions, SimNodeOptions::joints order
  std::size_t commands = 0;         // command messages received
  std::size_t position_clamps = 0;  // periods in which a joint hit a position limit
  std::size_t velocity_clamps = 0;  // commands beyond a velocity limit
  std::size_t published = 0;        // JointState messages sent
};
// Returns false (message in `error`) when no ROS master answers.
bool run_sim_node(const SimNodeOptions& options, const std::atomic<bool>& stop,
                  SimNodeReport& report, std::string& error);

}  // namespace itasc::drivers
