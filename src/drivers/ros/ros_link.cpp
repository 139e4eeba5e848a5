// The ROS side of itasc::RosDriver (see include/itasc/drivers/ros.hpp for what it guarantees).
//
// Three threads: the control thread calls read()/write(); roscpp's spinner thread (an
// AsyncSpinner on the driver's own callback queue) receives joint states and events; the
// driver's publishing thread serialises and sends commands and TF. The control thread only
// copies numbers under a mutex and signals, so it allocates nothing.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "ros_common.hpp"
#include "ros_link.hpp"

namespace itasc::drivers {

using Clock = std::chrono::steady_clock;

std::string tf_frame_name(std::string_view prefix, std::string_view frame) {
  std::string out(prefix);
  if (!out.empty()) out += '/';
  for (char c : frame) out += c == '.' ? '/' : c;
  return out;
}

namespace {
constexpr std::size_t kLatencySamples = 1 << 16;
constexpr std::size_t kMaxQueuedEvents = 256;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::nanoseconds(static_cast<long long>(s * 1e9));
}

void to_transform(const Eigen::Isometry3d& pose, geometry_msgs::Transform& t) {
  t.translation.x = pose.translation().x();
  t.translation.y = pose.translation().y();
  t.translation.z = pose.translation().z();
  const Eigen::Quaterniond r(pose.rotation());
  t.rotation.x = r.x();
  t.rotation.y = r.y();
  t.rotation.z = r.z();
  t.rotation.w = r.w();
}
}  // namespace

namespace detail {

struct RosLink::Impl {
  RosDriverOptions opt;
  std::vector<std::string> joints;  // engine order
  std::unordered_map<std::string, int> index;
  std::vector<std::string> frames;
  std::vector<LinkSetup::Root> roots;

  // Which engine joints go out how.
  std::vector<int> per_joint;  // PerJoint: engine indices, one publisher each
  std::vector<int> group;      // Group / JointState: message order -> engine index
  int base[3] = {-1, -1, -1};  // x, y, yaw

  ros::CallbackQueue queue;
  std::unique_ptr<ros::NodeHandle> nh;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::Subscriber joint_states, events_in;
  std::vector<ros::Publisher> joint_pubs;
  ros::Publisher group_pub, base_pub, tf_pub, events_out, transitions_out, state_out, diag_pub;
  std::vector<std::string> tasks;
  std::vector<int> levels;

  // The measurement, shared with the spinner thread.
  std::mutex m;
  std::condition_variable cv;
  std::vector<double> q, qdot;
  std::vector<std::uint8_t> fresh, seen;
  std::vector<Clock::time_point> received;
  std::size_t messages = 0;
  std::vector<std::string> unknown_names;  // names no joint of the scene has (for open's message)
  std::vector<std::string> events;
  bool fault = false;
  char reason[320] = "";
  int fault_index = -1;
  std::atomic<bool> zero_latched{false};
  // SceneElements located from outside (under `m`).
  struct ExternalState {
    LinkSetup::External def;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    bool have = false;
    bool is_static = false;       // from /tf_static only: never ages
    Clock::time_point updated{};  // when its latest fresh pose arrived
  };
  std::vector<ExternalState> ext;
  std::vector<ros::Subscriber> pose_subs;
  ros::Subscriber tf_sub, tf_static_sub;
  std::unique_ptr<tf2::BufferCore> tf_buffer;
  Clock::time_point open_time, last_read;
  Clock::time_point measured_at;  // when the last sample of the last measurement arrived
  bool holding = false;

  // Hand-off to the publishing thread.
  std::mutex pm;
  std::condition_variable pcv;
  std::vector<double> cmd;
  double base_yaw = 0.0;  // the measured yaw of a planar base, for the Twist's frame
  bool cmd_pending = false, zero_pending = false, tf_pending = false, stop = false;
  Clock::time_point cmd_measured_at;
  std::vector<Eigen::Isometry3d> poses;
  Clock::time_point last_tf;
  std::thread publisher;
  DiagnosticsSample diag;  // written by the control thread under `pm`
  bool diag_pending = false;
  Clock::time_point last_diag;
  std::vector<double> latency;  // ring of kLatencySamples
  std::size_t latency_count = 0;

  bool opened = false, closed = false;

