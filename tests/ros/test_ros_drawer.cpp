// The drawer application over ROS: examples/02_open_drawer with one word of its driver file
// changed (itasc::SimulationDriver -> itasc::RosDriver), run by `itasc run` against
// `itasc sim-node pr2` through a real rosmaster. Judged as the built-in simulation's run is
// (tests/runtime/test_open_drawer.cpp), from the positions the simulated robot published (the
// log's q) and its own report; TF checked against `itasc robot --frame`; an event published by a
// plain ROS node changes the statecharts and the state topic says so.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/kinematics/model.hpp"
#include "robot_double_client.hpp"
#include "ros_harness.hpp"
#include "support.hpp"

namespace itasc::drivers {
namespace {

using itasc::testing::ChildProcess;
using itasc::testing::ModelCopy;
using itasc::testing::read_text;
using itasc::testing::RobotDouble;
using itasc::testing::RobotRecord;
using itasc::testing::RosMaster;

struct Log {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<std::string>> rows;
  std::size_t col(const std::string& name) const {
    const auto it = column.find(name);
    if (it == column.end()) ADD_FAILURE() << "no column " << name;
    return it == column.end() ? 0 : it->second;
  }
  double num(std::size_t row, const std::string& name) const {
    return std::strtod(rows[row][col(name)].c_str(), nullptr);
  }
  const std::string& text(std::size_t row, const std::string& name) const {
    return rows[row][col(name)];
  }
};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

Log read_log(const std::string& path) {
  Log log;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const auto header = split_csv(line);
  for (std::size_t i = 0; i < header.size(); ++i) log.column[header[i]] = i;
  while (std::getline(in, line)) log.rows.push_back(split_csv(line));
  return log;
}

class RosDrawerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    ASSERT_TRUE(master_.start(error)) << error;
    // One word of the driver file changed: the same application on a ROS robot.
    ASSERT_EQ(app_.replace("pr2driver.lua", "\"itasc::SimulationDriver\"", "\"itasc::RosDriver\""),
              1);
    // A shared test machine can stall a process for longer than the default 10 periods (0.1 s):
    // the run must not stop for that here (the fault tests cover the timeout).
    ASSERT_EQ(app_.replace("pr2driver.lua", "grasp_distance = 0.005,",
                           "grasp_distance = 0.005, timeout_periods = 100,"),
              1);
    // The simulated robot starts where the driver file says the application starts.
    const std::string driver = read_text(app_.path("pr2driver.lua"));
    const std::regex entry(R"((\w+_joint) = (-?[0-9.]+),)");
    for (auto it = std::sregex_iterator(driver.begin(), driver.end(), entry);
         it != std::sregex_iterator(); ++it)
      initial_.push_back((*it)[1].str() + "=" + (*it)[2].str());
    ASSERT_EQ(initial_.size(), 17u);
  }

  // The simulated PR2 at 100 Hz of simulated time, twice as fast as the wall clock, its joint
  // states in three messages in a shuffled order.
  void start_sim_node() {
    std::vector<std::string> argv{itasc::testing::itasc_binary(),
                                  "sim-node",
                                  "pr2",
                                  "--period",
                                  "0.01",
                                  "--speed",
                                  "2",
                                  "--split",
                                  "3",
                                  "--shuffle",
                                  "5",
                                  "--report",
                                  master_.dir() + "/sim.json"};
    for (const std::string& s : initial_) {
      argv.push_back("--set");
      argv.push_back(s);
    }
    ASSERT_TRUE(sim_.start(argv, master_.dir() + "/sim.log"));
  }

