// `itasc sim-node ROBOT`: a simulated robot on the ROS graph, to try itasc::RosDriver without
// hardware (src/drivers/ros/sim_node.cpp does the work).
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <ostream>

#include "command.hpp"
#include "itasc/core/diagnostic.hpp"
#include "itasc/core/suggest.hpp"
#include "itasc/drivers/ros.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/load.hpp"
#include "itasc/runtime/engine.hpp"
#include "shipped_robots.hpp"

namespace itasc::cli {
namespace {

namespace kin = itasc::kinematics;

constexpr std::string_view kUsageText =
    "usage: itasc sim-node <FILE.urdf | NAME> [options]\n"
    "       itasc sim-node --app APP.lua [options]\n"
    "\n"
    "A simulated robot on ROS 1 (ROS_MASTER_URI): integrates the velocity commands it receives,\n"
    "clamped to the URDF's velocity limits and then its position limits, and publishes\n"
    "sensor_msgs/JointState every period, until SIGINT or SIGTERM. The topics and the command\n"
    "form are those of itasc::RosDriver, with the same defaults.\n"
    "\n"
    "  --app APP.lua           the robot an application's itasc::RosDriver drives, with that\n"
    "                          driver's period, topics, command form, base joints and\n"
    "                          initial_positions (options given after it override them)\n"
    "  --set JOINT=VALUE       initial position of a joint (repeatable; default: the URDF's\n"
    "                          initial configuration)\n"
    "  --period S              JointState period (default 0.01)\n"
    "  --command FORM          per_joint (default), group or joint_state\n"
    "  --joint-states-topic T  (default /joint_states)\n"
    "  --group-joints a,b,...  group and joint_state: the joint order (default: q order)\n"
    "  --base x,y,yaw          the planar base's joints, commanded by geometry_msgs/Twist\n"
    "  --base-topic T          the base's Twist topic (e.g. /cmd_vel)\n"
    "  --split N               publish the joints in N messages per period\n"
    "  --shuffle SEED          in a shuffled order (seeded)\n"
    "  --speed F               simulated seconds per wall-clock second (default 1)\n"
    "  --report FILE           at exit, write the final positions and counts as JSON\n"
    "\n"
    "exit status: 0 stopped by a signal, 1 the URDF has errors or no master answers, 2 usage\n";

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at <= s.size()) {
    const std::size_t comma = s.find(',', at);
    out.push_back(s.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return out;
}

bool to_number(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

// The robot of an application's RosDriver, as that driver expects it: the entity's URDF, and the
// driver's topics, command form, period and initial positions. False with the model's
// diagnostics printed when it does not load or its driver is no RosDriver.
bool from_app(const std::string& file, std::string& urdf, drivers::SimNodeOptions& options,
              std::vector<std::pair<std::string, std::string>>& sets, std::ostream& err) {
  Diagnostics diags;
  CheckOptions lo;
  lo.deployment_checks = false;  // deploy() makes them
  const std::optional<model::Model> m = load(file, lo, diags);
  runtime::DeployOptions dopt;
  dopt.load_statecharts = false;
  std::unique_ptr<runtime::Engine> engine;
  if (m && !diags.has_errors()) engine = runtime::Engine::deploy(*m, dopt, diags);
  std::unique_ptr<runtime::Driver> driver;
  if (engine && !diags.has_errors()) driver = runtime::make_driver(*engine, diags);
  if (!driver || diags.has_errors()) {
    render_text(err, diags);
    err << "itasc sim-node: --app " << file << " has errors\n";
    return false;
  }
  const auto* ros = dynamic_cast<const drivers::RosDriver*>(driver.get());
  const runtime::DriverContext& c = engine->driver_context();
  if (ros == nullptr || c.robot < 0) {
    err << "itasc sim-node: --app " << file << ": its driver is " << engine->driver_type()
        << ", not itasc::RosDriver (the simulated robot plays what a RosDriver talks to)\n";
    return false;
  }
  urdf = c.entities[static_cast<std::size_t>(c.robot)].urdf;
  const drivers::RosDriverOptions& o = ros->options();
  options.topics = o;
  options.period = o.period;
  for (const auto& [name, value] : o.initial_positions) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", value);
    sets.emplace_back(name, text);
  }
  return true;
}

int run(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  std::string target, report_path;
  std::vector<std::pair<std::string, std::string>> sets;
  drivers::SimNodeOptions options;
  std::string app_urdf;
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] != "--app") continue;
    if (!from_app(args[i + 1], app_urdf, options, sets, err)) return kModelErrors;
    target = app_urdf;
    break;
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& v) {
      if (i + 1 >= args.size()) return false;
      v = args[++i];
      return true;
    };
    std::string v;
    if (a.rfind("--", 0) != 0) {
      if (!target.empty()) {
        if (!app_urdf.empty()) {
          err << "itasc sim-node: --app names the robot already ('" << a << "')\n";
          return kUsage;
        }
        err << "itasc sim-node: one robot only ('" << target << "' and '" << a << "')\n";
        return kUsage;
      }
      target = a;
    } else if (!value(v)) {
      err << "itasc sim-node: " << a << " takes a value\n\n" << kUsageText;
      return kUsage;
    } else if (a == "--app") {
      // Read before the other options (above).
    } else if (a == "--set") {
      const std::size_t eq = v.find('=');
      if (eq == std::string::npos) {
        err << "itasc sim-node: --set takes JOINT=VALUE, got '" << v << "'\n";
        return kUsage;
      }
      sets.emplace_back(v.substr(0, eq), v.substr(eq + 1));
    } else if (a == "--period") {
      if (!to_number(v, options.period) || !(options.period >= 1e-4 && options.period <= 1.0)) {
        err << "itasc sim-node: --period takes seconds in [0.0001, 1], got '" << v << "'\n";
        return kUsage;
      }
    } else if (a == "--speed") {
      if (!to_number(v, options.speed) || !(options.speed >= 0.01 && options.speed <= 100.0)) {
        err << "itasc sim-node: --speed takes a factor in [0.01, 100], got '" << v << "'\n";
        return kUsage;
      }
    } else if (a == "--command") {
      if (v == "per_joint") {
        options.topics.command = drivers::RosCommandForm::PerJoint;
      } else if (v == "group") {
        options.topics.command = drivers::RosCommandForm::Group;
      } else if (v == "joint_state") {
        options.topics.command = drivers::RosCommandForm::JointState;
      } else {
        err << "itasc sim-node: --command is per_joint, group or joint_state, not '" << v << "'\n";
        return kUsage;
      }
    } else if (a == "--joint-states-topic") {
      options.topics.joint_states_topic = v;
    } else if (a == "--group-joints") {
      options.topics.group_joints = split_list(v);
    } else if (a == "--base") {
      options.topics.base_joints = split_list(v);
    } else if (a == "--base-topic") {
      options.topics.base_command_topic = v;
    } else if (a == "--split" || a == "--shuffle") {
      double n = 0;
      if (!to_number(v, n) || n < 1 || n != static_cast<double>(static_cast<long>(n))) {
        err << "itasc sim-node: " << a << " takes a positive whole number, got '" << v << "'\n";
        return kUsage;
      }
      if (a == "--split") {
        options.split = static_cast<int>(n);
      } else {
        options.shuffle_seed = static_cast<unsigned>(n);
      }
    } else if (a == "--report") {
      report_path = v;
    } else {
      err << "itasc sim-node: unknown option '" << a << "'\n\n" << kUsageText;
      return kUsage;
    }
  }
  if (target.empty()) {
    err << kUsageText;
    return kUsage;
  }
  const std::optional<RobotArgument> arg = resolve_robot_argument(target);
  const std::optional<std::string> path =
      arg ? std::optional<std::string>(arg->urdf) : std::nullopt;
  if (!path) {
    const std::string help = did_you_mean(target, shipped_robot_names());
    err << "itasc sim-node: '" << target << "' is neither a URDF file nor a shipped model"
        << (help.empty() ? "" : " (" + help + ")") << "\n";
    return kUsage;
  }
  Diagnostics diags;
  const auto model = kin::load_urdf_file(*path, diags);
  if (!model) {
    render_text(err, diags);
    return kModelErrors;
  }
  const std::vector<std::string> names = model->q_names();
  for (int i = 0; i < model->nq(); ++i) {
    drivers::SimJoint j;
    j.name = names[static_cast<std::size_t>(i)];
    j.lower = model->lower_limits()[i];
    j.upper = model->upper_limits()[i];
    j.velocity_limit = model->velocity_limits()[i];
    j.q0 = model->initial_configuration()[i];
    options.joints.push_back(j);
  }
  for (const auto& [name, text] : sets) {
    auto it = std::find_if(options.joints.begin(), options.joints.end(),
                           [&](const drivers::SimJoint& j) { return j.name == name; });
    if (it == options.joints.end()) {
      const std::string help = did_you_mean(name, names);
      err << "itasc sim-node: --set: '" << model->name() << "' has no moving joint '" << name << "'"
          << (help.empty() ? "" : " (" + help + ")") << "\n";
      return kUsage;
    }
    if (!to_number(text, it->q0)) {
      err << "itasc sim-node: --set " << name << "= takes a number, got '" << text << "'\n";
      return kUsage;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  drivers::SimNodeReport report;
  std::string error;
  out << "itasc sim-node: " << model->name() << ", " << options.joints.size() << " joints, "
      << options.topics.joint_states_topic << " every " << options.period << " s" << std::endl;
  if (!drivers::run_sim_node(options, g_stop, report, error)) {
    err << "itasc sim-node: " << error << "\n";
    return kModelErrors;
  }
  out << "itasc sim-node: stopped after " << report.published << " joint states, "
      << report.commands << " commands, " << report.position_clamps << " position and "
      << report.velocity_clamps << " velocity clamps\n";
  if (!report_path.empty()) {
    std::ofstream f(report_path);
    f.precision(17);
    f << "{\n  \"robot\": " << '"' << json_escape(model->name()) << '"' << ",\n  \"q\": {";
    for (std::size_t j = 0; j < report.q.size(); ++j)
      f << (j ? ", " : "") << '"' << json_escape(options.joints[j].name) << "\": " << report.q[j];
    f << "},\n  \"published\": " << report.published << ",\n  \"commands\": " << report.commands
      << ",\n  \"position_clamps\": " << report.position_clamps
      << ",\n  \"velocity_clamps\": " << report.velocity_clamps << "\n}\n";
    if (!f) {
      err << "itasc sim-node: cannot write " << report_path << "\n";
      return kModelErrors;
    }
  }
  return kOk;
}

const CommandRegistrar registrar({"sim-node", "a simulated robot on ROS 1 (for itasc::RosDriver)",
                                  kUsageText, run});

}  // namespace
}  // namespace itasc::cli