  void on_joint_state(const sensor_msgs::JointState::ConstPtr& msg);
  void on_event_in(const std_msgs::String::ConstPtr& msg);
  void set_fault(const char* fmt, const std::string& joint, int j, double value);
  void set_fault_text(int index, const char* fmt, ...) noexcept;
  void on_pose(std::size_t k, const geometry_msgs::PoseStamped::ConstPtr& msg);
  void on_tf(const tf2_msgs::TFMessage::ConstPtr& msg, bool is_static);
  bool check_externals(Clock::time_point now) noexcept;
  void post_zero();
  void publish_loop();
  void publish_diagnostics(const DiagnosticsSample& sample, diagnostic_msgs::DiagnosticArray& msg);
  void send(const std::vector<double>& c, double yaw, std_msgs::Float64& f,
            std_msgs::Float64MultiArray& arr, sensor_msgs::JointState& js,
            geometry_msgs::Twist& tw);
};

RosLink::RosLink(LinkSetup setup) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.opt = std::move(setup.options);
  d.joints = std::move(setup.joints);
  d.frames = std::move(setup.frames);
  d.roots = std::move(setup.roots);
  for (LinkSetup::External& e : setup.externals) d.ext.push_back({std::move(e)});
  d.tasks = std::move(setup.tasks);
  d.levels = std::move(setup.levels);
  d.diag.tasks.resize(d.tasks.size());
  d.diag.levels.resize(d.levels.size());
  for (std::size_t j = 0; j < d.joints.size(); ++j)
    d.index.emplace(d.joints[j], static_cast<int>(j));
  const std::size_t n = d.joints.size();
  d.q.assign(n, 0.0);
  d.qdot.assign(n, 0.0);
  d.fresh.assign(n, 0);
  d.seen.assign(n, 0);
  d.received.assign(n, Clock::time_point{});
  d.cmd.assign(n, 0.0);
  d.poses.assign(d.frames.size(), Eigen::Isometry3d::Identity());
  d.latency.assign(kLatencySamples, 0.0);
  d.events.reserve(kMaxQueuedEvents);
}

RosLink::~RosLink() { close(); }

const RosDriverOptions& RosLink::options() const noexcept { return impl_->opt; }

std::vector<double> RosLink::latencies() const {
  std::lock_guard lock(impl_->pm);
  const std::size_t n = std::min(impl_->latency_count, kLatencySamples);
  return {impl_->latency.begin(), impl_->latency.begin() + static_cast<long>(n)};
}

void RosLink::Impl::set_fault(const char* fmt, const std::string& joint, int j, double value) {
  // Caller holds `m`. The first fault is the one reported; the text lives as long as the driver.
  if (fault) return;
  fault = true;
  fault_index = j;
  std::snprintf(reason, sizeof reason, fmt, joint.c_str(), opt.joint_states_topic.c_str(), value);
  zero_latched = true;
}

void RosLink::Impl::set_fault_text(int index, const char* fmt, ...) noexcept {
  // Caller holds `m`.
  if (fault) return;
  fault = true;
  fault_index = index;
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(reason, sizeof reason, fmt, args);
  va_end(args);
  zero_latched = true;
}

namespace {
Eigen::Isometry3d to_isometry(const geometry_msgs::Point& p, const geometry_msgs::Quaternion& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x, p.y, p.z);
  return T;
}
bool finite(const geometry_msgs::Point& p, const geometry_msgs::Quaternion& q) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(q.x) &&
         std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w) &&
         q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w > 1e-12;
}
std::string strip_slash(const std::string& f) {
  return !f.empty() && f[0] == '/' ? f.substr(1) : f;
}
}  // namespace

void RosLink::Impl::on_pose(std::size_t k, const geometry_msgs::PoseStamped::ConstPtr& msg) {
  const Clock::time_point now = Clock::now();
  const ros::Time stamp = msg->header.stamp;
  const double age = stamp.isZero() ? 0.0 : (ros::Time::now() - stamp).toSec();
  bool faulted = false;
  {
    std::lock_guard lock(m);
    if (fault) return;
    ExternalState& e = ext[k];
    const std::string frame = strip_slash(msg->header.frame_id);
    if (!frame.empty() && frame != strip_slash(opt.world_frame)) {
      set_fault_text(-1, "pose of '%s' (%s) on %s is in frame '%s', not in %s (world_frame)",
                     e.def.entity.c_str(), e.def.path.c_str(), e.def.source.c_str(), frame.c_str(),
                     opt.world_frame.c_str());
    } else if (!finite(msg->pose.position, msg->pose.orientation)) {
      set_fault_text(-1, "pose of '%s' (%s) on %s is not finite (or its quaternion is zero)",
                     e.def.entity.c_str(), e.def.path.c_str(), e.def.source.c_str());
    } else if (age <= opt.pose_timeout) {
      e.pose = to_isometry(msg->pose.position, msg->pose.orientation);
      e.have = true;
      e.updated = now;
    }
    faulted = fault;
  }
  if (faulted) post_zero();
  cv.notify_all();
}