  // `itasc run` with the ROS driver; returns its exit status.
  int run_itasc(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv{
        itasc::testing::itasc_binary(), "run", app_.path("app.lua"), "--period", "0.01", "--log",
        master_.dir() + "/run.csv"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    ChildProcess run;
    if (!run.start(argv, master_.dir() + "/run.out")) return -1;
    const int status = run.wait(120.0);
    if (status < 0) run.stop();
    output_ = read_text(master_.dir() + "/run.out");
    return status;
  }

  RosMaster master_;
  ModelCopy app_{"examples/02_open_drawer", "drawer_ros"};
  std::vector<std::string> initial_;
  ChildProcess sim_;
  std::string output_;
};

TEST_F(RosDrawerTest, OpensTheDrawerWithTheSameAcceptanceAsTheSimulation) {
  RobotDouble tf_listener;  // records /tf and the state topics; publishes no joints
  ASSERT_TRUE(tf_listener.start({"--joints", ""}, master_.dir()));
  // Every cycle's frames on /tf, so the last one is the last cycle's.
  ASSERT_EQ(app_.replace("pr2driver.lua", "timeout_periods = 100,",
                         "timeout_periods = 100, tf_period = 0, diagnostics_period = 0,"),
            1);
  start_sim_node();
  ASSERT_EQ(run_itasc(), 0) << output_ << read_text(master_.dir() + "/sim.log");
  EXPECT_EQ(sim_.stop(2), 0);
  const RobotRecord rec = tf_listener.stop();
  EXPECT_THAT(output_, ::testing::HasSubstr("driver itasc::RosDriver"));
  EXPECT_THAT(output_, ::testing::HasSubstr(
                           "completed: drawer_opening reached its final state root.stopped"));

  const Log log = read_log(master_.dir() + "/run.csv");
  ASSERT_GT(log.rows.size(), 500u) << output_;
  const std::size_t last = log.rows.size() - 1;
  std::size_t grasp = 0, release = 0;
  for (std::size_t i = 0; i < log.rows.size() && grasp == 0; ++i)
    if (log.text(i, "events").find("e_grasp") != std::string::npos) grasp = i;
  ASSERT_GT(grasp, 0u) << output_;
  // Reached before the grasp, within 2 mm; the ROS driver's grasp closed.
  EXPECT_LT(log.num(grasp, "pull_drawer_handle.distance"), 0.002);
  EXPECT_NE((log.text(grasp, "events") + log.text(grasp + 1, "events")).find("e_grasped"),
            std::string::npos);
  double on_handle = 0.0, opened = 0.0;
  for (std::size_t i = grasp; i < log.rows.size(); ++i) {
    if (log.text(i, "events").find("e_release") != std::string::npos) {
      release = i;
      break;
    }
    on_handle = std::max(on_handle, log.num(i, "pull_drawer_handle.distance"));
  }
  ASSERT_GT(release, grasp);
  for (std::size_t i = 0; i < log.rows.size(); ++i)
    opened = std::max(opened, log.num(i, "object[upper_drawer.upper_drawer_joint]"));
  EXPECT_LT(on_handle, 0.005);
  EXPECT_GE(opened, 0.30);
  EXPECT_EQ(log.text(last, "state[application]"), "root.stopped");

  // What the robot did: every published position inside the URDF's limits, no command it had
  // to clamp, and where it ended is where the engine last measured it.
  Diagnostics d;
  const auto pr2 = kinematics::load_urdf_file(data_dir() + "/robots/pr2.urdf", d);
  ASSERT_TRUE(pr2);
  const std::vector<std::string> names = pr2->q_names();
  Eigen::VectorXd q_last(pr2->nq());
  for (std::size_t j = 0; j < names.size(); ++j) {
    const std::string c = "q[pr2." + names[j] + "]";
    for (std::size_t i = 0; i < log.rows.size(); ++i) {
      ASSERT_GE(log.num(i, c), pr2->lower_limits()[static_cast<int>(j)]) << c;
      ASSERT_LE(log.num(i, c), pr2->upper_limits()[static_cast<int>(j)]) << c;
    }
    q_last[static_cast<int>(j)] = log.num(last, c);
  }
  const std::string report = read_text(master_.dir() + "/sim.json");
  EXPECT_THAT(report, ::testing::HasSubstr("\"position_clamps\": 0"));
  EXPECT_THAT(report, ::testing::HasSubstr("\"velocity_clamps\": 0"));
  for (std::size_t j = 0; j < names.size(); ++j) {
    const std::regex value("\"" + names[j] + "\": (-?[0-9.e-]+)");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(report, m, value)) << names[j] << "\n" << report;
    EXPECT_NEAR(std::stod(m[1].str()), q_last[static_cast<int>(j)], 1e-3) << names[j];
  }

