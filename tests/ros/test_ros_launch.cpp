// ros/itasc/launch/drawer.launch, run by roslaunch against the test's own master: the simulated
// PR2, robot_state_publisher with the PR2's URDF and `itasc run` of the drawer application. The
// application completes, robot_state_publisher's links hang under the driver's world frame on
// /tf, and the run ending ends the launch.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "robot_double_client.hpp"
#include "ros_harness.hpp"
#include "support.hpp"

namespace itasc::testing {
namespace {

class RosLaunchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    ASSERT_TRUE(master_.start(error)) << error;
    // The source tree's package, and this build's itasc (the wrapper node would otherwise take
    // build/itasc, which is not the sanitizer build's).
    setenv("ROS_PACKAGE_PATH", (source_dir() + "/ros").c_str(), 1);
    setenv("ITASC", itasc_binary().c_str(), 1);
  }

  std::string launch_file() const { return source_dir() + "/ros/itasc/launch/drawer.launch"; }

  RosMaster master_;
};

TEST_F(RosLaunchTest, ListsTheSimulatedRobotRobotStatePublisherAndTheApplication) {
  ChildProcess nodes;
  const std::string out = master_.dir() + "/nodes.txt";
  ASSERT_TRUE(nodes.start({"roslaunch", "--nodes", launch_file()}, out));
  ASSERT_EQ(nodes.wait(60.0), 0) << read_text(out);
  EXPECT_EQ(read_text(out), "/itasc_sim\n/robot_state_publisher\n/itasc\n");
}

TEST_F(RosLaunchTest, RunsTheDrawerApplicationOnTheSimulatedRobot) {
  // The shipped launch file on a copy of the application whose driver tolerates the stalls of a
  // shared test machine (the fault tests cover the timeout).
  ModelCopy app("examples/02_open_drawer", "drawer_launch");
  ASSERT_EQ(app.replace("pr2driver_ros.lua", "driver.period = 0.01",
                        "driver.period = 0.01\ndriver.timeout_periods = 100"),
            1);
  RobotDouble tf_listener;  // records /tf; publishes no joints
  ASSERT_TRUE(tf_listener.start({"--joints", ""}, master_.dir()));
  ChildProcess launch;
  const std::string out = master_.dir() + "/launch.out";
  ASSERT_TRUE(launch.start(
      {"roslaunch", launch_file(), "app:=" + app.path("app_ros.lua"), "speed:=2"}, out));
  const int status = launch.wait(120.0);
  if (status < 0) launch.stop(2);
  const RobotRecord rec = tf_listener.stop();
  const std::string text = read_text(out);
  ASSERT_EQ(status, 0) << text;
  EXPECT_THAT(text, ::testing::HasSubstr("driver itasc::RosDriver"));
  EXPECT_THAT(
      text, ::testing::HasSubstr("completed: drawer_opening reached its final state root.stopped"));
  // The run is required: its end stopped the simulated robot and robot_state_publisher.
  EXPECT_THAT(text, ::testing::HasSubstr("REQUIRED process [itasc-3] has died"));
  EXPECT_THAT(text, ::testing::HasSubstr("itasc sim-node: stopped after"));

  auto has = [&](const std::string& child, const std::string& parent) {
    return std::any_of(rec.tfs.begin(), rec.tfs.end(), [&](const RobotRecord::Tf& t) {
      return t.child == child && t.parent == parent;
    });
  };
  // robot_state_publisher's moving links (from the joint states the simulated robot publishes),
  // under the root link the driver places in the world, beside the driver's own frames.
  EXPECT_TRUE(has("torso_lift_link", "base_link")) << rec.tfs.size() << " transforms";
  EXPECT_TRUE(has("r_elbow_flex_link", "r_upper_arm_link"));
  EXPECT_TRUE(has("base_footprint", "world"));
  EXPECT_TRUE(has("itasc/pr2/r_gripper_tool_frame", "world"));
}

TEST(RosSimNode, AppWhoseDriverIsNoRosDriverIsRefusedNamingIt) {
  ChildProcess sim;
  const std::string out = ::testing::TempDir() + "/sim_app.out";
  ASSERT_TRUE(sim.start(
      {itasc_binary(), "sim-node", "--app", source_dir() + "/examples/02_open_drawer/app.lua"},
      out));
  EXPECT_EQ(sim.wait(60.0), 1);
  EXPECT_EQ(read_text(out), "itasc sim-node: --app " + source_dir() +
                                "/examples/02_open_drawer/app.lua: its driver is "
                                "itasc::SimulationDriver, not itasc::RosDriver (the simulated "
                                "robot plays what a RosDriver talks to)\n");
}

}  // namespace
}  // namespace itasc::testing