void RosLink::Impl::on_tf(const tf2_msgs::TFMessage::ConstPtr& msg, bool is_static) {
  const Clock::time_point now = Clock::now();
  const ros::Time ros_now = ros::Time::now();
  for (const geometry_msgs::TransformStamped& t : msg->transforms) {
    try {
      tf_buffer->setTransform(t, "tf", is_static);
    } catch (const tf2::TransformException&) {
      // tf2 rejects malformed transforms (no frame names, NaN): not ours to judge here.
    }
  }
  {
    std::lock_guard lock(m);
    if (fault) return;
    for (ExternalState& e : ext) {
      if (!e.def.tf) continue;
      geometry_msgs::TransformStamped w;
      try {
        w = tf_buffer->lookupTransform(strip_slash(opt.world_frame), strip_slash(e.def.source),
                                       ros::Time(0));
      } catch (const tf2::TransformException&) {
        continue;  // not (yet) connected to the world frame: no pose
      }
      // A chain of static transforms has no time (stamp 0): it never ages.
      const bool timeless = w.header.stamp.isZero();
      const double age = timeless ? 0.0 : (ros_now - w.header.stamp).toSec();
      if (age > opt.pose_timeout) continue;
      geometry_msgs::Point p;
      p.x = w.transform.translation.x;
      p.y = w.transform.translation.y;
      p.z = w.transform.translation.z;
      if (!finite(p, w.transform.rotation)) continue;
      e.pose = to_isometry(p, w.transform.rotation);
      e.have = true;
      e.is_static = timeless;
      e.updated = now;
    }
  }
  cv.notify_all();
}

// Caller holds `m`. False (and the fault set) when an External's pose has aged beyond
// pose_timeout.
bool RosLink::Impl::check_externals(Clock::time_point now) noexcept {
  for (std::size_t k = 0; k < ext.size(); ++k) {
    const ExternalState& e = ext[k];
    if (e.is_static) continue;
    const double age = std::chrono::duration<double>(now - e.updated).count();
    if (age <= opt.pose_timeout) continue;
    set_fault_text(static_cast<int>(k),
                   "no pose of '%s' (%s) from %s '%s' for %.3f s (pose_timeout %g s)",
                   e.def.entity.c_str(), e.def.path.c_str(), e.def.tf ? "TF" : "topic",
                   e.def.source.c_str(), age, opt.pose_timeout);
    return false;
  }
  return true;
}

void RosLink::Impl::post_zero() {
  {
    std::lock_guard lock(pm);
    zero_pending = true;
  }
  pcv.notify_one();
}

void RosLink::Impl::on_joint_state(const sensor_msgs::JointState::ConstPtr& msg) {
  const Clock::time_point now = Clock::now();
  const ros::Time stamp = msg->header.stamp;
  const double age = stamp.isZero() ? 0.0 : (ros::Time::now() - stamp).toSec();
  bool faulted = false;
  {
    std::lock_guard lock(m);
    if (fault) return;
    ++messages;
    for (std::size_t i = 0; i < msg->name.size(); ++i) {
      const auto it = index.find(msg->name[i]);
      if (it == index.end()) {
        if (unknown_names.size() < 8 && std::find(unknown_names.begin(), unknown_names.end(),
                                                  msg->name[i]) == unknown_names.end()) {
          unknown_names.push_back(msg->name[i]);
        }
        continue;
      }
      const int j = it->second;
      const auto ju = static_cast<std::size_t>(j);
      if (i >= msg->position.size()) {
        set_fault("joint state of '%s' on %s has no position (%g positions for the names)",
                  msg->name[i], j, static_cast<double>(msg->position.size()));
        break;
      }
      const double p = msg->position[i];
      const double v = i < msg->velocity.size() ? msg->velocity[i] : 0.0;
      if (!std::isfinite(p)) {
        set_fault("joint state of '%s' on %s: position is %g", msg->name[i], j, p);
        break;
      }
      if (!std::isfinite(v)) {
        set_fault("joint state of '%s' on %s: velocity is %g", msg->name[i], j, v);
        break;
      }
      if (age > opt.period * opt.timeout_periods) {
        set_fault("joint state of '%s' on %s is stamped %.3f s in the past", msg->name[i], j, age);
        break;
      }
      q[ju] = p;
      qdot[ju] = v;
      seen[ju] = 1;
      // A sample stamped more than a period ago is kept but does not make the joint fresh:
      // no command goes out on it.
      if (age <= opt.period) {
        fresh[ju] = 1;
        received[ju] = now;
      }
    }
    faulted = fault;
  }
  if (faulted) post_zero();
  cv.notify_all();
}

void RosLink::Impl::on_event_in(const std_msgs::String::ConstPtr& msg) {
  std::lock_guard lock(m);
  if (events.size() < kMaxQueuedEvents) events.push_back(msg->data);
}

