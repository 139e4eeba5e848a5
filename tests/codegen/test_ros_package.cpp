// --target ros, as a user gets it: the drawer example with its driver's type changed to
// itasc::RosDriver is generated as a ROS 1 package, the node built against the package installed
// in a temporary prefix, and `roslaunch <pkg> <pkg>.launch sim:=true` run against this test's own
// rosmaster (a free loopback port): robot_state_publisher with the URDF on robot_description, the
// simulated robot (`itasc sim-node` from the prefix) and the node. The run is judged from the
// node's log as the built-in simulation's is: the handle reached within 2 mm before the grasp,
// the gripper within 5 mm of it while pulling, the drawer open 0.30 m or more, every joint inside
// its URDF limits, the final state reached. Gripper and handle poses from the URDFs' forward
// kinematics at the logged q and drawer joint.
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "fixture.hpp"
#include "itasc/codegen/deployment.hpp"
#include "itasc/drivers/ros.hpp"
#include "itasc/kinematics/model.hpp"
#include "ros_harness.hpp"
#include "support.hpp"

namespace itasc::codegen::testing {
namespace {

// The model names itasc::RosDriver: this program knows it as the `itasc` binary does.
const runtime::RegisterBuiltin kRosDriver(&drivers::ros_driver_type);

// An entity's kinematics placed where the model's scene puts it.
struct Placed {
  kinematics::KinematicModel model;
  std::unique_ptr<kinematics::Data> data;
};

Placed place(const model::Model& m, const Deployment& d, std::string_view name) {
  const EntityFacts* facts = nullptr;
  for (const auto* list : {&d.robots, &d.objects}) {
    for (const EntityFacts& e : *list) {
      if (e.component.name == name) facts = &e;
    }
  }
  EXPECT_NE(facts, nullptr) << name;
  Diagnostics diags;
  auto model = kinematics::load_urdf_file(facts ? facts->urdf : "", diags);
  EXPECT_TRUE(model) << render(diags);
  Placed p{std::move(*model), nullptr};
  p.data = std::make_unique<kinematics::Data>(p.model);
  for (const model::ScenePlacement& s : m.scene) {
    if (s.entity.name != name) continue;
    Eigen::Matrix3d R;
    R << s.rotation[0], s.rotation[1], s.rotation[2], s.rotation[3], s.rotation[4], s.rotation[5],
        s.rotation[6], s.rotation[7], s.rotation[8];
    p.data->world_T_root.linear() = R;
    p.data->world_T_root.translation() << s.position[0], s.position[1], s.position[2];
  }
  return p;
}

TEST(RosTarget, RoslaunchOfTheGeneratedPackageOpensTheDrawer) {
  itasc::testing::ModelCopy copy("examples/02_open_drawer", "codegen_ros");
  // One word: the same application on a ROS robot; the robot publishes every 10 ms, and a shared
  // test machine may stall a process longer than the default 10 periods.
  ASSERT_EQ(copy.replace("pr2driver.lua", "\"itasc::SimulationDriver\"", "\"itasc::RosDriver\""),
            1);
  ASSERT_EQ(copy.replace("pr2driver.lua", "grasp_distance = 0.005,",
                         "grasp_distance = 0.005, period = 0.01, timeout_periods = 100,"),
            1);
  TempDir tmp;
  const fs::path pkg = tmp.path() / "drawer_opening";
  CmdRun r = itasc("generate " + copy.path("app.lua") + " --target ros -o " + pkg.string());
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"package.xml", "launch/drawer_opening.launch", "urdf/pr2.urdf",
                        "scripts/sim_robot", "main.cpp", "CMakeLists.txt"}) {
    EXPECT_TRUE(fs::exists(pkg / f)) << f;
  }
  const std::string launcher =
      shell("command -v ccache").status == 0 ? " -DCMAKE_CXX_COMPILER_LAUNCHER=ccache" : "";
  r = shell("cmake -S " + pkg.string() + " -B " + (pkg / "build").string() +
            " -G Ninja -DCMAKE_PREFIX_PATH=" + prefix() + launcher +
            " > /dev/null && cmake --build " + (pkg / "build").string());
  ASSERT_EQ(r.status, 0) << r.out;