  // TF: the last tool frame broadcast is the one `itasc robot --frame` computes at the last
  // measured q (the PR2 stands at the world origin in this scene).
  const auto tool = std::find_if(rec.tfs.rbegin(), rec.tfs.rend(), [](const RobotRecord::Tf& t) {
    return t.child == "itasc/pr2/r_gripper_tool_frame";
  });
  ASSERT_NE(tool, rec.tfs.rend()) << rec.tfs.size() << " transforms recorded";
  EXPECT_EQ(tool->parent, "world");
  std::ostringstream qs;
  qs.precision(17);
  for (int j = 0; j < q_last.size(); ++j) qs << (j ? "," : "") << q_last[j];
  ChildProcess robot_cmd;
  const std::string json = master_.dir() + "/frame.json";
  ASSERT_TRUE(robot_cmd.start({itasc::testing::itasc_binary(), "robot", "pr2", "--q", qs.str(),
                               "--frame", "r_gripper_tool_frame", "--format", "json"},
                              json));
  ASSERT_EQ(robot_cmd.wait(30.0), 0);
  const std::string frame = read_text(json);
  const std::string num = "(-?[0-9.eE+-]+)";
  std::smatch pm, rm;
  ASSERT_TRUE(std::regex_search(
      frame, pm, std::regex("\"position\": \\[" + num + ", " + num + ", " + num + "\\]")));
  ASSERT_TRUE(std::regex_search(
      frame, rm,
      std::regex("\"rotation\": \\[\\[" + num + ", " + num + ", " + num + "\\], \\[" + num + ", " +
                 num + ", " + num + "\\], \\[" + num + ", " + num + ", " + num + "\\]\\]")));
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = std::stod(rm[1 + 3 * r + c].str());
  const Eigen::Quaterniond got(tool->v[6], tool->v[3], tool->v[4], tool->v[5]);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(tool->v[k], std::stod(pm[1 + k].str()), 1e-9);
  EXPECT_LT((got.toRotationMatrix() - R).cwiseAbs().maxCoeff(), 1e-9);

  // /diagnostics, every cycle here: each task's errors equal the log's at the same engine time,
  // with its priority; one status per solver level (the model's priorities 1, 2, 3), all solved.
  const std::map<std::string, int> priority{{"pull_drawer_handle", 1},
                                            {"open_drawer", 1},
                                            {"avoid_joint_limits", 2},
                                            {"keep_joint_config", 3}};
  std::map<long long, std::size_t> row_at;  // engine time in microseconds -> log row
  for (std::size_t i = 0; i < log.rows.size(); ++i)
    row_at[std::llround(log.num(i, "time") * 1e6)] = i;
  std::map<std::string, std::size_t> compared, levels;
  for (const RobotRecord::Diag& d : rec.diags) {
    if (d.name.rfind("itasc: task ", 0) == 0) {
      const std::string task = d.name.substr(12);
      ASSERT_EQ(priority.count(task), 1u) << d.name;
      EXPECT_EQ(d.values.at("priority"), std::to_string(priority.at(task)));
      EXPECT_EQ(d.level, 0);
      const auto row = row_at.find(std::llround(std::stod(d.values.at("time")) * 1e6));
      if (row == row_at.end()) continue;  // %.6g: a time the log has with more digits
      const double pe = log.num(row->second, task + ".position_error");
      EXPECT_NEAR(std::stod(d.values.at("position_error")), pe, 1e-5 * std::abs(pe) + 1e-12);
      std::istringstream errors(d.values.at("error"));
      double e = 0.0;
      int k = 0;
      while (errors >> e) {
        const double logged = log.num(row->second, task + ".error[" + std::to_string(++k) + "]");
        EXPECT_NEAR(e, logged, 1e-5 * std::abs(logged) + 1e-12) << task << " error " << k;
      }
      EXPECT_EQ(k, task == "pull_drawer_handle" || task == "open_drawer" ? 6 : 17) << task;
      ++compared[task];
    } else {
      ++levels[d.name];
      EXPECT_EQ(d.level, 0) << d.name << ": " << d.message;
      EXPECT_EQ(d.values.at("status"), "ok");
      EXPECT_THAT(d.values.at("solver"), ::testing::HasSubstr("WDLS"));
      // Nothing above the first level: it has every joint of the PR2.
      if (d.name == "itasc: solver level 1 (priority 1)") {
        EXPECT_EQ(d.values.at("dof_available"), "17");
      }
    }
  }
  for (const auto& [task, p] : priority) EXPECT_GT(compared[task], 100u) << task;
  EXPECT_THAT(levels, ::testing::ElementsAre(::testing::Key("itasc: solver level 1 (priority 1)"),
                                             ::testing::Key("itasc: solver level 2 (priority 2)"),
                                             ::testing::Key("itasc: solver level 3 (priority 3)")));

