// The simulated ROS robot behind `itasc sim-node`: the kinematic simulation of the built-in
// driver (q += clamp(qdot, +-vmax) dt, then q clamped to the limits), but on the ROS graph, so
// the ROS driver can be tried and tested without hardware.
#include <geometry_msgs/Twist.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>
#include <random>
#include <thread>
#include <unordered_map>

#include "itasc/drivers/ros_options.hpp"
#include "ros_common.hpp"

namespace itasc::drivers {

bool run_sim_node(const SimNodeOptions& options, const std::atomic<bool>& stop,
                  SimNodeReport& report, std::string& error) {
  if (!detail::join_ros(options.node_name, error)) return false;
  const std::size_t n = options.joints.size();
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t j = 0; j < n; ++j) index.emplace(options.joints[j].name, j);
  std::vector<double> q(n), cmd(n, 0.0);
  for (std::size_t j = 0; j < n; ++j) q[j] = options.joints[j].q0;
  std::mutex m;

  const RosDriverOptions& t = options.topics;
  int base[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < 3 && k < t.base_joints.size(); ++k) {
    const auto it = index.find(t.base_joints[k]);
    if (it != index.end()) base[k] = static_cast<int>(it->second);
  }
  auto is_base = [&](std::size_t j) {
    return static_cast<int>(j) == base[0] || static_cast<int>(j) == base[1] ||
           static_cast<int>(j) == base[2];
  };
  std::vector<std::size_t> group;  // Group form: message order
  if (t.group_joints.empty()) {
    for (std::size_t j = 0; j < n; ++j)
      if (!is_base(j)) group.push_back(j);
  } else {
    for (const std::string& name : t.group_joints) {
      const auto it = index.find(name);
      if (it == index.end()) {
        error = "group joint '" + name + "' is no joint of the robot";
        return false;
      }
      group.push_back(it->second);
    }
  }

  ros::CallbackQueue queue;
  ros::NodeHandle nh;
  nh.setCallbackQueue(&queue);
  std::vector<ros::Subscriber> subs;
  auto take = [&](std::size_t j, double v) {
    std::lock_guard lock(m);
    cmd[j] = v;
  };
  const auto hints = ros::TransportHints().tcpNoDelay();
  switch (t.command) {
    case RosCommandForm::PerJoint:
      for (std::size_t j = 0; j < n; ++j) {
        if (is_base(j)) continue;
        subs.push_back(nh.subscribe<std_msgs::Float64>(
            detail::joint_topic(t.joint_command_topic, options.joints[j].name), 4,
            [&, j](const std_msgs::Float64::ConstPtr& msg) {
              take(j, msg->data);
              std::lock_guard lock(m);
              ++report.commands;
            },
            ros::VoidConstPtr(), hints));
      }
      break;
    case RosCommandForm::Group:
      subs.push_back(nh.subscribe<std_msgs::Float64MultiArray>(
          t.group_command_topic, 4,
          [&](const std_msgs::Float64MultiArray::ConstPtr& msg) {
            std::lock_guard lock(m);
            ++report.commands;
            for (std::size_t k = 0; k < group.size() && k < msg->data.size(); ++k)
              cmd[group[k]] = msg->data[k];
          },
          ros::VoidConstPtr(), hints));
      break;
    case RosCommandForm::JointState:
      subs.push_back(nh.subscribe<sensor_msgs::JointState>(
          t.group_command_topic, 4,
          [&](const sensor_msgs::JointState::ConstPtr& msg) {
            std::lock_guard lock(m);
            ++report.commands;
            for (std::size_t k = 0; k < msg->name.size() && k < msg->velocity.size(); ++k) {
              const auto it = index.find(msg->name[k]);
              if (it != index.end()) cmd[it->second] = msg->velocity[k];
            }
          },
          ros::VoidConstPtr(), hints));
      break;
  }
  if (base[0] >= 0 && base[1] >= 0 && base[2] >= 0 && !t.base_command_topic.empty()) {
    subs.push_back(nh.subscribe<geometry_msgs::Twist>(
        t.base_command_topic, 4,
        [&](const geometry_msgs::Twist::ConstPtr& msg) {
          std::lock_guard lock(m);
          ++report.commands;
          // The Twist is in the base frame; the base joints move along the world axes.
          const double yaw = q[static_cast<std::size_t>(base[2])];
          cmd[static_cast<std::size_t>(base[0])] =
              std::cos(yaw) * msg->linear.x - std::sin(yaw) * msg->linear.y;
          cmd[static_cast<std::size_t>(base[1])] =
              std::sin(yaw) * msg->linear.x + std::cos(yaw) * msg->linear.y;
          cmd[static_cast<std::size_t>(base[2])] = msg->angular.z;
        },
        ros::VoidConstPtr(), hints));
  }
  ros::Publisher pub = nh.advertise<sensor_msgs::JointState>(t.joint_states_topic, 16);
  ros::AsyncSpinner spinner(1, &queue);
  spinner.start();

  // The message layout: `split` messages, the joints in a seeded shuffled order.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (options.shuffle_seed != 0) {
    std::mt19937 rng(options.shuffle_seed);
    std::shuffle(order.begin(), order.end(), rng);
  }
  const std::size_t parts = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::max(options.split, 1)), 1, std::max<std::size_t>(n, 1));
  std::vector<sensor_msgs::JointState> msgs(parts);
  std::vector<std::vector<std::size_t>> members(parts);
  for (std::size_t k = 0; k < n; ++k)
    members[k * parts / std::max<std::size_t>(n, 1)].push_back(order[k]);
  for (std::size_t p = 0; p < parts; ++p) {
    for (std::size_t j : members[p]) msgs[p].name.push_back(options.joints[j].name);
    msgs[p].position.resize(members[p].size());
    msgs[p].velocity.resize(members[p].size());
  }

  const auto dt = std::chrono::nanoseconds(
      static_cast<long long>(options.period / std::max(options.speed, 1e-3) * 1e9));
  std::vector<double> qdot(n, 0.0);
  auto next = std::chrono::steady_clock::now();
  while (!stop.load() && ros::ok()) {
    {
      std::lock_guard lock(m);
      for (std::size_t j = 0; j < n; ++j) {
        const SimJoint& s = options.joints[j];
        double v = cmd[j];
        if (std::abs(v) > s.velocity_limit) {
          v = std::copysign(s.velocity_limit, v);
          ++report.velocity_clamps;
        }
        double x = q[j] + v * options.period;
        if (x < s.lower || x > s.upper) {
          x = std::clamp(x, s.lower, s.upper);
          ++report.position_clamps;
        }
        qdot[j] = (x - q[j]) / options.period;
        q[j] = x;
      }
    }
    const ros::Time now = ros::Time::now();
    for (std::size_t p = 0; p < parts; ++p) {
      msgs[p].header.stamp = now;
      for (std::size_t k = 0; k < members[p].size(); ++k) {
        msgs[p].position[k] = q[members[p][k]];
        msgs[p].velocity[k] = qdot[members[p][k]];
      }
      pub.publish(msgs[p]);
      ++report.published;
    }
    next += dt;
    const auto now_steady = std::chrono::steady_clock::now();
    if (next < now_steady) next = now_steady;  // overloaded: no burst to catch up
    std::this_thread::sleep_until(next);
  }
  spinner.stop();
  std::lock_guard lock(m);
  report.q = q;
  return true;
}

}  // namespace itasc::drivers
