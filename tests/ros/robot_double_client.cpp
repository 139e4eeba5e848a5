#include "robot_double_client.hpp"

#include <sstream>

#ifndef ITASC_ROBOT_DOUBLE
#error "ITASC_ROBOT_DOUBLE names the robot_double executable"
#endif

namespace itasc::testing {

std::vector<RobotRecord::Cmd> RobotRecord::on(const std::string& topic) const {
  std::vector<Cmd> out;
  for (const Cmd& c : cmds)
    if (c.topic == topic) out.push_back(c);
  return out;
}

bool RobotDouble::start(const std::vector<std::string>& args, const std::string& dir) {
  static int count = 0;
  record_ = dir + "/robot" + std::to_string(++count) + ".txt";
  std::vector<std::string> argv{ITASC_ROBOT_DOUBLE};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back("--record");
  argv.push_back(record_);
  return process_.start(argv, record_ + ".log");
}

RobotRecord RobotDouble::stop() {
  process_.stop(15, 5.0);
  RobotRecord r;
  std::istringstream in(read_text(record_));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string kind;
    l >> kind;
    if (kind == "cmd") {
      RobotRecord::Cmd c;
      l >> c.t >> c.topic;
      if (c.topic.find("/joint_group_velocity_controller/command") == 0 && l.peek() == ' ') {
        // joint_state form: "topic names;" then values
        std::string rest;
        std::getline(l, rest);
        std::istringstream rs(rest);
        std::string first;
        rs >> first;
        if (first.find(';') != std::string::npos) {
          c.topic += " " + first;
        } else {
          c.values.push_back(std::stod(first));
        }
        double v;
        while (rs >> v) c.values.push_back(v);
      } else {
        double v;
        while (l >> v) c.values.push_back(v);
      }
      r.cmds.push_back(c);
    } else if (kind == "tf") {
      RobotRecord::Tf t;
      l >> t.child >> t.parent;
      for (double& v : t.v) l >> v;
      r.tfs.push_back(t);
    } else if (kind == "event") {
      std::string rest;
      std::getline(l, rest);
      r.events.push_back(rest.empty() ? rest : rest.substr(1));
    } else if (kind == "transition" || kind == "state") {
      std::string rest;
      std::getline(l, rest);
      (kind == "state" ? r.states : r.transitions).push_back(rest.empty() ? rest : rest.substr(1));
    } else if (kind == "diag") {
      std::string rest;
      std::getline(l, rest);
      std::vector<std::string> f;
      std::istringstream fs(rest.empty() ? rest : rest.substr(1));
      std::string field;
      while (std::getline(fs, field, '\t')) f.push_back(field);
      if (f.size() < 3) continue;
      RobotRecord::Diag d;
      d.level = std::stoi(f[0]);
      d.name = f[1];
      d.message = f[2];
      for (std::size_t i = 3; i < f.size(); ++i) {
        const auto eq = f[i].find('=');
        if (eq != std::string::npos) d.values[f[i].substr(0, eq)] = f[i].substr(eq + 1);
      }
      r.diags.push_back(d);
    } else if (kind == "q") {
      double v;
      while (l >> v) r.q.push_back(v);
    }
  }
  return r;
}

}  // namespace itasc::testing
