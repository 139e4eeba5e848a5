// Runs tests/ros/robot_double.cpp as a second process and reads back what it received.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ros_harness.hpp"

namespace itasc::testing {

struct RobotRecord {
  struct Cmd {
    double t = 0.0;  // s since the robot's fault began (negative before)
    std::string topic;
    std::vector<double> values;
  };
  struct Tf {
    std::string child, parent;
    double v[7] = {};  // x y z qx qy qz qw
  };
  std::vector<Cmd> cmds;
  std::vector<Tf> tfs;
  std::vector<std::string> events;
  std::vector<std::string> transitions, states;
  struct Diag {
    int level = 0;  // diagnostic_msgs/DiagnosticStatus: 0 OK, 1 WARN, 2 ERROR
    std::string name, message;
    std::map<std::string, std::string> values;
  };
  std::vector<Diag> diags;  // every status of every /diagnostics message, in order
  std::vector<double> q;    // final positions
  std::vector<Cmd> on(const std::string& topic) const;
};

class RobotDouble {
 public:
  // `args` as robot_double takes them; the record goes to a file in `dir`.
  bool start(const std::vector<std::string>& args, const std::string& dir);
  RobotRecord stop();  // SIGTERM, then parse the record
 private:
  ChildProcess process_;
  std::string record_;
};

}  // namespace itasc::testing
