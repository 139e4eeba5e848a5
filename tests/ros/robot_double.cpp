// A scripted ROS robot for the driver tests (a second process, so everything crosses real
// loopback TCP): publishes sensor_msgs/JointState for the joints it is given, integrates the
// velocity commands it receives, injects one fault on request, and at SIGTERM writes what it
// received to a record file:
//   cmd <t> <topic> <values...>        t: seconds since the fault began (negative before)
//   tf <child_frame> <parent> x y z qx qy qz qw
//   event <text>
// Usage: robot_double --joints a,b,c --q0 0.1,0.2,0.3 --period 0.01 [--split 2] [--reverse]
//        [--command per_joint|group|joint_state] [--base x,y,yaw --base-topic /cmd_vel]
//        [--fault none|silence|nan|drop|stale] [--fault-joint b] [--fault-after 20]
// The fault begins --fault-after periods after the first command arrived (so a slow start
// of the driver under test does not matter).
//        [--event e_start [--event-after S]] --record FILE
//   transition <text>, state <text>    what itasc published on /itasc/transitions, /itasc/state
//        [--pose x,y,z,qx,qy,qz,qw --pose-topic T | --pose-tf PARENT,CHILD [--pose-frame F]
//         [--pose-for S]]  publishes that pose every 20 ms (geometry_msgs/PoseStamped on T in
//         frame F, default world; or on /tf) until S seconds after itasc's first /tf message
//         (default: until stopped)
//   diag <level>\t<name>\t<message>\t<key>=<value>\t...   each status on /diagnostics
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <signal.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> a{{"--period", "0.01"},
                                       {"--split", "1"},
                                       {"--command", "per_joint"},
                                       {"--fault", "none"},
                                       {"--fault-after", "1000000000"}};
  bool reverse = false;
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    if (k == "--reverse") {
      reverse = true;
    } else if (i + 1 < argc) {
      a[k] = argv[++i];
    }
  }
  const std::vector<std::string> joints = split(a["--joints"]);
  std::vector<double> q;
  for (const std::string& v : split(a["--q0"])) q.push_back(std::stod(v));
  q.resize(joints.size(), 0.0);
  const double period = std::stod(a["--period"]);
  const std::string fault = a["--fault"];
  const long fault_after = std::stol(a["--fault-after"]);
  const std::string fault_joint = a["--fault-joint"];
  const std::vector<std::string> base = split(a["--base"]);

  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  ros::init(argc, argv, "robot_double",
            ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
  ros::NodeHandle nh;

  std::mutex m;
  std::map<std::string, double> cmd;
  std::vector<std::string> record;
  std::atomic<bool> faulted{false};
  std::atomic<bool> commanded{false};
  auto t0 = std::chrono::steady_clock::now();
  auto t_fault = std::chrono::steady_clock::time_point::max();
  auto stamp = [&] {
    const auto now = std::chrono::steady_clock::now();
    if (t_fault == std::chrono::steady_clock::time_point::max())
      return -std::chrono::duration<double>(now - t0).count() - 1e-9;
    return std::chrono::duration<double>(now - t_fault).count();
  };
  auto log = [&](const std::string& topic, const std::vector<double>& values) {
    commanded = true;
    std::ostringstream line;
    line.precision(17);
    line << "cmd " << stamp() << ' ' << topic;
    for (double v : values) line << ' ' << v;
    record.push_back(line.str());
  };

  std::vector<ros::Subscriber> subs;
  const std::string form = a["--command"];
  if (form == "per_joint") {
    for (const std::string& j : joints) {
      if (std::find(base.begin(), base.end(), j) != base.end()) continue;
      const std::string topic = "/" + j + "_velocity_controller/command";
      subs.push_back(nh.subscribe<std_msgs::Float64>(
          topic, 100, [&, j, topic](const std_msgs::Float64::ConstPtr& msg) {
            std::lock_guard<std::mutex> lock(m);
            cmd[j] = msg->data;
            log(topic, {msg->data});
          }));
    }
  } else if (form == "group") {
    const std::string topic = "/joint_group_velocity_controller/command";
    subs.push_back(nh.subscribe<std_msgs::Float64MultiArray>(
        topic, 100, [&, topic](const std_msgs::Float64MultiArray::ConstPtr& msg) {
          std::lock_guard<std::mutex> lock(m);
          log(topic, msg->data);
        }));
  } else {
    const std::string topic = "/joint_group_velocity_controller/command";
    subs.push_back(nh.subscribe<sensor_msgs::JointState>(
        topic, 100, [&, topic](const sensor_msgs::JointState::ConstPtr& msg) {
          std::lock_guard<std::mutex> lock(m);
          std::ostringstream names;
          for (const std::string& n : msg->name) names << n << ';';
          log(topic + " " + names.str(), msg->velocity);
        }));
  }
  if (!a["--base-topic"].empty()) {
    const std::string topic = a["--base-topic"];
    subs.push_back(nh.subscribe<geometry_msgs::Twist>(
        topic, 100, [&, topic](const geometry_msgs::Twist::ConstPtr& msg) {
          std::lock_guard<std::mutex> lock(m);
          log(topic, {msg->linear.x, msg->linear.y, msg->linear.z, msg->angular.x, msg->angular.y,
                      msg->angular.z});
        }));
  }
  std::atomic<bool> itasc_tf{false};
  subs.push_back(
      nh.subscribe<tf2_msgs::TFMessage>("/tf", 100, [&](const tf2_msgs::TFMessage::ConstPtr& msg) {
        std::lock_guard<std::mutex> lock(m);
        for (const auto& t : msg->transforms)
          if (t.child_frame_id.rfind("itasc/", 0) == 0) itasc_tf = true;
        for (const auto& t : msg->transforms) {
          std::ostringstream line;
          line.precision(17);
          const auto& p = t.transform.translation;
          const auto& r = t.transform.rotation;
          line << "tf " << t.child_frame_id << ' ' << t.header.frame_id << ' ' << p.x << ' ' << p.y
               << ' ' << p.z << ' ' << r.x << ' ' << r.y << ' ' << r.z << ' ' << r.w;
          record.push_back(line.str());
        }
      }));
  subs.push_back(nh.subscribe<std_msgs::String>("/itasc/common_events_out", 100,
                                                [&](const std_msgs::String::ConstPtr& msg) {
                                                  std::lock_guard<std::mutex> lock(m);
                                                  record.push_back("event " + msg->data);
                                                }));
  subs.push_back(nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
        std::lock_guard<std::mutex> lock(m);
        for (const auto& st : msg->status) {
          std::ostringstream line;
          line << "diag " << static_cast<int>(st.level) << '\t' << st.name << '\t' << st.message;
          for (const auto& kv : st.values) line << '\t' << kv.key << '=' << kv.value;
          record.push_back(line.str());
        }
      }));
  for (const char* kind : {"transition", "state"}) {
    subs.push_back(nh.subscribe<std_msgs::String>(
        std::string("/itasc/") + (kind[0] == 't' ? "transitions" : "state"), 100,
        [&, kind](const std_msgs::String::ConstPtr& msg) {
          std::lock_guard<std::mutex> lock(m);
          record.push_back(std::string(kind) + " " + msg->data);
        }));
  }
  ros::Publisher events =
      nh.advertise<std_msgs::String>("/itasc/common_events_in", 10, /*latch=*/true);
  const double event_after = a["--event-after"].empty() ? 0.0 : std::stod(a["--event-after"]);
  bool event_sent = false;
  auto send_event = [&] {
    if (event_sent || a["--event"].empty()) return;
    std_msgs::String s;
    s.data = a["--event"];
    events.publish(s);
    event_sent = true;
  };
  if (event_after <= 0.0) send_event();
  ros::Publisher pub = nh.advertise<sensor_msgs::JointState>("/joint_states", 100);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  // A tracker: one pose, as PoseStamped or on /tf.
  std::vector<double> pose;
  for (const std::string& v : split(a["--pose"])) pose.push_back(std::stod(v));
  const std::vector<std::string> pose_tf = split(a["--pose-tf"]);
  const double pose_for = a["--pose-for"].empty() ? 1e9 : std::stod(a["--pose-for"]);
  ros::Publisher pose_pub;
  if (pose.size() == 7 && !a["--pose-topic"].empty())
    pose_pub = nh.advertise<geometry_msgs::PoseStamped>(a["--pose-topic"], 10);
  ros::Publisher tf_pub;
  if (pose.size() == 7 && pose_tf.size() == 2)
    tf_pub = nh.advertise<tf2_msgs::TFMessage>("/tf", 10);
  std::thread tracker([&] {
    if (!pose_pub && !tf_pub) return;
    auto until = std::chrono::steady_clock::time_point::max();
    while (!g_stop && std::chrono::steady_clock::now() < until) {
      if (itasc_tf && until == std::chrono::steady_clock::time_point::max() && pose_for < 1e9) {
        until = std::chrono::steady_clock::now() +
                std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(pose_for));
      }
      if (pose_pub) {
        geometry_msgs::PoseStamped p;
        p.header.stamp = ros::Time::now();
        p.header.frame_id = a["--pose-frame"].empty() ? "world" : a["--pose-frame"];
        p.pose.position.x = pose[0];
        p.pose.position.y = pose[1];
        p.pose.position.z = pose[2];
        p.pose.orientation.x = pose[3];
        p.pose.orientation.y = pose[4];
        p.pose.orientation.z = pose[5];
        p.pose.orientation.w = pose[6];
        pose_pub.publish(p);
      }
      if (tf_pub) {
        tf2_msgs::TFMessage m;
        geometry_msgs::TransformStamped t;
        t.header.stamp = ros::Time::now();
        t.header.frame_id = pose_tf[0];
        t.child_frame_id = pose_tf[1];
        t.transform.translation.x = pose[0];
        t.transform.translation.y = pose[1];
        t.transform.translation.z = pose[2];
        t.transform.rotation.x = pose[3];
        t.transform.rotation.y = pose[4];
        t.transform.rotation.z = pose[5];
        t.transform.rotation.w = pose[6];
        m.transforms.push_back(t);
        tf_pub.publish(m);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });

  const std::size_t parts =
      std::max<std::size_t>(1, std::min<std::size_t>(std::stoul(a["--split"]), joints.size()));
  const auto dt = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(period));
  auto next = std::chrono::steady_clock::now();
  for (long step = 0; !g_stop;) {
    if (!event_sent &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= event_after)
      send_event();
    if (commanded) ++step;
    if (step == fault_after && !faulted) {
      std::lock_guard<std::mutex> lock(m);
      t_fault = std::chrono::steady_clock::now();
      faulted = true;
    }
    {
      std::lock_guard<std::mutex> lock(m);
      for (std::size_t j = 0; j < joints.size(); ++j) q[j] += cmd[joints[j]] * period;
    }
    const bool in_fault = faulted.load();
    if (!(in_fault && fault == "silence")) {
      const ros::Time now = ros::Time::now();
      for (std::size_t p = 0; p < parts; ++p) {
        sensor_msgs::JointState js;
        js.header.stamp = in_fault && fault == "stale" ? now - ros::Duration(5.0) : now;
        for (std::size_t k = 0; k < joints.size(); ++k) {
          const std::size_t j = reverse ? joints.size() - 1 - k : k;
          if (k * parts / joints.size() != p) continue;
          if (in_fault && fault == "drop" && joints[j] == fault_joint) continue;
          js.name.push_back(joints[j]);
          const bool nan = in_fault && fault == "nan" && joints[j] == fault_joint;
          js.position.push_back(nan ? std::numeric_limits<double>::quiet_NaN() : q[j]);
          js.velocity.push_back(0.0);
        }
        if (!js.name.empty()) pub.publish(js);
      }
    }
    next += dt;
    std::this_thread::sleep_until(next);
  }
  tracker.join();
  spinner.stop();
  std::ofstream out(a["--record"]);
  std::lock_guard<std::mutex> lock(m);
  for (const std::string& line : record) out << line << '\n';
  std::ostringstream final_q;
  final_q.precision(17);
  final_q << "q";
  for (double v : q) final_q << ' ' << v;
  out << final_q.str() << '\n';
  return 0;
}
