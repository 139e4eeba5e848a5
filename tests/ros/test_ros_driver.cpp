// itasc::RosDriver against a real ROS master and a robot in a second process
// (tests/ros/robot_double.cpp): joint states mapped by name, the three command forms and the
// planar base, the faults that stop the robot, events both ways, TF, and no allocation on the
// control thread.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <random>
#include <regex>
#include <thread>

#include "alloc_counter.hpp"
#include "itasc/drivers/ros.hpp"
#include "itasc/load.hpp"
#include "itasc/runtime/engine.hpp"
#include "robot_double_client.hpp"
#include "ros_harness.hpp"
#include "support.hpp"

namespace itasc::drivers {
namespace {

using itasc::testing::RobotDouble;
using itasc::testing::RobotRecord;
using itasc::testing::RosMaster;
using runtime::StatusCode;

constexpr double kPeriod = 0.01;

// One master per test process (roscpp joins one master per process, at its first use); ctest
// runs every test in a process of its own.
class MasterEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    master = std::make_unique<RosMaster>();
    if (!master->start(error)) master.reset();
  }
  void TearDown() override { master.reset(); }
  std::unique_ptr<RosMaster> master;
  std::string error;
};
MasterEnvironment* const g_master =
    static_cast<MasterEnvironment*>(::testing::AddGlobalTestEnvironment(new MasterEnvironment));

class RosDriverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    master_ = g_master->master.get();
    ASSERT_NE(master_, nullptr) << g_master->error;
  }

  static runtime::DriverContext context(std::vector<std::string> joints) {
    runtime::DriverContext c;
    c.name = "robot_driver";
    c.path = "app.drivers[1]";
    c.period = kPeriod;
    c.joint_names = std::move(joints);
    return c;
  }
  static runtime::Measured measured(std::size_t n) {
    runtime::Measured m;
    m.q.assign(n, 0.0);
    m.qdot.assign(n, 0.0);
    return m;
  }
  static RosDriverOptions options() {
    RosDriverOptions o;
    o.period = kPeriod;
    o.connect_timeout = 10.0;
    o.timeout_periods = 20;
    return o;
  }
  bool start_robot(RobotDouble& robot, std::vector<std::string> args) {
    return robot.start(args, master_->dir());
  }

  RosMaster* master_ = nullptr;
};

std::string render(const std::vector<RobotRecord::Cmd>& cmds) {
  std::string s;
  for (const auto& c : cmds) {
    s += c.topic + " t=" + std::to_string(c.t) + ":";
    for (double v : c.values) s += " " + std::to_string(v);
    s += "\n";
  }
  return s;
}

std::string render(const Diagnostics& d) {
  std::string s;
  for (const Diagnostic& x : d.items())
    s += x.path + ": " + x.message + " | help: " + x.help + "\n";
  return s;
}