  itasc::testing::RosMaster master;
  std::string error;
  ASSERT_TRUE(master.start(error)) << error;
  // roslaunch finds the package by ROS_PACKAGE_PATH; its sim_robot runs the installed itasc.
  setenv("ROS_PACKAGE_PATH", tmp.path().c_str(), 1);
  setenv("ITASC", (fs::path(prefix()) / "bin" / "itasc").c_str(), 1);
  const fs::path log = tmp.path() / "run.csv";
  itasc::testing::ChildProcess launch;
  ASSERT_TRUE(launch.start(
      {"roslaunch", "drawer_opening", "drawer_opening.launch", "sim:=true",
       "sim_args:=--speed 2 --split 3 --shuffle 5", "args:=--quiet --log " + log.string()},
      master.dir() + "/launch.log"));
  const int status = launch.wait(150.0);
  if (status < 0) launch.stop(2);
  const std::string out = itasc::testing::read_text(master.dir() + "/launch.log");
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("completed: drawer_opening reached its final state root.stopped"),
            std::string::npos)
      << out;
  // robot_state_publisher ran beside it, given the URDF (it dies at once without one).
  EXPECT_NE(out.find("pr2/robot_state_publisher"), std::string::npos) << out;
  EXPECT_EQ(out.find("robot_state_publisher-1] process has died"), std::string::npos) << out;

  // The run, judged from its log.
  Diagnostics diags;
  const auto m = load_verified(copy.path("app.lua"), diags);
  ASSERT_TRUE(m) << render(diags);
  const auto d = read_deployment(*m, diags);
  ASSERT_TRUE(d) << render(diags);
  Placed pr2 = place(*m, *d, "pr2"), cupboard = place(*m, *d, "upper_drawer");
  const auto tool = pr2.model.frame_index("r_gripper_tool_frame");
  const auto handle = cupboard.model.frame_index("handle");
  ASSERT_TRUE(tool && handle);
  const Csv csv = read_csv(log);
  ASSERT_GT(csv.rows.size(), 1000u);
  const std::size_t drawer = csv.col("object[upper_drawer.upper_drawer_joint]");
  const std::size_t itasc_state = csv.col("state[itasc]");
  std::vector<std::size_t> q_cols;
  for (const std::string& j : pr2.model.q_names()) q_cols.push_back(csv.col("q[pr2." + j + "]"));
  Eigen::VectorXd q(pr2.model.nq()), qd(cupboard.model.nq());
  double at_grasp = -1.0, while_pulling = 0.0, opened = 0.0;
  std::size_t pulling = 0;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    for (int j = 0; j < pr2.model.nq(); ++j) {
      q[j] = csv.num(i, q_cols[static_cast<std::size_t>(j)]);
      ASSERT_GE(q[j], pr2.model.lower_limits()[j]) << pr2.model.q_names()[j] << " row " << i;
      ASSERT_LE(q[j], pr2.model.upper_limits()[j]) << pr2.model.q_names()[j] << " row " << i;
    }
    qd.setZero();
    qd[0] = csv.num(i, drawer);
    opened = std::max(opened, qd[0]);
    ASSERT_TRUE(kinematics::forward_kinematics(pr2.model, *pr2.data, q).ok());
    ASSERT_TRUE(kinematics::forward_kinematics(cupboard.model, *cupboard.data, qd).ok());
    const double dist = (kinematics::frame_pose(*pr2.data, *tool).translation() -
                         kinematics::frame_pose(*cupboard.data, *handle).translation())
                            .norm();
    const std::string& state = csv.rows[i][itasc_state];
    if (state == "root.running.opening") {
      if (at_grasp < 0.0) at_grasp = dist;
      while_pulling = std::max(while_pulling, dist);
      ++pulling;
    }
  }
  std::cout << "at the grasp " << at_grasp * 1e3 << " mm from the handle, at most "
            << while_pulling * 1e3 << " mm while pulling, drawer open " << opened << " m\n";
  EXPECT_GT(pulling, 100u);
  EXPECT_GE(at_grasp, 0.0);
  EXPECT_LT(at_grasp, 0.002);
  EXPECT_LT(while_pulling, 0.005);
  EXPECT_GE(opened, 0.30);
  EXPECT_EQ(csv.rows.back()[csv.col("state[application]")], "root.stopped");
}

TEST(RosTarget, AModelWhoseDriverIsNotTheRosDriverIsRefusedWithTheOneWordToChange) {
  TempDir tmp;
  const CmdRun r = itasc("generate examples/02_open_drawer/app.lua --target ros -o " +
                         (tmp.path() / "out").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("examples/02_open_drawer/app.lua:37: err@ app.drivers[1]: --target ros runs "
                       "the application with itasc::RosDriver, but its driver is "
                       "itasc::SimulationDriver\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("help: change the driver's type to \"itasc::RosDriver\"; its other "
                       "properties keep their meaning"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(tmp.path() / "out"));
}

}  // namespace
}  // namespace itasc::codegen::testing