  // The statecharts' transitions went out, and the latched state ends in the final state.
  EXPECT_THAT(rec.transitions,
              ::testing::Contains("itasc: root.running.reaching -> root.running.grasping"));
  ASSERT_FALSE(rec.states.empty());
  EXPECT_THAT(rec.states.back(), ::testing::HasSubstr("application: root.stopped"));
}

TEST_F(RosDrawerTest, AnEventFromAPlainPublisherReachesTheStatecharts) {
  // A ROS node publishes e_emergency on /itasc/common_events_in while the arm reaches.
  RobotDouble operator_node;
  ASSERT_TRUE(operator_node.start({"--joints", "", "--event", "e_emergency", "--event-after", "2"},
                                  master_.dir()));
  start_sim_node();
  const int status = run_itasc();
  EXPECT_EQ(sim_.stop(2), 0);
  const RobotRecord rec = operator_node.stop();
  EXPECT_EQ(status, 3) << output_;
  EXPECT_THAT(output_, ::testing::HasSubstr("application: root.running -> root.emergency"));
  ASSERT_FALSE(rec.states.empty());
  EXPECT_THAT(rec.states.back(), ::testing::HasSubstr("application: root.emergency"));
  EXPECT_THAT(rec.transitions, ::testing::Contains("application: root.running -> root.emergency"));
}

}  // namespace
}  // namespace itasc::drivers

namespace itasc::drivers {
namespace {

// The drawer application on a scripted PR2 (tests/ros/robot_double.cpp) that breaks 50 periods
// after the first command reached it: wherever the run is by then (a slow start under the
// sanitizers or a loaded machine does not move the fault before the control loop).
struct FaultRun {
  int status = -1;
  std::string out;
  RobotRecord record;
};

class RosDrawerFaultTest : public RosDrawerTest {
 protected:
  FaultRun run_with_fault(const std::string& fault, const std::string& joint) {
    FaultRun r;
    std::string names, q0;
    for (const std::string& s : initial_) {
      const auto eq = s.find('=');
      names += (names.empty() ? "" : ",") + s.substr(0, eq);
      q0 += (q0.empty() ? "" : ",") + s.substr(eq + 1);
    }
    RobotDouble robot;
    EXPECT_TRUE(robot.start({"--joints", names, "--q0", q0, "--period", "0.01", "--split", "3",
                             "--fault", fault, "--fault-joint", joint, "--fault-after", "50"},
                            master_.dir()));
    ChildProcess run;
    EXPECT_TRUE(
        run.start({itasc::testing::itasc_binary(), "run", app_.path("app.lua"), "--period", "0.01"},
                  master_.dir() + "/run.out"));
    r.status = run.wait(60.0);
    if (r.status < 0) run.stop();
    r.out = read_text(master_.dir() + "/run.out");
    r.record = robot.stop();
    return r;
  }