TEST_F(RosDriverTest, MapsSplitJointStatesByNameAndSendsOneFloat64PerJoint) {
  RobotDouble robot;
  // The robot publishes a, b, c in reverse order over two messages; the engine's order is c, a, b.
  ASSERT_TRUE(start_robot(robot, {"--joints", "a,b,c", "--q0", "0.1,0.2,0.3", "--split", "2",
                                  "--reverse", "--period", "0.01"}));
  RosDriver driver(options(), context({"c", "a", "b"}));
  runtime::Measured m = measured(3);
  Diagnostics diags;
  ASSERT_TRUE(driver.open(m, diags)) << render(diags);
  EXPECT_EQ(m.q, (std::vector<double>{0.3, 0.1, 0.2}));

  runtime::Command cmd;
  cmd.qdot = {0.5, -0.25, 1.0};
  const int cycles = 30;
  for (int k = 0; k < cycles; ++k) {
    const runtime::Status r = driver.read(m);
    ASSERT_EQ(r.code, StatusCode::Ok) << r.reason;
    ASSERT_EQ(driver.write(cmd, {}).code, StatusCode::Ok);
  }
  driver.close();
  const RobotRecord rec = robot.stop();

  // What the robot heard: the commanded value on each joint's own topic, and zero last.
  const std::pair<const char*, double> expected[] = {{"/c_velocity_controller/command", 0.5},
                                                     {"/a_velocity_controller/command", -0.25},
                                                     {"/b_velocity_controller/command", 1.0}};
  for (const auto& [topic, value] : expected) {
    const auto got = rec.on(topic);
    ASSERT_FALSE(got.empty()) << topic;
    // The commands as written. The publishing thread sends the latest command: two written
    // before it woke go out as one; and a zero may come between when the machine is slow (the
    // driver stops the robot when a period goes by without a measurement).
    int written = 0;
    for (const auto& c : got) {
      if (c.values[0] != 0.0) {
        EXPECT_EQ(c.values[0], value) << topic;
        ++written;
      }
    }
    EXPECT_GE(written, cycles / 4) << topic;
    EXPECT_LE(written, cycles) << topic;
    EXPECT_EQ(got.back().values[0], 0.0) << topic << ": close() stops the robot";
  }
  // And the robot moved the way it was told (one step per period between measurements).
  ASSERT_EQ(rec.q.size(), 3u);
  EXPECT_LT(m.q[1], 0.1 - 0.25 * kPeriod * (cycles - 12));
  EXPECT_GT(m.q[0], 0.3 + 0.5 * kPeriod * (cycles - 12));
  EXPECT_NEAR(m.q[0] - 0.3, -2.0 * (m.q[1] - 0.1), 1e-9);  // same number of steps for both
}

struct FormCase {
  const char* name;
  RosCommandForm form;
  const char* robot_form;
};

void PrintTo(const FormCase& c, std::ostream* os) { *os << c.name; }

class RosCommandFormTest : public RosDriverTest, public ::testing::WithParamInterface<FormCase> {};

TEST_P(RosCommandFormTest, SendsTheGroupInTheConfiguredOrder) {
  RobotDouble robot;
  ASSERT_TRUE(start_robot(
      robot, {"--joints", "a,b,c", "--q0", "0,0,0", "--command", GetParam().robot_form}));
  RosDriverOptions o = options();
  o.command = GetParam().form;
  o.group_joints = {"b", "c", "a"};
  RosDriver driver(o, context({"a", "b", "c"}));
  runtime::Measured m = measured(3);
  Diagnostics diags;
  ASSERT_TRUE(driver.open(m, diags)) << render(diags);
  runtime::Command cmd;
  cmd.qdot = {0.1, 0.2, 0.3};
  for (int k = 0; k < 10; ++k) {
    ASSERT_EQ(driver.read(m).code, StatusCode::Ok);
    ASSERT_EQ(driver.write(cmd, {}).code, StatusCode::Ok);
  }
  driver.close();
  const RobotRecord rec = robot.stop();
  std::string topic = "/joint_group_velocity_controller/command";
  if (GetParam().form == RosCommandForm::JointState) topic += " b;c;a;";
  const auto got = rec.on(topic);
  // Commands written faster than the publishing thread wakes go out as the latest one.
  ASSERT_GE(got.size(), 2u) << "topic " << topic << ":\n" << render(rec.cmds);
  int written = 0;
  for (const auto& c : got)
    if (c.values != std::vector<double>{0.0, 0.0, 0.0}) {
      EXPECT_EQ(c.values, (std::vector<double>{0.2, 0.3, 0.1}));
      ++written;
    }
  EXPECT_GE(written, 1);
  EXPECT_EQ(got.back().values, (std::vector<double>{0.0, 0.0, 0.0}));
  EXPECT_TRUE(rec.on("/a_velocity_controller/command").empty());
}