bool RosLink::open(double* q0, double* qdot0, std::string& error, std::string& help,
                   std::string& property) {
  Impl& d = *impl_;
  const RosDriverOptions& o = d.opt;
  const std::size_t n = d.joints.size();
  auto fail = [&](std::string prop, std::string msg, std::string h = {}) {
    property = std::move(prop);
    error = std::move(msg);
    help = std::move(h);
    return false;
  };
  // Which joint goes out how.
  for (int k = 0; k < 3 && k < static_cast<int>(o.base_joints.size()); ++k) {
    const auto it = d.index.find(o.base_joints[static_cast<std::size_t>(k)]);
    if (it == d.index.end()) {
      return fail("base_joints", "base joint '" + o.base_joints[static_cast<std::size_t>(k)] +
                                     "' is no joint of the robots");
    }
    d.base[k] = it->second;
  }
  if (!o.base_joints.empty() && (o.base_joints.size() != 3 || o.base_command_topic.empty())) {
    return fail("base_joints",
                "a planar base needs three joints (x, y, yaw) and base_command_topic; got " +
                    std::to_string(o.base_joints.size()) + " joints",
                "e.g. base_joints = {'base_x_joint', 'base_y_joint', 'base_theta_joint'}");
  }
  auto is_base = [&](int j) { return j == d.base[0] || j == d.base[1] || j == d.base[2]; };
  if (o.command == RosCommandForm::PerJoint) {
    for (int j = 0; j < static_cast<int>(n); ++j)
      if (!is_base(j)) d.per_joint.push_back(j);
  } else if (o.group_joints.empty()) {
    for (int j = 0; j < static_cast<int>(n); ++j)
      if (!is_base(j)) d.group.push_back(j);
  } else {
    for (const std::string& name : o.group_joints) {
      const auto it = d.index.find(name);
      if (it == d.index.end()) {
        return fail("group_joints", "'" + name + "' is no joint of the robots");
      }
      d.group.push_back(it->second);
    }
  }

  std::string why;
  if (!join_ros(o.node_name, why))
    return fail("", why, "start a master (`roscore`), or point ROS_MASTER_URI at the robot's");
  d.nh = std::make_unique<ros::NodeHandle>();
  d.nh->setCallbackQueue(&d.queue);
  d.joint_states = d.nh->subscribe(o.joint_states_topic, 64, &Impl::on_joint_state, &d,
                                   ros::TransportHints().tcpNoDelay());
  if (!o.events_in_topic.empty())
    d.events_in = d.nh->subscribe(o.events_in_topic, 64, &Impl::on_event_in, &d);
  bool any_tf = false;
  for (std::size_t k = 0; k < d.ext.size(); ++k) {
    if (d.ext[k].def.tf) {
      any_tf = true;
      continue;
    }
    d.pose_subs.push_back(d.nh->subscribe<geometry_msgs::PoseStamped>(
        d.ext[k].def.source, 8,
        [&d, k](const geometry_msgs::PoseStamped::ConstPtr& msg) { d.on_pose(k, msg); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
  }
  if (any_tf) {
    d.tf_buffer = std::make_unique<tf2::BufferCore>();
    d.tf_sub = d.nh->subscribe<tf2_msgs::TFMessage>(
        "/tf", 100, [&d](const tf2_msgs::TFMessage::ConstPtr& msg) { d.on_tf(msg, false); });
    d.tf_static_sub = d.nh->subscribe<tf2_msgs::TFMessage>(
        "/tf_static", 100, [&d](const tf2_msgs::TFMessage::ConstPtr& msg) { d.on_tf(msg, true); });
  }
  std::vector<std::pair<std::string, ros::Publisher*>> commanded;
  switch (o.command) {
    case RosCommandForm::PerJoint:
      d.joint_pubs.resize(d.per_joint.size());
      for (std::size_t k = 0; k < d.per_joint.size(); ++k) {
        const std::string topic =
            joint_topic(o.joint_command_topic, d.joints[static_cast<std::size_t>(d.per_joint[k])]);
        d.joint_pubs[k] = d.nh->advertise<std_msgs::Float64>(topic, 4);
        commanded.emplace_back(topic, &d.joint_pubs[k]);
      }
      break;
    case RosCommandForm::Group:
      d.group_pub = d.nh->advertise<std_msgs::Float64MultiArray>(o.group_command_topic, 4);
      commanded.emplace_back(o.group_command_topic, &d.group_pub);
      break;
    case RosCommandForm::JointState:
      d.group_pub = d.nh->advertise<sensor_msgs::JointState>(o.group_command_topic, 4);
      commanded.emplace_back(o.group_command_topic, &d.group_pub);
      break;
  }
  if (d.base[0] >= 0) {
    d.base_pub = d.nh->advertise<geometry_msgs::Twist>(o.base_command_topic, 4);
    commanded.emplace_back(o.base_command_topic, &d.base_pub);
  }
  if (o.tf) d.tf_pub = d.nh->advertise<tf2_msgs::TFMessage>("/tf", 16);
  if (!o.events_out_topic.empty())
    d.events_out = d.nh->advertise<std_msgs::String>(o.events_out_topic, 64);
  if (!o.transitions_topic.empty())
    d.transitions_out = d.nh->advertise<std_msgs::String>(o.transitions_topic, 64);
  if (!o.state_topic.empty())
    d.state_out = d.nh->advertise<std_msgs::String>(o.state_topic, 1, /*latch=*/true);
  if (!o.diagnostics_topic.empty())
    d.diag_pub = d.nh->advertise<diagnostic_msgs::DiagnosticArray>(o.diagnostics_topic, 4);
  d.spinner = std::make_unique<ros::AsyncSpinner>(1, &d.queue);
  d.spinner->start();
  d.publisher = std::thread([&d] { d.publish_loop(); });
  d.opened = true;  // from here on close() has threads to stop

  // The robot: every joint seen once, and someone listening to every command topic.
  const Clock::time_point deadline = Clock::now() + seconds(o.connect_timeout);
  {
    std::unique_lock lock(d.m);
    d.cv.wait_until(lock, deadline, [&] {
      return d.fault ||
             std::all_of(d.seen.begin(), d.seen.end(), [](std::uint8_t s) { return s != 0; });
    });
    if (d.fault) return fail("", d.reason);
    std::vector<std::string> missing;
    for (std::size_t j = 0; j < n; ++j)
      if (!d.seen[j]) missing.push_back(d.joints[j]);
    if (!missing.empty()) {
      std::ostringstream msg, help;
      char secs[32];
      std::snprintf(secs, sizeof secs, "%g", o.connect_timeout);
      if (d.messages == 0) {
        msg << "no sensor_msgs/JointState arrived on " << o.joint_states_topic << " within " << secs
            << " s (connect_timeout)";
        help << "is the robot publishing? `rostopic info " << o.joint_states_topic
             << "` lists the publishers; the topic is the joint_states_topic property";
      } else {
        msg << missing.size() << " of " << n << " joints missing from " << o.joint_states_topic
            << " (" << d.messages << " messages in " << secs << " s):";
        for (std::size_t k = 0; k < missing.size() && k < 6; ++k) msg << " '" << missing[k] << "'";
        if (missing.size() > 6) msg << " ...";
        help << "the messages name the joints as the URDF does; they named";
        if (d.unknown_names.empty()) help << " only joints of the scene";
        for (const std::string& u : d.unknown_names) help << " '" << u << "'";
      }
      return fail("", msg.str(), help.str());
    }
    // Every SceneElement located from outside has a pose.
    d.cv.wait_until(lock, deadline, [&] {
      return d.fault || std::all_of(d.ext.begin(), d.ext.end(),
                                    [](const Impl::ExternalState& e) { return e.have; });
    });
    if (d.fault) return fail("", d.reason);
    for (const Impl::ExternalState& e : d.ext) {
      if (e.have) continue;
      char secs[32];
      std::snprintf(secs, sizeof secs, "%g", o.connect_timeout);
      if (e.def.tf) {
        return fail("",
                    "no pose of '" + e.def.entity + "' (" + e.def.path + ") from TF: '" +
                        e.def.source + "' is not connected to '" + o.world_frame + "' within " +
                        secs + " s (connect_timeout)",
                    "is it broadcast? `rosrun tf tf_echo " + o.world_frame + " " + e.def.source +
                        "` shows the transform itasc looks up (world_frame to the External's tf)");
      }
      return fail("",
                  "no pose of '" + e.def.entity + "' (" + e.def.path + ") arrived on " +
                      e.def.source + " within " + secs + " s (connect_timeout)",
                  "is anyone publishing geometry_msgs/PoseStamped there? `rostopic info " +
                      e.def.source + "` lists the publishers");
    }
  }
  // Without a subscriber the first commands would be lost (and the robot would not move).
  for (const auto& [topic, pub] : commanded) {
    while (pub->getNumSubscribers() == 0 && Clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (pub->getNumSubscribers() == 0) {
      return fail("", "nobody subscribes to the velocity command topic " + topic,
                  "is the robot's velocity controller running? the command property says how "
                  "commands go out (per_joint, group or joint_state)");
    }
  }
  std::lock_guard lock(d.m);
  std::copy(d.q.begin(), d.q.end(), q0);
  std::copy(d.qdot.begin(), d.qdot.end(), qdot0);
  std::fill(d.fresh.begin(), d.fresh.end(), 0);
  d.open_time = d.last_read = d.measured_at = Clock::now();
  return true;
}

LinkStatus RosLink::read(double* q_out, double* qdot_out, double& time, Eigen::Isometry3d* poses,
                         std::uint8_t* valid) noexcept {
  Impl& d = *impl_;
  if (!d.opened || d.closed) return {LinkCode::NotOpen, "RosDriver::read before open()"};
  const auto period = seconds(d.opt.period);
  const Clock::time_point hold_at = d.last_read + 2 * period;
  const Clock::time_point fail_at = d.last_read + d.opt.timeout_periods * period;
  std::unique_lock lock(d.m);
  for (;;) {
    if (d.fault) return {LinkCode::Failed, d.reason, d.fault_index};
    if (std::all_of(d.fresh.begin(), d.fresh.end(), [](std::uint8_t f) { return f != 0; })) break;
    const Clock::time_point now = Clock::now();
    if (now >= fail_at) {
      // The joint heard from least recently is the one named.
      std::size_t worst = 0;
      for (std::size_t j = 0; j < d.joints.size(); ++j)
        if (!d.fresh[j] && (d.fresh[worst] || d.received[j] < d.received[worst])) worst = j;
      const double silent = std::chrono::duration<double>(now - d.received[worst]).count();
      d.set_fault("no joint state for '%s' on %s for %.3f s", d.joints[worst],
                  static_cast<int>(worst), silent);
      lock.unlock();
      d.post_zero();
      return {LinkCode::Failed, d.reason, d.fault_index};
    }
    if (now >= hold_at && !d.holding) {
      // A period missed: the robot stops instead of running on the last command.
      d.holding = true;
      lock.unlock();
      d.post_zero();
      lock.lock();
      continue;
    }
    d.cv.wait_until(lock, d.holding ? fail_at : hold_at);
  }
  if (!d.ext.empty() && !d.check_externals(Clock::now())) {
    lock.unlock();
    d.post_zero();
    return {LinkCode::Failed, d.reason, d.fault_index};
  }
  for (std::size_t k = 0; k < d.ext.size() && poses != nullptr && valid != nullptr; ++k) {
    poses[k] = d.ext[k].pose;
    valid[k] = d.ext[k].have ? 1 : 0;
  }
  std::copy(d.q.begin(), d.q.end(), q_out);
  std::copy(d.qdot.begin(), d.qdot.end(), qdot_out);
  if (d.base[2] >= 0) {
    std::lock_guard plock(d.pm);
    d.base_yaw = d.q[static_cast<std::size_t>(d.base[2])];
  }
  d.measured_at = *std::max_element(d.received.begin(), d.received.end());
  std::fill(d.fresh.begin(), d.fresh.end(), 0);
  d.holding = false;
  d.last_read = Clock::now();
  time = std::chrono::duration<double>(d.last_read - d.open_time).count();
  return {LinkCode::Ok, ""};
}

LinkStatus RosLink::write(const double* qdot, std::size_t n, const Eigen::Isometry3d* frames,
                          std::size_t n_frames) noexcept {
  Impl& d = *impl_;
  if (!d.opened || d.closed) return {LinkCode::NotOpen, "RosDriver::write before open()"};
  if (n != d.joints.size())
    return {LinkCode::WrongSize, "command.qdot not sized by Engine::make_command()"};
  int bad = -1;
  for (std::size_t j = 0; j < n && bad < 0; ++j)
    if (!std::isfinite(qdot[j])) bad = static_cast<int>(j);
  const Clock::time_point now = Clock::now();
  {
    std::lock_guard lock(d.pm);
    if (d.zero_latched || bad >= 0) {
      d.zero_pending = true;
    } else {
      std::copy(qdot, qdot + n, d.cmd.begin());
      d.cmd_pending = true;
      d.cmd_measured_at = d.measured_at;
    }
    if (d.opt.tf && frames != nullptr && n_frames == d.poses.size() &&
        now - d.last_tf >= seconds(d.opt.tf_period)) {
      std::copy(frames, frames + n_frames, d.poses.begin());
      d.tf_pending = true;
      d.last_tf = now;
    }
  }
  d.pcv.notify_one();
  if (bad >= 0)
    return {LinkCode::NotFinite, "command.qdot holds NaN or infinity: zero velocities sent", bad};
  return {LinkCode::Ok, ""};
}

void RosLink::Impl::send(const std::vector<double>& c, double yaw, std_msgs::Float64& f,
                         std_msgs::Float64MultiArray& arr, sensor_msgs::JointState& js,
                         geometry_msgs::Twist& tw) {
  switch (opt.command) {
    case RosCommandForm::PerJoint:
      for (std::size_t k = 0; k < per_joint.size(); ++k) {
        f.data = c[static_cast<std::size_t>(per_joint[k])];
        joint_pubs[k].publish(f);
      }
      break;
    case RosCommandForm::Group:
      for (std::size_t k = 0; k < group.size(); ++k)
        arr.data[k] = c[static_cast<std::size_t>(group[k])];
      group_pub.publish(arr);
      break;
    case RosCommandForm::JointState:
      js.header.stamp = ros::Time::now();
      for (std::size_t k = 0; k < group.size(); ++k)
        js.velocity[k] = c[static_cast<std::size_t>(group[k])];
      group_pub.publish(js);
      break;
  }
  if (base[0] >= 0) {
    // The base joints move along the world axes; cmd_vel is in the base frame.
    const double vx = c[static_cast<std::size_t>(base[0])];
    const double vy = c[static_cast<std::size_t>(base[1])];
    tw.linear.x = std::cos(yaw) * vx + std::sin(yaw) * vy;
    tw.linear.y = -std::sin(yaw) * vx + std::cos(yaw) * vy;
    tw.angular.z = c[static_cast<std::size_t>(base[2])];
    base_pub.publish(tw);
  }
}

void RosLink::Impl::publish_loop() {
  std::vector<double> c(joints.size(), 0.0);
  std::vector<Eigen::Isometry3d> p(frames.size());
  std_msgs::Float64 f;
  std_msgs::Float64MultiArray arr;
  arr.data.assign(group.size(), 0.0);
  sensor_msgs::JointState js;
  for (int j : group) js.name.push_back(joints[static_cast<std::size_t>(j)]);
  js.velocity.assign(group.size(), 0.0);
  geometry_msgs::Twist tw;
  tf2_msgs::TFMessage tfm;
  tfm.transforms.resize(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    tfm.transforms[i].header.frame_id = opt.world_frame;
    tfm.transforms[i].child_frame_id = tf_frame_name(opt.tf_prefix, frames[i]);
  }
  for (const LinkSetup::Root& r : roots) {
    geometry_msgs::TransformStamped t;
    t.header.frame_id = opt.world_frame;
    t.child_frame_id = r.link;
    to_transform(r.pose, t.transform);
    tfm.transforms.push_back(t);
  }
  DiagnosticsSample sample = diag;  // sized as `diag`: copies into it allocate nothing
  diagnostic_msgs::DiagnosticArray diag_msg;
  for (;;) {
    bool zero = false, command = false, tf = false, last = false, diagnostics = false;
    double yaw = 0.0;
    Clock::time_point measured{};
    {
      std::unique_lock lock(pm);
      pcv.wait(lock,
               [&] { return stop || cmd_pending || zero_pending || tf_pending || diag_pending; });
      zero = zero_pending;
      command = cmd_pending && !zero;
      if (command) c = cmd;
      yaw = base_yaw;
      measured = cmd_measured_at;
      if (tf_pending) p = poses;
      tf = tf_pending;
      diagnostics = diag_pending;
      if (diagnostics) sample = diag;
      last = stop;
      zero_pending = cmd_pending = tf_pending = diag_pending = false;
    }
    if (zero) std::fill(c.begin(), c.end(), 0.0);
    if (zero || command) {
      send(c, yaw, f, arr, js, tw);
      if (command) {
        const double dt = std::chrono::duration<double>(Clock::now() - measured).count();
        std::lock_guard lock(pm);
        latency[latency_count % kLatencySamples] = dt;
        ++latency_count;
      }
    }
    if (tf && tf_pub) {
      const ros::Time now = ros::Time::now();
      for (std::size_t i = 0; i < p.size(); ++i) to_transform(p[i], tfm.transforms[i].transform);
      for (auto& t : tfm.transforms) t.header.stamp = now;
      tf_pub.publish(tfm);
    }
    if (diagnostics && diag_pub) publish_diagnostics(sample, diag_msg);
    if (last) return;
  }
}

void RosLink::external_poses(Eigen::Isometry3d* poses, std::uint8_t* valid) const {
  std::lock_guard lock(impl_->m);
  for (std::size_t k = 0; k < impl_->ext.size(); ++k) {
    poses[k] = impl_->ext[k].pose;
    valid[k] = impl_->ext[k].have ? 1 : 0;
  }
}

DiagnosticsSample* RosLink::begin_diagnostics() noexcept {
  Impl& d = *impl_;
  if (!d.opened || d.closed || !d.diag_pub) return nullptr;
  const Clock::time_point now = Clock::now();
  if (now - d.last_diag < seconds(d.opt.diagnostics_period)) return nullptr;
  d.pm.lock();
  d.last_diag = now;
  return &d.diag;
}

void RosLink::commit_diagnostics() noexcept {
  Impl& d = *impl_;
  d.diag_pending = true;
  d.pm.unlock();
  d.pcv.notify_one();
}

namespace {
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
diagnostic_msgs::KeyValue key_value(std::string key, std::string value) {
  diagnostic_msgs::KeyValue kv;
  kv.key = std::move(key);
  kv.value = std::move(value);
  return kv;
}
}  // namespace

// One DiagnosticStatus per task ("itasc: task <name>") and per solver level ("itasc: solver level
// <k> (priority <p>)"), each with its numbers as KeyValues; a level whose solve did not succeed
// is WARN with the solver's status as its message.
void RosLink::Impl::publish_diagnostics(const DiagnosticsSample& s,
                                        diagnostic_msgs::DiagnosticArray& msg) {
  msg.header.stamp = ros::Time::now();
  msg.status.clear();
  for (std::size_t i = 0; i < s.n_tasks && i < tasks.size(); ++i) {
    const DiagnosticsSample::Task& t = s.tasks[i];
    diagnostic_msgs::DiagnosticStatus st;
    st.level = diagnostic_msgs::DiagnosticStatus::OK;
    st.name = "itasc: task " + tasks[i];
    st.hardware_id = opt.node_name;
    st.message = !t.enabled ? "disabled"
                 : t.feature_space
                     ? "position error " + number(t.position_error) + " m, orientation error " +
                           number(t.orientation_error) + " rad"
                     : "largest joint error " + number(t.position_error);
    std::string errors;
    for (std::size_t k = 0; k < t.n_error; ++k) errors += (k ? " " : "") + number(t.errors[k]);
    st.values = {key_value("enabled", t.enabled ? "true" : "false"),
                 key_value("priority", std::to_string(t.priority)),
                 key_value("weight", number(t.weight)),
                 key_value("position_error", number(t.position_error)),
                 key_value("orientation_error", number(t.orientation_error)),
                 key_value("distance", number(t.distance)),
                 key_value("angle", number(t.angle)),
                 key_value("error", errors),
                 key_value("time", number(s.time))};
    msg.status.push_back(std::move(st));
  }
  for (std::size_t k = 0; k < s.n_levels && k < levels.size(); ++k) {
    const DiagnosticsSample::Level& l = s.levels[k];
    diagnostic_msgs::DiagnosticStatus st;
    st.level =
        l.ok ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::WARN;
    st.name = "itasc: solver level " + std::to_string(k + 1) + " (priority " +
              std::to_string(levels[k]) + ")";
    st.hardware_id = opt.node_name;
    st.message = std::string(l.status);
    st.values = {key_value("solver", std::string(s.solver)),
                 key_value("status", std::string(l.status)),
                 key_value("residual_norm", number(l.residual_norm)),
                 key_value("residual_norm_before", number(l.residual_norm_before)),
                 key_value("dof_available", std::to_string(l.dof_available)),
                 key_value("damping", number(l.damping)),
                 key_value("iterations", std::to_string(l.iterations)),
                 key_value("time", number(s.time))};
    msg.status.push_back(std::move(st));
  }
  diag_pub.publish(msg);
}

void RosLink::take_events(std::vector<std::string>& out) {
  std::lock_guard lock(impl_->m);
  for (std::string& e : impl_->events) out.push_back(std::move(e));
  impl_->events.clear();
}

void RosLink::publish_text(const std::string& text, Text topic) {
  Impl& d = *impl_;
  if (!d.opened || d.closed) return;
  ros::Publisher& p = topic == Text::Event        ? d.events_out
                      : topic == Text::Transition ? d.transitions_out
                                                  : d.state_out;
  if (!p) return;
  std_msgs::String s;
  s.data = text;
  p.publish(s);
}

void RosLink::close() noexcept {
  Impl& d = *impl_;
  if (!d.opened || d.closed) return;
  d.closed = true;
  {
    std::lock_guard lock(d.pm);
    d.zero_pending = true;  // the robot stops: the last message on every command topic is zero
    d.stop = true;
  }
  d.pcv.notify_one();
  if (d.publisher.joinable()) d.publisher.join();
  // roscpp writes queued messages from its own poll thread: give it the moment it needs to send
  // the stop before the publishers go away.
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  if (d.spinner) d.spinner->stop();
  d.joint_states.shutdown();
  d.events_in.shutdown();
  for (ros::Subscriber& sub : d.pose_subs) sub.shutdown();
  d.tf_sub.shutdown();
  d.tf_static_sub.shutdown();
  for (ros::Publisher& p : d.joint_pubs) p.shutdown();
  d.group_pub.shutdown();
  d.base_pub.shutdown();
  d.tf_pub.shutdown();
  d.events_out.shutdown();
  d.transitions_out.shutdown();
  d.state_out.shutdown();
  d.diag_pub.shutdown();
  d.nh.reset();
}

}  // namespace detail
}  // namespace itasc::drivers
