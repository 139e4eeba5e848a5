// The drawer application in physics, judged from the log of `itasc run` as a user would judge
// it: examples/02_open_drawer copied and its Driver's type changed to itasc::MujocoDriver (one
// word), and the HQP variant (the Solver's type changed too). The gripper reaches the handle
// before the grasp, the weld holds while the arm pulls the drawer open against its friction, no
// joint leaves its limits, the application ends in its final state, and the velocity tracking
// under dynamics is in the log and the summary.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "../runtime/run_log.hpp"
#include "itasc/core/source.hpp"
#include "itasc/kinematics/model.hpp"
#include "support.hpp"

namespace {

namespace fs = std::filesystem;
using itasc::testing::ModelCopy;

using Log = itasc::testing::RunLog;  // the log read by column name, as the runtime tests do

struct Outcome {
  int exit_code = -1;
  std::string output;
  Log log;
  double cpu = 0.0;  // s of CPU time of the itasc process
};

Outcome run(const ModelCopy& app, const std::string& args = "") {
  const std::string log = (app.root() / "log.csv").string();
  const std::string out = (app.root() / "out.txt").string();
  const std::string cmd = itasc::testing::itasc_binary() + " run " + app.path("app.lua") +
                          " --log " + log + " " + args + " > " + out + " 2>&1";
  rusage before{}, after{};
  getrusage(RUSAGE_CHILDREN, &before);
  Outcome o;
  const int status = std::system(cmd.c_str());
  getrusage(RUSAGE_CHILDREN, &after);
  auto seconds = [](const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; };
  o.cpu = seconds(after.ru_utime) + seconds(after.ru_stime) - seconds(before.ru_utime) -
          seconds(before.ru_stime);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.output = itasc::read_file(out).value_or("");
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = itasc::testing::split_csv(line);
  for (std::size_t i = 0; i < header.size(); ++i) o.log.column[header[i]] = i;
  while (std::getline(in, line)) o.log.rows.push_back(itasc::testing::split_csv(line));
  return o;
}

// examples/02_open_drawer with its driver's type changed: the one edit a user makes.
void use_mujoco(ModelCopy& app) {
  ASSERT_EQ(app.replace("pr2driver.lua", "type = \"itasc::SimulationDriver\"",
                        "type = \"itasc::MujocoDriver\""),
            1);
}

void check_drawer_in_physics(const ModelCopy& app, const std::string& what) {
  const Outcome o = run(app);
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const Log& log = o.log;
  ASSERT_GT(log.rows.size(), 1000u) << o.output;
  EXPECT_NE(o.output.find("driver itasc::MujocoDriver"), std::string::npos) << o.output;
  const std::size_t last = log.rows.size() - 1;
  const std::string drawer = "object[upper_drawer.upper_drawer_joint]";

  // Reached before the grasp; the weld closed (e_grasped, no e_grasp_failed).
  const std::size_t grasp = log.find_event("e_grasp");
  ASSERT_LT(grasp, log.rows.size()) << "no e_grasp\n" << o.output;
  const double reach_pos = log.num(grasp, "pull_drawer_handle.distance");
  const double reach_rot = log.num(grasp, "pull_drawer_handle.angle");
  EXPECT_LT(reach_pos, 0.002) << what;
  EXPECT_LT(reach_rot, 0.02) << what;
  EXPECT_LE(log.find_event("e_grasped"), grasp + 1) << o.output;
  EXPECT_EQ(log.find_event("e_grasp_failed"), log.rows.size()) << o.output;
  // The drawer, measured by the physics, did not move before the arm held it.
  for (std::size_t i = 0; i < grasp; ++i) ASSERT_LT(std::abs(log.num(i, drawer)), 1e-9) << i;

  // Pulling: the weld keeps the gripper on the handle until the release.
  const std::size_t release = log.find_event("e_release", grasp);
  ASSERT_LT(release, log.rows.size()) << "never released\n" << o.output;
  double worst_on_handle = 0.0;
  for (std::size_t i = grasp; i < release; ++i) {
    worst_on_handle = std::max(worst_on_handle, log.num(i, "pull_drawer_handle.distance"));
  }
  EXPECT_LT(worst_on_handle, 0.005) << what;
  const double opened = log.num(last, drawer);
  EXPECT_GE(opened, 0.30) << what;

  // Joint limits: every measured joint position inside the URDF's limits, every cycle.
  itasc::Diagnostics d;
  const auto pr2 =
      itasc::kinematics::load_urdf_file(itasc::testing::source_path("robots/pr2.urdf"), d);
  ASSERT_TRUE(pr2);
  const std::vector<std::string> names = pr2->q_names();
  double worst_margin = INFINITY;
  double worst_tracking = 0.0;
  for (std::size_t j = 0; j < names.size(); ++j) {
    const std::size_t c = log.col("q[pr2." + names[j] + "]");
    const std::size_t cmd = log.col("qdot[pr2." + names[j] + "]");
    const std::size_t meas = log.col("qdot_measured[pr2." + names[j] + "]");
    const double lo = pr2->lower_limits()[j], hi = pr2->upper_limits()[j];
    for (std::size_t i = 0; i < log.rows.size(); ++i) {
      const double q = std::strtod(log.rows[i][c].c_str(), nullptr);
      ASSERT_GE(q, lo) << names[j];
      ASSERT_LE(q, hi) << names[j];
      if (std::isfinite(lo)) worst_margin = std::min({worst_margin, q - lo, hi - q});
      // The measured velocity answers the previous cycle's command.
      if (i > 0) {
        worst_tracking =
            std::max(worst_tracking, std::abs(std::strtod(log.rows[i][meas].c_str(), nullptr) -
                                              std::strtod(log.rows[i - 1][cmd].c_str(), nullptr)));
      }
    }
  }
  EXPECT_EQ(log.num(last, "clamps"), 0.0);
  // Dynamics: the robot does not follow the commands exactly, and the summary says how far.
  EXPECT_GT(worst_tracking, 1e-3);
  EXPECT_LT(worst_tracking, 1.0);
  EXPECT_NE(o.output.find("velocity tracking (measured - commanded), rms / largest:\n"
                          "  pr2.torso_lift_joint"),
            std::string::npos)
      << o.output;
  EXPECT_NE(o.output.find("\n  pr2.r_elbow_flex_joint"), std::string::npos) << o.output;

  EXPECT_EQ(log.text(last, "state[application]"), "root.stopped");
  EXPECT_NE(o.output.find("completed: drawer_opening reached its final state root.stopped"),
            std::string::npos)
      << o.output;
  const double simulated = log.num(last, "time");
  std::printf(
      "[ measured ] %s on MuJoCo: reached the handle at t=%.3f s within %.4f mm and %.5f rad; "
      "pulled the drawer open %.4f m, the gripper at most %.4f mm off the handle; closest joint "
      "to a limit %.4f; largest velocity tracking error %.4f; ended in root.stopped at t=%.3f s; "
      "%.1f s of CPU with the log (%.0fx real time)\n",
      what.c_str(), log.num(grasp, "time"), reach_pos * 1e3, reach_rot, opened,
      worst_on_handle * 1e3, worst_margin, worst_tracking, simulated, o.cpu, simulated / o.cpu);
}

TEST(DrawerPhysics, OneWordRunsTheDrawerApplicationOnMujoco) {
  ModelCopy app("examples/02_open_drawer", "drawer_mujoco");
  use_mujoco(app);
  check_drawer_in_physics(app, "WDLS");
}

TEST(DrawerPhysics, TheHqpVariantOpensTheDrawerOnMujocoToo) {
  ModelCopy app("examples/02_open_drawer", "drawer_mujoco_hqp");
  use_mujoco(app);
  ASSERT_EQ(app.replace("itasc.lua", "type=\"iTaSC::WDLSPriorVelSolver\"",
                        "type=\"itasc::HQPVelSolver\""),
            1);
  check_drawer_in_physics(app, "HQP");
}

// The door application (tests/variants/door.txt) in physics: the weld holds the gripper on the
// door's handle and the arm swings the door about its hinge, against the hinge's friction.
TEST(DrawerPhysics, TheDoorApplicationSwingsTheDoorOpenOnMujoco) {
  ModelCopy app("examples/02_open_drawer", "door_mujoco");
  use_mujoco(app);
  ASSERT_EQ(
      app.apply(
          itasc::read_file(itasc::testing::source_path("tests/variants/door.txt")).value_or("-")),
      "");
  const Outcome o = run(app);
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const Log& log = o.log;
  const std::size_t last = log.rows.size() - 1;
  const std::string door = "object[upper_drawer.door_joint]";
  const std::size_t grasp = log.find_event("e_grasp");
  ASSERT_LT(grasp, log.rows.size()) << o.output;
  EXPECT_LT(log.num(grasp, "pull_drawer_handle.distance"), 0.002);
  EXPECT_LE(log.find_event("e_grasped"), grasp + 1) << o.output;
  for (std::size_t i = 0; i < grasp; ++i) ASSERT_LT(std::abs(log.num(i, door)), 1e-9) << i;
  const std::size_t release = log.find_event("e_release", grasp);
  ASSERT_LT(release, log.rows.size()) << o.output;
  double worst_on_handle = 0.0;
  for (std::size_t i = grasp; i < release; ++i) {
    worst_on_handle = std::max(worst_on_handle, log.num(i, "pull_drawer_handle.distance"));
  }
  EXPECT_LT(worst_on_handle, 0.005);
  // Measured by the physics: opened 60 degrees or more, the drawer untouched.
  EXPECT_GE(log.num(last, door), 60.0 * M_PI / 180.0);
  EXPECT_LT(std::abs(log.num(last, "object[upper_drawer.upper_drawer_joint]")), 1e-6);
  itasc::Diagnostics d;
  const auto pr2 =
      itasc::kinematics::load_urdf_file(itasc::testing::source_path("robots/pr2.urdf"), d);
  ASSERT_TRUE(pr2);
  const std::vector<std::string> names = pr2->q_names();
  for (std::size_t j = 0; j < names.size(); ++j) {
    const std::size_t c = log.col("q[pr2." + names[j] + "]");
    for (std::size_t i = 0; i < log.rows.size(); ++i) {
      const double q = std::strtod(log.rows[i][c].c_str(), nullptr);
      ASSERT_GE(q, pr2->lower_limits()[j]) << names[j];
      ASSERT_LE(q, pr2->upper_limits()[j]) << names[j];
    }
  }
  EXPECT_EQ(log.text(last, "state[application]"), "root.stopped");
  std::printf(
      "[ measured ] door on MuJoCo: opened %.1f degrees, the gripper at most %.4f mm off the "
      "handle; root.stopped at t=%.3f s\n",
      log.num(last, door) * 180.0 / M_PI, worst_on_handle * 1e3, log.num(last, "time"));
}

// A property the driver does not have, or a joint the robot does not have, is found by
// `itasc check`, at the line of the driver file, before anything runs.
TEST(DrawerPhysics, CheckFindsAMisspelledJointInTheDriverFile) {
  ModelCopy app("examples/02_open_drawer", "drawer_mujoco_check");
  use_mujoco(app);
  ASSERT_EQ(app.replace("pr2driver.lua", "grasp_distance = 0.005,",
                        "grasp_distance = 0.005,\n  force_limits = { r_elbow_flex_jiont = 20 },"),
            1);
  const std::string out = (app.root() / "check.txt").string();
  const int status = std::system(
      (itasc::testing::itasc_binary() + " check " + app.path("app.lua") + " > " + out + " 2>&1")
          .c_str());
  const std::string text = itasc::read_file(out).value_or("");
  EXPECT_NE(WEXITSTATUS(status), 0) << text;
  EXPECT_NE(text.find("no moving joint 'r_elbow_flex_jiont' in the scene's robots"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("did you mean 'r_elbow_flex_joint'?"), std::string::npos) << text;
}

}  // namespace