  // The engine's safe stop: e_emergency raised and sent out on the events topic, the
  // application's statechart in its emergency state on the (latched) state topic.
  static void expect_emergency(const RobotRecord& rec) {
    EXPECT_THAT(rec.events, ::testing::Contains("e_emergency"));
    ASSERT_FALSE(rec.states.empty());
    EXPECT_THAT(rec.states.back(), ::testing::HasSubstr("application: root.emergency"));
  }

  // After the fault (t = 0 on the robot's clock) the robot is stopped: zeros on every joint's
  // topic, the last command on each is zero, and from the driver's hold on (two periods, plus one
  // for a command computed from the last good measurement still in flight) nothing else.
  static void expect_zero_commands_after_the_fault(const RobotRecord& rec) {
    std::size_t nonzero_late = 0, late = 0;
    std::map<std::string, double> last;
    std::map<std::string, int> zeros_after;
    for (const RobotRecord::Cmd& c : rec.cmds) {
      ASSERT_EQ(c.values.size(), 1u) << c.topic;
      last[c.topic] = c.values[0];
      if (c.t > 0.0 && c.values[0] == 0.0) ++zeros_after[c.topic];
      if (c.t <= 0.03) continue;
      ++late;
      if (c.values[0] != 0.0) ++nonzero_late;
    }
    EXPECT_EQ(last.size(), 17u);  // one topic per PR2 joint
    EXPECT_EQ(zeros_after.size(), 17u) << "the stop went out on every topic";
    EXPECT_EQ(nonzero_late, 0u) << "of " << late << " commands later than 0.03 s after the fault";
    for (const auto& [topic, v] : last) EXPECT_EQ(v, 0.0) << topic;
  }
};

TEST_F(RosDrawerFaultTest, ARobotThatFallsSilentEndsTheRunNamingTheJoint) {
  const FaultRun r = run_with_fault("silence", "");
  // timeout_periods = 100 here (SetUp): the run stops a second after the last joint state.
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_THAT(r.out,
              ::testing::ContainsRegex(
                  "fault at t = [0-9.]+ s: driver 'pr2_driver' could "
                  "not read the robot: no joint state for '[a-z_]+_joint' on /joint_states for "
                  "1\\.[0-9]+ s"));
  expect_zero_commands_after_the_fault(r.record);
  expect_emergency(r.record);
}

TEST_F(RosDrawerFaultTest, ANanPositionEndsTheRunNamingTheJoint) {
  const FaultRun r = run_with_fault("nan", "r_elbow_flex_joint");
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_THAT(r.out, ::testing::HasSubstr(
                         "could not read the robot: joint state of 'r_elbow_flex_joint' on "
                         "/joint_states: position is nan"));
  expect_zero_commands_after_the_fault(r.record);
  expect_emergency(r.record);
}

TEST_F(RosDrawerFaultTest, AJointMissingFromTheMessagesEndsTheRunNamingIt) {
  const FaultRun r = run_with_fault("drop", "r_wrist_flex_joint");
  EXPECT_EQ(r.status, 3) << r.out;
  EXPECT_THAT(r.out, ::testing::ContainsRegex("could not read the robot: no joint state for "
                                              "'r_wrist_flex_joint' on /joint_states for "
                                              "1\\.[0-9]+ s"));
  expect_zero_commands_after_the_fault(r.record);
  expect_emergency(r.record);
}

}  // namespace
}  // namespace itasc::drivers