INSTANTIATE_TEST_SUITE_P(Forms, RosCommandFormTest,
                         ::testing::Values(FormCase{"group", RosCommandForm::Group, "group"},
                                           FormCase{"joint_state", RosCommandForm::JointState,
                                                    "joint_state"}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST_F(RosDriverTest, PlanarBaseGoesOutAsOneTwistInTheBaseFrame) {
  RobotDouble robot;
  // Base turned +90 deg: a world +x velocity is a -y velocity in the base frame.
  ASSERT_TRUE(start_robot(robot, {"--joints", "bx,by,byaw,arm", "--q0", "1,2,1.5707963267948966,0",
                                  "--base", "bx,by,byaw", "--base-topic", "/cmd_vel"}));
  RosDriverOptions o = options();
  o.base_joints = {"bx", "by", "byaw"};
  o.base_command_topic = "/cmd_vel";
  RosDriver driver(o, context({"bx", "by", "byaw", "arm"}));
  runtime::Measured m = measured(4);
  Diagnostics diags;
  ASSERT_TRUE(driver.open(m, diags)) << render(diags);
  runtime::Command cmd;
  cmd.qdot = {0.2, 0.05, 0.1, -0.3};
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(driver.read(m).code, StatusCode::Ok);
    ASSERT_EQ(driver.write(cmd, {}).code, StatusCode::Ok);
  }
  driver.close();
  const RobotRecord rec = robot.stop();
  const auto twist = rec.on("/cmd_vel");
  ASSERT_GE(twist.size(), 2u) << render(rec.cmds);
  const std::vector<double>& t = twist.front().values;  // linear xyz, angular xyz
  EXPECT_NEAR(t[0], 0.05, 1e-12);
  EXPECT_NEAR(t[1], -0.2, 1e-12);
  EXPECT_EQ(t[2], 0.0);
  EXPECT_EQ(t[5], 0.1);
  EXPECT_EQ(twist.back().values, std::vector<double>(6, 0.0));
  EXPECT_EQ(rec.on("/arm_velocity_controller/command").front().values[0], -0.3);
  EXPECT_TRUE(rec.on("/bx_velocity_controller/command").empty());
}

struct FaultCase {
  const char* name;
  const char* fault;
  const char* joint;
  const char* reason;  // regex of the Status reason
  int index;           // the joint it names (engine order a, b, c)
  bool immediate;      // detected at the first faulty sample, not after the timeout
};

void PrintTo(const FaultCase& c, std::ostream* os) { *os << c.name; }

class RosFaultTest : public RosDriverTest, public ::testing::WithParamInterface<FaultCase> {};

TEST_P(RosFaultTest, StopsTheRobotAndNamesTheJoint) {
  const FaultCase& f = GetParam();
  RobotDouble robot;
  ASSERT_TRUE(start_robot(robot, {"--joints", "a,b,c", "--q0", "0,0,0", "--fault", f.fault,
                                  "--fault-joint", f.joint, "--fault-after", "30"}));
  RosDriverOptions o = options();
  // A bad sample fails the next read; a long timeout shows it was not the timeout that did.
  if (f.immediate) o.timeout_periods = 200;
  RosDriver driver(o, context({"a", "b", "c"}));
  runtime::Measured m = measured(3);
  Diagnostics diags;
  ASSERT_TRUE(driver.open(m, diags)) << render(diags);
  runtime::Command cmd;
  cmd.qdot = {0.1, 0.1, 0.1};
  runtime::Status failure;
  using Clock = std::chrono::steady_clock;
  Clock::time_point last_ok = Clock::now(), failed_at;
  for (int k = 0; k < 400; ++k) {
    const runtime::Status r = driver.read(m);
    if (r.code != StatusCode::Ok) {
      failure = r;
      failed_at = Clock::now();
      break;
    }
    last_ok = Clock::now();
    ASSERT_EQ(driver.write(cmd, {}).code, StatusCode::Ok);
  }
  ASSERT_EQ(failure.code, StatusCode::DriverFailed) << "no fault detected";
  EXPECT_THAT(failure.reason, ::testing::MatchesRegex(f.reason));
  EXPECT_EQ(failure.index, f.index);
  const double detect = std::chrono::duration<double>(failed_at - last_ok).count();
  if (f.immediate) {
    EXPECT_LT(detect, 0.5 * o.timeout_periods * kPeriod) << "a bad sample fails the next read";
  } else {
    // Silence is tolerated for timeout_periods, and not much longer.
    EXPECT_GE(detect, (o.timeout_periods - 1) * kPeriod);
    EXPECT_LT(detect, (o.timeout_periods + 30) * kPeriod);
  }
  // After a failure only zeros go out, whatever the engine writes.
  EXPECT_EQ(driver.write(cmd, {}).code, StatusCode::Ok);
  EXPECT_EQ(driver.read(m).code, StatusCode::DriverFailed);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const RobotRecord rec = robot.stop();
  for (const char* topic : {"/a_velocity_controller/command", "/b_velocity_controller/command",
                            "/c_velocity_controller/command"}) {
    const auto got = rec.on(topic);
    ASSERT_FALSE(got.empty()) << topic;
    // At most the command computed from the last good measurement arrives after the fault
    // began; everything after it is zero.
    int nonzero_after = 0;
    bool zero_seen = false;
    for (const auto& c : got) {
      if (c.t < 0) continue;
      if (c.values[0] == 0.0) zero_seen = true;
      if (c.values[0] != 0.0) {
        ++nonzero_after;
        EXPECT_FALSE(zero_seen) << topic << ": a velocity after the stop";
      }
    }
    EXPECT_LE(nonzero_after, 1) << topic;
    EXPECT_TRUE(zero_seen) << topic;
    EXPECT_EQ(got.back().values[0], 0.0) << topic;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Faults, RosFaultTest,
    ::testing::Values(
        FaultCase{"silence", "silence", "",
                  "no joint state for 'a' on /joint_states for 0\\.[0-9]+ s", 0, false},
        FaultCase{"missing_joint", "drop", "c",
                  "no joint state for 'c' on /joint_states for 0\\.[0-9]+ s", 2, false},
        FaultCase{"nan", "nan", "b", "joint state of 'b' on /joint_states: position is nan", 1,
                  true},
        FaultCase{"stale_stamp", "stale", "",
                  "joint state of 'a' on /joint_states is stamped 5\\.0[0-9]+ s in the past", 0,
                  true}),
    [](const auto& info) { return std::string(info.param.name); });

TEST_F(RosDriverTest, SilenceSendsZerosBeforeTheTimeout) {
  RobotDouble robot;
  ASSERT_TRUE(start_robot(
      robot, {"--joints", "a", "--q0", "0", "--fault", "silence", "--fault-after", "20"}));
  RosDriverOptions o = options();
  o.timeout_periods = 40;
  RosDriver driver(o, context({"a"}));
  runtime::Measured m = measured(1);
  Diagnostics diags;
  ASSERT_TRUE(driver.open(m, diags)) << render(diags);
  runtime::Command cmd;
  cmd.qdot = {0.4};
  while (driver.read(m).code == StatusCode::Ok)
    ASSERT_EQ(driver.write(cmd, {}).code, StatusCode::Ok);
  const RobotRecord rec = robot.stop();
  // The first zero comes one missed period after the last measurement, long before the
  // 0.4 s timeout.
  double first_zero = 1e9;
  for (const auto& c : rec.on("/a_velocity_controller/command"))
    if (c.values[0] == 0.0) first_zero = std::min(first_zero, c.t);
  EXPECT_LT(first_zero, 0.2);
}

TEST_F(RosDriverTest, OpenNamesTheJointsTheRobotDoesNotPublish) {
  RobotDouble robot;
  ASSERT_TRUE(start_robot(robot, {"--joints", "a,b,r_elbow", "--q0", "0,0,0"}));
  RosDriverOptions o = options();
  o.connect_timeout = 1.0;
  RosDriver driver(o, context({"a", "b", "r_elbow_flex_joint"}));
  runtime::Measured m = measured(3);
  Diagnostics diags;
  EXPECT_FALSE(driver.open(m, diags));
  robot.stop();
  ASSERT_EQ(diags.size(), 1u) << render(diags);
  const Diagnostic& d = diags.items()[0];
  EXPECT_EQ(d.path, "app.drivers[1]");
  EXPECT_THAT(d.message,
              ::testing::MatchesRegex("1 of 3 joints missing from /joint_states "
                                      "\\([0-9]+ messages in 1 s\\): 'r_elbow_flex_joint'"));
  EXPECT_EQ(d.help, "the messages name the joints as the URDF does; they named 'r_elbow'");
}

TEST_F(RosDriverTest, OpenFailsWhenNobodyListensToTheCommands) {
  RobotDouble robot;
  ASSERT_TRUE(start_robot(robot, {"--joints", "a", "--q0", "0", "--command", "group"}));
  RosDriverOptions o = options();
  o.connect_timeout = 1.0;
  RosDriver driver(o, context({"a"}));
  runtime::Measured m = measured(1);
  Diagnostics diags;
  EXPECT_FALSE(driver.open(m, diags));
  robot.stop();
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags.items()[0].message,
            "nobody subscribes to the velocity command topic /a_velocity_controller/command");
}

TEST_F(RosDriverTest, EventsArriveFromAPlainPublisherAndGoOut) {
  RobotDouble robot;
  ASSERT_TRUE(start_robot(robot, {"--joints", "a", "--q0", "0", "--event", "e_start_tracing"}));
  RosDriver driver(options(), [] {
    runtime::DriverContext c = context({"a"});
    c.frames = {"pr2.r_gripper_tool_frame", "upper_drawer.handle"};
    c.grasp_pairs = {runtime::GraspPair{0, 1, 0}};
    return c;
  }());
  runtime::Measured m = measured(1);
  Diagnostics diags;
  ASSERT_TRUE(driver.open(m, diags)) << render(diags);
  // The robot's subscription to the events-out topic connects shortly after open().
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::vector<std::string> raised;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (raised.empty() && std::chrono::steady_clock::now() < deadline) {
    driver.poll_events([&](std::string_view e) { raised.emplace_back(e); });
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(raised, std::vector<std::string>{"e_start_tracing"});

  // e_grasp: answered by distance between the grasp pair's frames, and published.
  std::vector<Eigen::Isometry3d> frames(2, Eigen::Isometry3d::Identity());
  frames[1].translation() = Eigen::Vector3d(0.003, 0.0, 0.0);
  runtime::DriverView view;
  view.frames = frames;
  std::vector<std::string> answers;
  driver.on_event("e_grasp", view, [&](std::string_view e) { answers.emplace_back(e); });
  frames[1].translation() = Eigen::Vector3d(0.0, 0.01, 0.0);
  driver.on_event("e_grasp", view, [&](std::string_view e) { answers.emplace_back(e); });
  driver.on_event("e_release", view, [&](std::string_view e) { answers.emplace_back(e); });
  EXPECT_EQ(answers, (std::vector<std::string>{"e_grasped", "e_grasp_failed", "e_released"}));
  driver.publish_text("transition application: root.reaching -> root.grasping");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  driver.close();
  const RobotRecord rec = robot.stop();
  EXPECT_EQ(rec.events,
            (std::vector<std::string>{"e_grasp", "e_grasp", "e_release",
                                      "transition application: root.reaching -> root.grasping"}));
}

TEST_F(RosDriverTest, BroadcastsEveryFrameOnTf) {
  RobotDouble robot;
  ASSERT_TRUE(start_robot(robot, {"--joints", "a", "--q0", "0"}));
  runtime::DriverContext c = context({"a"});
  c.frames = {"pr2.r_gripper_tool_frame", "upper_drawer.handle"};
  runtime::SceneEntity pr2;
  pr2.name = "pr2";
  pr2.root_link = "base_footprint";
  pr2.location.translation() = Eigen::Vector3d(-0.5, 0.25, 0.0);
  c.entities = {pr2};
  RosDriver driver(options(), c);
  runtime::Measured m = measured(1);
  Diagnostics diags;
  ASSERT_TRUE(driver.open(m, diags)) << render(diags);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Isometry3d> frames(2);
  for (Eigen::Isometry3d& f : frames) {
    f = Eigen::Isometry3d::Identity();
    f.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    f.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  runtime::DriverView view;
  view.frames = frames;
  runtime::Command cmd;
  cmd.qdot = {0.0};
  for (int k = 0; k < 20; ++k) {
    ASSERT_EQ(driver.read(m).code, StatusCode::Ok);
    ASSERT_EQ(driver.write(cmd, view).code, StatusCode::Ok);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  driver.close();
  const RobotRecord rec = robot.stop();
  const char* names[] = {"itasc/pr2/r_gripper_tool_frame", "itasc/upper_drawer/handle"};
  for (std::size_t i = 0; i < 2; ++i) {
    const auto it = std::find_if(rec.tfs.begin(), rec.tfs.end(),
                                 [&](const RobotRecord::Tf& t) { return t.child == names[i]; });
    ASSERT_NE(it, rec.tfs.end()) << names[i];
    EXPECT_EQ(it->parent, "world");
    Eigen::Isometry3d got = Eigen::Isometry3d::Identity();
    got.translation() = Eigen::Vector3d(it->v[0], it->v[1], it->v[2]);
    got.linear() = Eigen::Quaterniond(it->v[6], it->v[3], it->v[4], it->v[5]).toRotationMatrix();
    EXPECT_LT((got.matrix() - frames[i].matrix()).cwiseAbs().maxCoeff(), 1e-9) << names[i];
  }
  const auto root = std::find_if(rec.tfs.begin(), rec.tfs.end(), [](const RobotRecord::Tf& t) {
    return t.child == "base_footprint";
  });
  ASSERT_NE(root, rec.tfs.end());
  EXPECT_EQ(root->v[0], -0.5);
  EXPECT_EQ(root->v[1], 0.25);
}

TEST_F(RosDriverTest, ReadAndWriteAllocateNothing) {
  RobotDouble robot;
  ASSERT_TRUE(start_robot(robot, {"--joints", "a,b,c", "--q0", "0,0,0", "--split", "3"}));
  // A deployed engine (the drawer's) in the view: its task errors and solver status go out on
  // /diagnostics every period, sampled by write().
  Diagnostics load_diags;
  const auto model = itasc::load(itasc::testing::source_dir() + "/examples/02_open_drawer/app.lua",
                                 {}, load_diags);
  ASSERT_TRUE(model) << render(load_diags);
  runtime::DeployOptions dopt;
  dopt.load_statecharts = false;
  const auto engine = runtime::Engine::deploy(*model, dopt, load_diags);
  ASSERT_TRUE(engine) << render(load_diags);
  runtime::DriverContext c = context({"a", "b", "c"});
  c.frames = {"pr2.base_link"};
  c.model = &*model;
  RosDriverOptions o = options();
  o.tf_period = 0.0;           // TF every period as well
  o.diagnostics_period = 0.0;  // and diagnostics
  RosDriver driver(o, c);
  runtime::Measured m = measured(3);
  Diagnostics diags;
  ASSERT_TRUE(driver.open(m, diags)) << render(diags);
  std::vector<Eigen::Isometry3d> frames(1, Eigen::Isometry3d::Identity());
  runtime::DriverView view;
  view.frames = frames;
  view.engine = engine.get();
  runtime::Command cmd;
  cmd.qdot = {0.1, 0.2, 0.3};
  ASSERT_EQ(driver.read(m).code, StatusCode::Ok);
  ASSERT_EQ(driver.write(cmd, view).code, StatusCode::Ok);
  std::size_t allocations = 0;
  int cycles = 0;
  {
    itasc::testing::AllocationCounter counter;
    for (; cycles < 50; ++cycles) {
      if (driver.read(m).code != StatusCode::Ok) break;
      if (driver.write(cmd, view).code != StatusCode::Ok) break;
    }
    allocations = counter.count();
  }
  EXPECT_EQ(cycles, 50);
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(driver.latencies().size(), 40u);
  driver.close();
  const RobotRecord rec = robot.stop();
  EXPECT_TRUE(std::any_of(rec.diags.begin(), rec.diags.end(),
                          [](const RobotRecord::Diag& d) {
                            return d.name == "itasc: task pull_drawer_handle" &&
                                   d.values.count("position_error") == 1;
                          }))
      << rec.diags.size() << " diagnostic statuses";
}

}  // namespace
}  // namespace itasc::drivers

namespace itasc::drivers {
namespace {

using itasc::testing::ChildProcess;

// `itasc sim-node`: the simulated robot the ROS driver runs against without hardware.
TEST_F(RosDriverTest, SimNodeIntegratesCommandsWithinTheUrdfLimits) {
  const std::string report = master_->dir() + "/sim_report.json";
  ChildProcess node;
  ASSERT_TRUE(
      node.start({itasc::testing::itasc_binary(), "sim-node",
                  itasc::testing::source_path("tests/ros/data/arm2.urdf"), "--set", "shoulder=0.5",
                  "--set", "elbow=-0.25", "--split", "2", "--shuffle", "3", "--report", report},
                 master_->dir() + "/sim.log"));
  RosDriverOptions o = options();
  o.initial_positions = {{"shoulder", 0.5}, {"elbow", -0.25}};
  RosDriver driver(o, context({"elbow", "shoulder"}));
  runtime::Measured m = measured(2);
  Diagnostics diags;
  ASSERT_TRUE(driver.open(m, diags))
      << render(diags) << itasc::testing::read_text(master_->dir() + "/sim.log");
  EXPECT_EQ(m.q, (std::vector<double>{-0.25, 0.5}));
  // The shoulder is asked for twice its velocity limit (0.5 rad/s), upwards into its upper
  // limit (0.8 rad): the node moves it at 0.5 rad/s and stops it there.
  runtime::Command cmd;
  cmd.qdot = {-0.5, 1.0};
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(driver.read(m).code, StatusCode::Ok);
    EXPECT_LE(m.qdot[1], 0.5 + 1e-12) << "beyond the velocity limit";
    ASSERT_EQ(driver.write(cmd, {}).code, StatusCode::Ok);
  }
  EXPECT_EQ(m.q[1], 0.8);
  EXPECT_LT(m.q[0], -0.25 - 0.5 * kPeriod * 50);
  driver.close();
  EXPECT_EQ(node.stop(2), 0);
  const std::string r = itasc::testing::read_text(report);
  EXPECT_THAT(r, ::testing::HasSubstr("\"shoulder\": 0.80000000000000004"));
  EXPECT_THAT(r, ::testing::ContainsRegex("\"velocity_clamps\": [1-9][0-9]*"));
  EXPECT_THAT(r, ::testing::ContainsRegex("\"position_clamps\": [1-9][0-9]*"));
}

TEST_F(RosDriverTest, OpenFailsWhenTheRobotIsNotWhereTheApplicationStarts) {
  RobotDouble robot;
  ASSERT_TRUE(start_robot(robot, {"--joints", "a,b", "--q0", "0.3,0.0"}));
  RosDriverOptions o = options();
  o.initial_positions = {{"a", 0.0}, {"b", 0.01}};
  RosDriver driver(o, context({"a", "b"}));
  runtime::Measured m = measured(2);
  Diagnostics diags;
  EXPECT_FALSE(driver.open(m, diags));
  robot.stop();
  ASSERT_EQ(diags.size(), 1u) << render(diags);
  EXPECT_EQ(diags.items()[0].path, "app.drivers[1].initial_positions");
  EXPECT_EQ(diags.items()[0].message,
            "the robot is not where the application starts: 1 joint farther than 0.05 from "
            "initial_positions: 'a' at 0.3 (expected 0)");
}

}  // namespace
}  // namespace itasc::drivers
