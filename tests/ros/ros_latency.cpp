// The ROS driver's latency at 1 kHz on loopback (scripts/bench_ros.sh): a rosmaster and a robot
// publishing JointState every millisecond (tests/ros/robot_double.cpp), the driver's loop
// read -> command -> write. Prints, over N cycles, the median and 99th percentile of
//   ros:  receipt of the JointState that completed a measurement -> its command published
//         (the driver's own clock, RosDriver::latencies())
//   loop: read() returning -> write() returning, on the control thread (the raw loop)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "itasc/drivers/ros.hpp"
#include "robot_double_client.hpp"
#include "ros_harness.hpp"

namespace {
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}
}  // namespace

int main(int argc, char** argv) {
  using namespace itasc;
  const int cycles = argc > 1 ? std::atoi(argv[1]) : 5000;
  testing::RosMaster master;
  std::string error;
  if (!master.start(error)) {
    std::fprintf(stderr, "ros_latency: %s\n", error.c_str());
    return 1;
  }
  std::vector<std::string> joints;
  std::string names;
  for (int j = 1; j <= 7; ++j) {
    joints.push_back("j" + std::to_string(j));
    names += (j > 1 ? "," : "") + joints.back();
  }
  testing::RobotDouble robot;
  robot.start(
      {"--joints", names, "--q0", "0,0,0,0,0,0,0", "--period", "0.001", "--command", "group"},
      master.dir());
  drivers::RosDriverOptions o;
  o.period = 0.001;
  o.timeout_periods = 1000;  // a loaded machine misses periods; this measures, it does not judge
  o.connect_timeout = 20.0;
  o.command = drivers::RosCommandForm::Group;
  o.tf = false;
  runtime::DriverContext c;
  c.path = "bench";
  c.period = o.period;
  c.joint_names = joints;
  drivers::RosDriver driver(o, c);
  runtime::Measured m;
  m.q.assign(joints.size(), 0.0);
  m.qdot.assign(joints.size(), 0.0);
  Diagnostics diags;
  if (!driver.open(m, diags)) {
    for (const Diagnostic& d : diags.items())
      std::fprintf(stderr, "ros_latency: %s\n", d.message.c_str());
    return 1;
  }
  runtime::Command cmd;
  cmd.qdot.assign(joints.size(), 0.0);
  std::vector<double> loop;
  loop.reserve(static_cast<std::size_t>(cycles));
  for (int k = 0; k < cycles; ++k) {
    if (!driver.read(m).ok()) {
      std::fprintf(stderr, "ros_latency: read failed\n");
      return 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t j = 0; j < joints.size(); ++j) cmd.qdot[j] = -0.1 * m.q[j];
    (void)driver.write(cmd, {});
    loop.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const std::vector<double> ros = driver.latencies();
  driver.close();
  robot.stop();
  std::printf("ROS driver at 1 kHz on loopback, %d cycles, 7 joints, group command:\n", cycles);
  std::printf(
      "  JointState received -> command published: median %.1f us, p99 %.1f us (%zu samples)\n",
      percentile(ros, 0.5) * 1e6, percentile(ros, 0.99) * 1e6, ros.size());
  std::printf("  raw loop, read() returned -> write() returned: median %.1f us, p99 %.1f us\n",
              percentile(loop, 0.5) * 1e6, percentile(loop, 0.99) * 1e6);
  return 0;
}