namespace itasc::drivers {
namespace {

// The cupboard located by a tracker instead of a fixed Frame: `location = External{topic = ...}`
// (or `tf = ...`) in the scene, the model's Frame as its `initial`.
class RosExternalTest : public RosDrawerTest {
 protected:
  void SetUp() override {
    RosDrawerTest::SetUp();
    ASSERT_EQ(app_.replace("pr2driver.lua", "timeout_periods = 100,",
                           "timeout_periods = 100, connect_timeout = 3, tf_period = 0,"),
              1);
  }
  // The cupboard's SceneElement takes its location from `source` (e.g. `topic = "/cupboard_pose"`).
  void locate_cupboard(const std::string& source) {
    ASSERT_EQ(app_.replace("itasc.lua", "object = \"upper_drawer\",\n      location = Frame {",
                           "object = \"upper_drawer\",\n      location = External{" + source +
                               ", initial = Frame {"),
              1);
    ASSERT_EQ(app_.replace("itasc.lua", "p = Vector{X=0.8, Y=0.0, Z=0.0}}}},",
                           "p = Vector{X=0.8, Y=0.0, Z=0.0}}}}},"),
              1);
  }
  static const RobotRecord::Tf* last_tf(const RobotRecord& rec, const std::string& child) {
    const auto it = std::find_if(rec.tfs.rbegin(), rec.tfs.rend(),
                                 [&](const RobotRecord::Tf& t) { return t.child == child; });
    return it == rec.tfs.rend() ? nullptr : &*it;
  }
};

TEST_F(RosExternalTest, APublishedPoseMovesTheCupboardAndTheApplicationFollows) {
  locate_cupboard("topic = \"/cupboard_pose\"");
  // The tracker sees the cupboard 5 cm to the left of where the model put it, turned 3 degrees.
  const double yaw = 3.0 * M_PI / 180.0;
  const std::string pose = "0.8,0.05,0,0,0," + std::to_string(std::sin(yaw / 2)) + "," +
                           std::to_string(std::cos(yaw / 2));
  RobotDouble tracker;  // publishes the pose, records /tf
  ASSERT_TRUE(tracker.start({"--joints", "", "--pose", pose, "--pose-topic", "/cupboard_pose"},
                            master_.dir()));
  start_sim_node();
  ASSERT_EQ(run_itasc(), 0) << output_;
  sim_.stop(2);
  const RobotRecord rec = tracker.stop();
  EXPECT_THAT(output_, ::testing::HasSubstr(
                           "completed: drawer_opening reached its final state root.stopped"));
  // The engine placed the cupboard where the tracker saw it (its root frame, broadcast on /tf).
  const RobotRecord::Tf* cupboard = last_tf(rec, "itasc/upper_drawer/cupboard");
  ASSERT_NE(cupboard, nullptr);
  EXPECT_NEAR(cupboard->v[0], 0.8, 1e-9);
  EXPECT_NEAR(cupboard->v[1], 0.05, 1e-9);
  EXPECT_NEAR(cupboard->v[5], std::sin(yaw / 2), 1e-6);
  // And the application followed it: the gripper reached the handle there (2 mm, the same
  // acceptance as the fixed scene) and pulled the drawer open.
  const Log log = read_log(master_.dir() + "/run.csv");
  std::size_t grasp = 0;
  double opened = 0.0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    if (grasp == 0 && log.text(i, "events").find("e_grasp") != std::string::npos) grasp = i;
    opened = std::max(opened, log.num(i, "object[upper_drawer.upper_drawer_joint]"));
  }
  ASSERT_GT(grasp, 0u) << output_;
  EXPECT_LT(log.num(grasp, "pull_drawer_handle.distance"), 0.002);
  EXPECT_GE(opened, 0.30);
  // The handle, 4 cm in front of the cupboard's front along its own x, pulled out along it.
  const RobotRecord::Tf* handle = last_tf(rec, "itasc/upper_drawer/handle");
  ASSERT_NE(handle, nullptr);
  const double out = 0.04 + log.num(log.rows.size() - 1, "object[upper_drawer.upper_drawer_joint]");
  EXPECT_NEAR(handle->v[0], 0.8 - out * std::cos(yaw), 1e-6);
  EXPECT_NEAR(handle->v[1], 0.05 - out * std::sin(yaw), 1e-6);
}

TEST_F(RosExternalTest, ATfChainLocatesTheCupboard) {
  locate_cupboard("tf = \"tracker/cupboard\"");
  // world -> tracker/cupboard on /tf, as a tracker node would broadcast it.
  RobotDouble tracker;
  ASSERT_TRUE(tracker.start(
      {"--joints", "", "--pose", "0.82,-0.03,0.01,0,0,0,1", "--pose-tf", "world,tracker/cupboard"},
      master_.dir()));
  start_sim_node();
  EXPECT_EQ(run_itasc({"--duration", "1"}), 0) << output_;
  sim_.stop(2);
  const RobotRecord rec = tracker.stop();
  const RobotRecord::Tf* cupboard = last_tf(rec, "itasc/upper_drawer/cupboard");
  ASSERT_NE(cupboard, nullptr);
  EXPECT_NEAR(cupboard->v[0], 0.82, 1e-9);
  EXPECT_NEAR(cupboard->v[1], -0.03, 1e-9);
  EXPECT_NEAR(cupboard->v[2], 0.01, 1e-9);
}

TEST_F(RosExternalTest, NoPoseFailsTheOpenNamingTheSceneElementAndTheTopic) {
  locate_cupboard("topic = \"/cupboard_pose\"");
  start_sim_node();
  EXPECT_EQ(run_itasc(), 3) << output_;
  sim_.stop(2);
  EXPECT_THAT(output_,
              ::testing::HasSubstr(
                  "err@ app.drivers[1]: no pose of 'upper_drawer' (app.itasc.scene[2].location) "
                  "arrived on /cupboard_pose within 3 s (connect_timeout)\n"
                  "  help: is anyone publishing geometry_msgs/PoseStamped there? `rostopic info "
                  "/cupboard_pose` lists the publishers"));
}

TEST_F(RosExternalTest, APoseThatStopsComingStopsTheRunNamingTheSceneElement) {
  locate_cupboard("topic = \"/cupboard_pose\"");
  // The tracker loses sight of the cupboard a second after the control loop began.
  RobotDouble tracker;
  ASSERT_TRUE(tracker.start({"--joints", "", "--pose", "0.8,0,0,0,0,0,1", "--pose-topic",
                             "/cupboard_pose", "--pose-for", "1"},
                            master_.dir()));
  start_sim_node();
  const int status = run_itasc();
  sim_.stop(2);
  const RobotRecord rec = tracker.stop();
  EXPECT_EQ(status, 3) << output_;
  // The engine's safe stop, seen from the tracker's node: e_emergency out, the emergency state.
  EXPECT_THAT(rec.events, ::testing::Contains("e_emergency"));
  ASSERT_FALSE(rec.states.empty());
  EXPECT_THAT(rec.states.back(), ::testing::HasSubstr("application: root.emergency"));
  EXPECT_THAT(output_, ::testing::ContainsRegex(
                           "could not read the robot: no pose of 'upper_drawer' "
                           "\\(app.itasc.scene\\[2\\]."
                           "location\\) from topic '/cupboard_pose' for (0\\.[5-9]|1\\.)[0-9]* s "
                           "\\(pose_timeout 0.5 s\\)"));
}

}  // namespace
}  // namespace itasc::drivers

namespace itasc::drivers {
namespace {

// `itasc check` on the External form: accepted beside the paper's Frame, its mistakes reported
// with file, line, model path and a help, as every other diagnostic.
std::string check_with_location(const std::string& fields) {
  ModelCopy app("examples/02_open_drawer", "external_check");
  EXPECT_EQ(app.replace("itasc.lua", "object = \"upper_drawer\",\n      location = Frame {",
                        "object = \"upper_drawer\",\n      location = External{" + fields +
                            "initial = Frame {"),
            1);
  EXPECT_EQ(app.replace("itasc.lua", "p = Vector{X=0.8, Y=0.0, Z=0.0}}}},",
                        "p = Vector{X=0.8, Y=0.0, Z=0.0}}}}},"),
            1);
  ChildProcess check;
  const std::string out = app.path("check.out");
  if (!check.start({itasc::testing::itasc_binary(), "check", app.path("app.lua")}, out)) return "";
  check.wait(60.0);
  std::string text = read_text(out);
  // The copy's folder is the test's: keep the file names only.
  for (std::size_t at; (at = text.find(app.dir().string() + "/")) != std::string::npos;)
    text.erase(at, app.dir().string().size() + 1);
  return text;
}

TEST(RosExternalCheck, AcceptsTfOrTopicWithAnInitialFrame) {
  EXPECT_EQ(check_with_location("topic = \"/cupboard_pose\", "), "app.lua: 0 errors, 0 warnings\n");
  EXPECT_EQ(check_with_location("tf = \"tracker/cupboard\", "), "app.lua: 0 errors, 0 warnings\n");
}

TEST(RosExternalCheck, NamesEachMistakeWithItsLineAndPath) {
  EXPECT_EQ(check_with_location(""),
            "itasc.lua:39: err@ app.itasc.scene[2].location: External needs tf or topic\n"
            "  39 |       location = External{initial = Frame {\n"
            "     |                  ^\n"
            "app.lua: 1 error, 0 warnings\n");
  EXPECT_EQ(check_with_location("tf = \"a\", topic = \"/b\", "),
            "itasc.lua:39: err@ app.itasc.scene[2].location: External has both tf and topic\n"
            "  39 |       location = External{tf = \"a\", topic = \"/b\", initial = Frame {\n"
            "     |                  ^\n"
            "  help: give one of them\n"
            "app.lua: 1 error, 0 warnings\n");
  EXPECT_EQ(check_with_location("topic = \"/x y\", "),
            "itasc.lua:39: err@ app.itasc.scene[2].location.topic: topic names a ROS topic: it "
            "cannot be empty or contain white space, got \"/x y\"\n"
            "  39 |       location = External{topic = \"/x y\", initial = Frame {\n"
            "     |                                   ^\n"
            "  help: e.g. topic = \"/cupboard_pose\"\n"
            "app.lua: 1 error, 0 warnings\n");
  EXPECT_EQ(check_with_location("topci = \"/x\", "),
            "itasc.lua:39: err@ app.itasc.scene[2].location.topci: illegal field 'topci' in sealed "
            "dict (value: /x)\n"
            "  39 |       location = External{topci = \"/x\", initial = Frame {\n"
            "     |                           ^\n"
            "  help: did you mean 'topic'?\n"
            "app.lua: 1 error, 0 warnings\n");
}

TEST(RosExternalCheck, TheSimulationNeedsTheInitialFrame) {
  ModelCopy app("examples/02_open_drawer", "external_sim");
  ASSERT_EQ(app.replace("itasc.lua",
                        "object = \"upper_drawer\",\n"
                        "      location = Frame {\n"
                        "        M = Rotation{X_x=1, Y_x=0, Z_x=0, X_y=0, Y_y=1, Z_y=0, X_z=0, "
                        "Y_z=0, Z_z=1},\n"
                        "        p = Vector{X=0.8, Y=0.0, Z=0.0}}}},",
                        "object = \"upper_drawer\",\n"
                        "      location = External{topic = \"/cupboard_pose\"}}},"),
            1);
  ChildProcess check;
  const std::string out = app.path("check.out");
  ASSERT_TRUE(check.start({itasc::testing::itasc_binary(), "check", app.path("app.lua")}, out));
  EXPECT_EQ(check.wait(60.0), 1);
  std::string text = read_text(out);
  for (std::size_t at; (at = text.find(app.dir().string() + "/")) != std::string::npos;)
    text.erase(at, app.dir().string().size() + 1);
  EXPECT_EQ(text,
            "itasc.lua:39: err@ app.itasc.scene[2].location: 'upper_drawer' is located by topic "
            "'/cupboard_pose', which the simulation does not measure, and has no initial Frame\n"
            "  39 |       location = External{topic = \"/cupboard_pose\"}}},\n"
            "     |                  ^\n"
            "  help: give External{..., initial = Frame{...}}: the simulation keeps it there\n"
            "app.lua: 1 error, 0 warnings\n");
}

}  // namespace
}  // namespace itasc::drivers
