// Acceptance of the running example, measured from the log of `itasc run` (the user's command):
// the gripper reaches the handle before the grasp, the drawer opens, the gripper stays on the
// handle while pulling, no joint leaves its limits, and the application ends in its final state.
// The same for the left-arm and HQP variants, made from the example by one edit each.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/kinematics/model.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

namespace fs = std::filesystem;

struct Log {
  std::vector<std::string> header;
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<std::string>> rows;

  std::size_t col(const std::string& name) const {
    const auto it = column.find(name);
    if (it == column.end()) {
      ADD_FAILURE() << "no column " << name;
      return 0;
    }
    return it->second;
  }
  double num(std::size_t row, const std::string& name) const {
    return std::strtod(rows[row][col(name)].c_str(), nullptr);
  }
  const std::string& text(std::size_t row, const std::string& name) const {
    return rows[row][col(name)];
  }
};

std::vector<std::string> split(const std::string& line) {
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
  log.header = split(line);
  for (std::size_t i = 0; i < log.header.size(); ++i) log.column[log.header[i]] = i;
  while (std::getline(in, line)) log.rows.push_back(split(line));
  return log;
}

struct Outcome {
  int exit_code = -1;
  std::string output;
  Log log;
};

Outcome run(const std::string& app, const std::string& name) {
  const char* bin = std::getenv("ITASC_BINARY");
  EXPECT_NE(bin, nullptr) << "ITASC_BINARY not set";
  const fs::path dir = fs::temp_directory_path();
  const std::string tag = "itasc_" + std::to_string(getpid()) + "_" + name;
  const std::string log = (dir / (tag + ".csv")).string();
  const std::string out = (dir / (tag + ".out")).string();
  const std::string cmd =
      std::string(bin ? bin : "itasc") + " run " + app + " --log " + log + " > " + out + " 2>&1";
  Outcome o;
  const int status = std::system(cmd.c_str());
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.output = read_file(out).value_or("");
  o.log = read_log(log);
  fs::remove(log);
  fs::remove(out);
  return o;
}

// Joint limits: every joint inside the URDF's limits at every cycle, and the simulation never
// had to clamp one (the controller itself kept them inside). Returns the closest approach.
double expect_within_joint_limits(const Log& log) {
  Diagnostics d;
  const auto pr2 = kinematics::load_urdf_file("robots/pr2.urdf", d);
  EXPECT_TRUE(pr2);
  if (!pr2) return 0.0;
  const std::vector<std::string> names = pr2->q_names();
  double worst_margin = INFINITY;
  for (std::size_t j = 0; j < names.size(); ++j) {
    const std::size_t c = log.col("q[pr2." + names[j] + "]");
    const double lo = pr2->lower_limits()[j], hi = pr2->upper_limits()[j];
    for (const auto& row : log.rows) {
      const double q = std::strtod(row[c].c_str(), nullptr);
      if (q < lo || q > hi) {
        ADD_FAILURE() << names[j] << " = " << q << " outside [" << lo << ", " << hi << "]";
        return 0.0;
      }
      if (std::isfinite(lo)) worst_margin = std::min({worst_margin, q - lo, hi - q});
    }
  }
  EXPECT_EQ(log.num(log.rows.size() - 1, "clamps"), 0.0);
  return worst_margin;
}

// The acceptance criteria of the running example (issue 6), with the numbers printed.
void check_drawer_run(const std::string& app, const std::string& name, const std::string& arm) {
  const Outcome o = run(app, name);
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const Log& log = o.log;
  ASSERT_GT(log.rows.size(), 1000u) << o.output;

  // The grasp: the cycle whose events hold e_grasp.
  std::size_t grasp = 0;
  for (std::size_t i = 0; i < log.rows.size() && grasp == 0; ++i) {
    if (log.text(i, "events").find("e_grasp") != std::string::npos) grasp = i;
  }
  ASSERT_GT(grasp, 0u) << "no e_grasp in the log\n" << o.output;
  // Reached before the grasp: the tool frame on the handle frame.
  const double reach_pos = log.num(grasp, "pull_drawer_handle.distance");
  const double reach_rot = log.num(grasp, "pull_drawer_handle.angle");
  EXPECT_LT(reach_pos, 0.002) << arm;
  EXPECT_LT(reach_rot, 0.02) << arm;
  EXPECT_NE((log.text(grasp, "events") + log.text(grasp + 1, "events")).find("e_grasped"),
            std::string::npos)
      << "the simulation did not attach the drawer";
  // The arm the model names is the one that moved.
  for (const char* side : {"r", "l"}) {
    const std::string c = std::string("q[pr2.") + side + "_elbow_flex_joint]";
    const double travel = std::abs(log.num(log.rows.size() - 1, c) - log.num(0, c));
    if (arm[0] == side[0]) {
      EXPECT_GT(travel, 0.1) << c;
    } else {
      EXPECT_LT(travel, 0.01) << c;
    }
  }

  // Pulling: from the grasp to the release, the gripper stays on the handle.
  double worst_on_handle = 0.0, opened = 0.0;
  std::size_t release = 0;
  for (std::size_t i = grasp; i < log.rows.size(); ++i) {
    if (log.text(i, "events").find("e_release") != std::string::npos) {
      release = i;
      break;
    }
    worst_on_handle = std::max(worst_on_handle, log.num(i, "pull_drawer_handle.distance"));
  }
  ASSERT_GT(release, grasp) << "never released\n" << o.output;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    opened = std::max(opened, log.num(i, "object[upper_drawer.upper_drawer_joint]"));
  }
  EXPECT_LT(worst_on_handle, 0.005) << arm;
  EXPECT_GE(opened, 0.30) << arm;

  const double worst_margin = expect_within_joint_limits(log);

  // The application ends in its final state.
  EXPECT_EQ(log.text(log.rows.size() - 1, "state[application]"), "root.stopped");
  EXPECT_NE(o.output.find("completed: drawer_opening reached its final state root.stopped"),
            std::string::npos)
      << o.output;

  std::printf(
      "[ measured ] %s arm: reached the handle at t=%.3f s within %.4f mm and %.5f rad; pulled "
      "the drawer open %.4f m, the gripper at most %.4f mm off the handle; closest joint to a "
      "limit %.4f; ended in root.stopped at t=%.3f s\n",
      arm.c_str(), log.num(grasp, "time"), reach_pos * 1e3, reach_rot, opened,
      worst_on_handle * 1e3, worst_margin, log.num(log.rows.size() - 1, "time"));
}

TEST(OpenDrawer, RightArmReachesGraspsAndPullsTheDrawerOpen) {
  check_drawer_run("examples/02_open_drawer/app.lua", "open_drawer", "right");
}

TEST(OpenDrawer, LeftArmDoesTheSameWithOneWordChanged) {
  // The example with one word changed, r_gripper_tool_frame -> l_gripper_tool_frame (itasc.lua
  // names the gripper once).
  itasc::testing::ModelCopy left("examples/02_open_drawer", "open_drawer_left");
  ASSERT_EQ(
      left.replace("itasc.lua", "\"pr2.r_gripper_tool_frame\"", "\"pr2.l_gripper_tool_frame\""), 1);
  check_drawer_run(left.path("app.lua"), "open_drawer_left", "left");
}

TEST(OpenDrawer, HqpSolverDoesTheSameWithTheSolverTypeChanged) {
  // The example with one line changed: the Solver's type.
  itasc::testing::ModelCopy hqp("examples/02_open_drawer", "open_drawer_hqp");
  ASSERT_EQ(hqp.replace("itasc.lua", "type=\"iTaSC::WDLSPriorVelSolver\"",
                        "type=\"itasc::HQPVelSolver\""),
            1);
  check_drawer_run(hqp.path("app.lua"), "open_drawer_hqp", "right (HQP)");
}

// How many lines of `file` differ between the shipped example and a derived copy (the count the
// README states beside the paper's claim); -1 when the number of lines differs.
int changed_lines(const std::string& file, const itasc::testing::ModelCopy& copy) {
  std::istringstream a(read_file("examples/02_open_drawer/" + file).value_or("")),
      b(read_file(copy.path(file)).value_or(""));
  std::string la, lb;
  int changed = 0;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(a, la)),
               gb = static_cast<bool>(std::getline(b, lb));
    if (ga != gb) return -1;
    if (!ga) return changed;
    if (la != lb) ++changed;
  }
}

TEST(OpenDrawer, RimVariantGripsTheRimWithOneLineChanged) {
  // Paper section VI, "the drawer has a rim that is easier to grip": the handle task's o1 becomes
  // the cupboard's rim frame (robots/cupboard.urdf), nothing else. The grasp, the pull and the
  // acceptance are the drawer example's; pull_drawer_handle keeps its name and now measures the
  // gripper against the rim.
  itasc::testing::ModelCopy rim("examples/02_open_drawer", "open_drawer_rim");
  ASSERT_EQ(rim.replace("itasc.lua", "o1 = \"upper_drawer.handle\"", "o1 = \"upper_drawer.rim\""),
            1);
  const int changed = changed_lines("itasc.lua", rim);
  EXPECT_EQ(changed, 1);
  std::printf("[ measured ] rim variant: %d line changed (itasc.lua, o1)\n", changed);
  check_drawer_run(rim.path("app.lua"), "open_drawer_rim", "right (rim)");
}

TEST(OpenDrawer, SimulatedDoorTurnsAboutItsHingeWithTheGrippingHand) {
  // The built-in simulation with a revolute object joint: the drawer example with o1 on the
  // cupboard's door handle (robots/cupboard.urdf), so that the grasp holds the door and the pull
  // (0.35 m straight back) swings it. Not yet the paper's door application (that changes the
  // VKC to constrain the angle about the pivot): this checks only what the simulation does.
  itasc::testing::ModelCopy door("examples/02_open_drawer", "open_drawer_door");
  ASSERT_EQ(door.replace("itasc.lua", "o1 = \"upper_drawer.handle\"",
                         "o1 = \"upper_drawer.door_handle\""),
            1);
  const Outcome o = run(door.path("app.lua"), "open_drawer_door");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const Log& log = o.log;
  std::size_t grasp = 0;
  for (std::size_t i = 0; i < log.rows.size() && grasp == 0; ++i) {
    if (log.text(i, "events").find("e_grasp") != std::string::npos) grasp = i;
  }
  ASSERT_GT(grasp, 0u) << o.output;
  EXPECT_LT(log.num(grasp, "pull_drawer_handle.distance"), 0.002);

  // Where the tool frame is, from the logged joints: the PR2 stands at the origin, the cupboard
  // at (0.8, 0, 0), so the hinge is the vertical through (0.8, -0.3).
  Diagnostics d;
  const auto pr2 = kinematics::load_urdf_file("robots/pr2.urdf", d);
  ASSERT_TRUE(pr2);
  kinematics::Data data(*pr2);
  const int tool = *pr2->frame_index("r_gripper_tool_frame");
  const std::vector<std::string> names = pr2->q_names();
  const auto tool_at = [&](std::size_t row) -> Eigen::Vector2d {
    Eigen::VectorXd q(pr2->nq());
    for (int j = 0; j < pr2->nq(); ++j) {
      q[j] = log.num(row, "q[pr2." + names[static_cast<std::size_t>(j)] + "]");
    }
    EXPECT_TRUE(kinematics::forward_kinematics(*pr2, data, q).ok());
    const Eigen::Vector3d p = data.frame_pose[static_cast<std::size_t>(tool)].translation();
    return Eigen::Vector2d(p.x() - 0.8, p.y() + 0.3);
  };
  // Before the grasp the door stays shut; from the grasp on its angle is the angle the tool
  // frame turned about the hinge since the grasp, the drawer untouched.
  const std::string angle = "object[upper_drawer.door_joint]";
  for (std::size_t i = 0; i <= grasp; i += 100) EXPECT_EQ(log.num(i, angle), 0.0) << i;
  const Eigen::Vector2d at_grasp = tool_at(grasp);
  double worst = 0.0, opened = 0.0;
  for (std::size_t i = grasp + 1; i < log.rows.size(); i += 50) {
    const Eigen::Vector2d now = tool_at(i);
    const double turned =
        std::atan2(at_grasp.x() * now.y() - at_grasp.y() * now.x(), at_grasp.dot(now));
    worst = std::max(worst, std::abs(log.num(i, angle) - std::clamp(turned, 0.0, 1.75)));
    opened = std::max(opened, log.num(i, angle));
    EXPECT_EQ(log.num(i, "object[upper_drawer.upper_drawer_joint]"), 0.0);
  }
  EXPECT_LT(worst, 1e-3);
  // Pulled 0.35 m straight back from 0.4 m off the hinge: about atan(0.35 / 0.4), 41 degrees.
  EXPECT_GT(opened, 0.5);
  EXPECT_LE(opened, 1.75);
  std::printf(
      "[ measured ] door in the simulation: opened %.4f rad, at most %.2e rad from the angle "
      "the gripper turned about the hinge\n",
      opened, worst);
}

// Paper section VI, "in case the drawer doesn't slide but swivels open like a door": the
// cupboard's hinged door (robots/cupboard.urdf), opened with the pull task's VKC in cylindrical
// coordinates about the hinge, so that the pull constrains the angle about the pivot and the chain
// keeps the gripper on the arc. The edits, and why each, are tests/variants/door.txt.
TEST(OpenDrawer, DoorApplicationSwingsTheDoorOpenWithTheVkcAboutThePivot) {
  itasc::testing::ModelCopy door("examples/02_open_drawer", "open_door");
  ASSERT_EQ(
      door.apply(read_file(itasc::testing::source_path("tests/variants/door.txt")).value_or("-")),
      "");
  int changed = 0;
  for (const char* f : {"itasc.lua", "tasks.lua", "open_drawer_traj_gen.cpf"}) {
    const int c = changed_lines(f, door);
    ASSERT_GE(c, 0) << f;
    changed += c;
  }
  EXPECT_EQ(changed, 5);
  const Outcome o = run(door.path("app.lua"), "open_door");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const Log& log = o.log;
  std::size_t grasp = 0, release = 0;
  for (std::size_t i = 0; i < log.rows.size() && grasp == 0; ++i) {
    if (log.text(i, "events").find("e_grasp") != std::string::npos) grasp = i;
  }
  ASSERT_GT(grasp, 0u) << o.output;
  for (std::size_t i = grasp; i < log.rows.size() && release == 0; ++i) {
    if (log.text(i, "events").find("e_release") != std::string::npos) release = i;
  }
  ASSERT_GT(release, grasp) << o.output;

  // Gripper and door handle from the URDFs at the logged joints and door angle (the PR2 at the
  // origin, the cupboard at (0.8, 0, 0)), not from the engine's own measure.
  Diagnostics d;
  const auto pr2 = kinematics::load_urdf_file("robots/pr2.urdf", d);
  const auto cupboard = kinematics::load_urdf_file("robots/cupboard.urdf", d);
  ASSERT_TRUE(pr2 && cupboard);
  kinematics::Data pd(*pr2), cd(*cupboard);
  cd.world_T_root.translation() << 0.8, 0.0, 0.0;
  const int tool = *pr2->frame_index("r_gripper_tool_frame");
  const int handle = *cupboard->frame_index("door_handle");
  const std::vector<std::string> names = pr2->q_names();
  const auto gap = [&](std::size_t row) {
    Eigen::VectorXd q(pr2->nq()), qc(cupboard->nq());
    for (int j = 0; j < pr2->nq(); ++j) {
      q[j] = log.num(row, "q[pr2." + names[static_cast<std::size_t>(j)] + "]");
    }
    for (int j = 0; j < cupboard->nq(); ++j) {
      qc[j] = log.num(
          row, "object[upper_drawer." + cupboard->q_names()[static_cast<std::size_t>(j)] + "]");
    }
    EXPECT_TRUE(kinematics::forward_kinematics(*pr2, pd, q).ok());
    EXPECT_TRUE(kinematics::forward_kinematics(*cupboard, cd, qc).ok());
    return (pd.frame_pose[static_cast<std::size_t>(tool)].translation() -
            cd.frame_pose[static_cast<std::size_t>(handle)].translation())
        .norm();
  };
  EXPECT_LT(gap(grasp), 0.002);
  double worst = 0.0, opened = 0.0;
  for (std::size_t i = grasp; i <= release; ++i) worst = std::max(worst, gap(i));
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    opened = std::max(opened, log.num(i, "object[upper_drawer.door_joint]"));
    EXPECT_EQ(log.num(i, "object[upper_drawer.upper_drawer_joint]"), 0.0);
  }
  EXPECT_GE(opened, 60.0 * M_PI / 180.0);
  EXPECT_LT(worst, 0.005);
  const double margin = expect_within_joint_limits(log);
  EXPECT_EQ(log.text(log.rows.size() - 1, "state[application]"), "root.stopped");
  std::printf(
      "[ measured ] door application (%d lines changed): reached the door handle within %.3f mm, "
      "opened %.1f degrees, the gripper at most %.3f mm off the handle; closest joint to a limit "
      "%.4f; root.stopped at t=%.3f s\n",
      changed, gap(grasp) * 1e3, opened * 180.0 / M_PI, worst * 1e3, margin,
      log.num(log.rows.size() - 1, "time"));
}

// Paper section VI: weights changed at run time by the iTaSC-level statechart. When the pull
// starts, the posture task is given a fifth of its weight; the log shows it from the cycle the
// opening state was entered, and the drawer opens with the example's acceptance. (Moving the
// posture task up to the joint-limit level instead, itasc.set_priority("keep_joint_config", 2),
// stalls: the two then share a level, the posture pulls the torso into its limit, and the run
// names the torso and the stalled task.)
TEST(OpenDrawer, TheItascStatechartChangesAWeightAtRunTime) {
  itasc::testing::ModelCopy app("examples/02_open_drawer", "open_drawer_reweighted");
  ASSERT_EQ(app.replace("itasc_supervisor.lua",
                        "        itasc.start_generator(\"open_drawer_trajectory_generator\")\n",
                        "        itasc.start_generator(\"open_drawer_trajectory_generator\")\n"
                        "        itasc.set_weight(\"keep_joint_config\", 0.2)\n"),
            1);
  const Outcome o = run(app.path("app.lua"), "open_drawer_reweighted");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const Log& log = o.log;
  std::size_t opening = 0;
  for (std::size_t i = 0; i < log.rows.size() && opening == 0; ++i) {
    if (log.text(i, "state[itasc]") == "root.running.opening") opening = i;
  }
  ASSERT_GT(opening, 0u) << o.output;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const bool after = i >= opening;
    ASSERT_EQ(log.num(i, "keep_joint_config.weight"), after ? 0.2 : 1.0) << "row " << i;
    ASSERT_EQ(log.num(i, "keep_joint_config.priority"), 3.0) << "row " << i;
    ASSERT_EQ(log.num(i, "pull_drawer_handle.weight"), 1.0) << "row " << i;
  }
  std::printf("[ measured ] reweighted at t=%.3f s (the opening state's entry)\n",
              log.num(opening, "time"));
  check_drawer_run(app.path("app.lua"), "open_drawer_reweighted", "right (reweighted)");
}

TEST(OpenDrawer, RefusesToRunAModelWithErrors) {
  const char* bin = std::getenv("ITASC_BINARY");
  ASSERT_NE(bin, nullptr);
  const fs::path dir =
      fs::temp_directory_path() / ("itasc_" + std::to_string(getpid()) + "_refuse");
  fs::remove_all(dir);
  fs::copy("examples/02_open_drawer", dir, fs::copy_options::recursive);
  std::string tasks = read_file((dir / "tasks.lua").string()).value();
  tasks.replace(tasks.find("name = \"pull_drawer_handle\""), 4, "ame");
  std::ofstream(dir / "tasks.lua") << tasks;
  const std::string out = (dir / "out.txt").string();
  const int status = std::system(
      (std::string(bin) + " run " + (dir / "app.lua").string() + " > " + out + " 2>&1").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string text = read_file(out).value_or("");
  EXPECT_NE(text.find("err@ app.itasc.tasks[1].ame: illegal field 'ame' in sealed dict (value: "
                      "pull_drawer_handle)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("not running it"), std::string::npos) << text;
}

}  // namespace
}  // namespace itasc::runtime

namespace itasc::runtime {
namespace {

int run_cli(const std::string& args, std::string& output) {
  const char* bin = std::getenv("ITASC_BINARY");
  if (bin == nullptr) return -1;
  // One file per test: ctest runs the tests of this suite in parallel.
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string out =
      (fs::temp_directory_path() / ("itasc_" + std::to_string(getpid()) + "_" + test + ".out"))
          .string();
  const int status =
      std::system((std::string(bin) + " run " + args + " > " + out + " 2>&1").c_str());
  output = read_file(out).value_or("");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ItascRun, DurationAndJsonLinesLog) {
  const std::string log =
      (fs::temp_directory_path() / ("itasc_" + std::to_string(getpid()) + "_short.jsonl")).string();
  std::string out;
  ASSERT_EQ(run_cli("examples/02_open_drawer/app.lua --duration 0.05 --quiet --log " + log, out), 0)
      << out;
  EXPECT_NE(out.find("stopped after --duration 0.050 s; final state not reached (in "
                     "root.running) (50 cycles"),
            std::string::npos)
      << out;
  std::istringstream in(read_file(log).value_or(""));
  std::string line;
  int lines = 0;
  // The header (what the run is: scene, limits, tasks) and the outcome frame the records.
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.rfind("{\"itasc_log\":1,", 0), 0u) << line.substr(0, 80);
  std::string last;
  while (std::getline(in, line)) {
    if (line.rfind("{\"itasc_outcome\":1,", 0) == 0) {
      last = line;
      continue;
    }
    ++lines;
    EXPECT_EQ(line.front(), '{');
    EXPECT_EQ(line.back(), '}');
    for (const char* key : {"\"time\":", "\"q\":[", "\"qdot\":[", "\"objects\":[",
                            "\"pull_drawer_handle\":{\"enabled\":true", "\"y_d\":[",
                            "\"states\":[\"application: root.running\"", "\"events\":"}) {
      EXPECT_NE(line.find(key), std::string::npos) << key << " in line " << lines;
    }
  }
  EXPECT_EQ(lines, 51);  // the state after start, then one line per cycle
  EXPECT_NE(last.find("\"duration_elapsed\":true"), std::string::npos) << last;
}

TEST(ItascRun, UsageErrors) {
  std::string out;
  EXPECT_EQ(run_cli("examples/02_open_drawer/app.lua --period -1", out), 2);
  EXPECT_NE(out.find("--period takes a positive number of seconds"), std::string::npos) << out;
  EXPECT_EQ(run_cli("examples/02_open_drawer/app.lua --log run.txt", out), 2);
  EXPECT_NE(out.find("the name must end in .csv or .jsonl"), std::string::npos) << out;
  EXPECT_EQ(run_cli("examples/02_open_drawer/app.lua --period 5", out), 2);
  EXPECT_NE(out.find("itasc run: --period 5 is out of range: a control period is between 1e-06 "
                     "and 1 s"),
            std::string::npos)
      << out;
  EXPECT_EQ(run_cli("examples/02_open_drawer/app.lua --duration 1e6", out), 2);
  EXPECT_NE(out.find("itasc run: --duration 1e+06 is too long: at most 86400 s (a day)"),
            std::string::npos)
      << out;
  EXPECT_EQ(run_cli("examples/02_open_drawer/app.lua --duration 86400 --period 1e-6", out), 2);
  EXPECT_NE(out.find("would be more than 1e+08 cycles: shorten --duration or lengthen --period"),
            std::string::npos)
      << out;
  EXPECT_EQ(run_cli("examples/does_not_exist/app.lua", out), 2);
  EXPECT_NE(out.find("cannot read model file examples/does_not_exist/app.lua"), std::string::npos)
      << out;
}

// A log that cannot be written (a full disk) fails the run with the reason, instead of a run
// that looks fine and a truncated log.
TEST(ItascRun, LogWriteErrorsAreReported) {
  const fs::path link =
      fs::temp_directory_path() / ("itasc_" + std::to_string(getpid()) + "_full.csv");
  fs::remove(link);
  fs::create_symlink("/dev/full", link);
  std::string out;
  EXPECT_EQ(
      run_cli("examples/02_open_drawer/app.lua --quiet --duration 0.5 --log " + link.string(), out),
      3);
  fs::remove(link);
  EXPECT_NE(
      out.find("itasc run: writing log file " + link.string() + " failed: No space left on device"),
      std::string::npos)
      << out;
}

// --duration longer than the application: the run ends when the application does, and the
// summary gives that time, not the end of the duration.
TEST(ItascRun, DurationBeyondTheEndReportsWhenTheFinalStateWasReached) {
  std::string out;
  ASSERT_EQ(run_cli("examples/02_open_drawer/app.lua --quiet --duration 20", out), 0) << out;
  EXPECT_NE(out.find("completed: drawer_opening reached its final state root.stopped at t = "
                     "12.184 s (12184 cycles"),
            std::string::npos)
      << out;
}

}  // namespace
}  // namespace itasc::runtime

namespace itasc::runtime {
namespace {

struct Cli {
  int code = -1;
  std::string out;  // stdout and stderr
};

Cli itasc_cli(const std::string& args) {
  const char* bin = std::getenv("ITASC_BINARY");
  if (bin == nullptr) return {};
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string out =
      (fs::temp_directory_path() / ("itasc_" + std::to_string(getpid()) + "_" + test + "_cli.out"))
          .string();
  const int status = std::system((std::string(bin) + " " + args + " > " + out + " 2>&1").c_str());
  Cli c;
  c.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  c.out = read_file(out).value_or("");
  fs::remove(out);
  return c;
}

// A copy of the drawer example in a fresh temporary folder, edited by the test.
struct ExampleCopy {
  explicit ExampleCopy(const std::string& tag,
                       const std::string& from = "examples/02_open_drawer") {
    dir = fs::temp_directory_path() / ("itasc_" + std::to_string(getpid()) + "_" + tag);
    fs::remove_all(dir);
    fs::copy(from, dir, fs::copy_options::recursive);
  }
  ~ExampleCopy() { fs::remove_all(dir); }
  std::string path(const std::string& file) const { return (dir / file).string(); }
  // Replaces the first `from` in `file` by `to`; returns the 1-based line of the change.
  int edit(const std::string& file, const std::string& from, const std::string& to) {
    std::string text = read_file(path(file)).value();
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from << " in " << file;
    if (at == std::string::npos) return 0;
    text.replace(at, from.size(), to);
    std::ofstream(path(file)) << text;
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
  }
  fs::path dir;
};

TEST(ItascCheck, ReportsDeploymentErrorsExactlyAsItascRunDoes) {
  ExampleCopy m("check_deploy");
  // A property file with a misspelled property, and an inline config with an ill-typed value.
  const int cpf_line = m.edit("approach_traj_gen.cpf", "name=\"max_acc\"", "name=\"max_accel\"");
  const int lua_line =
      m.edit("tasks.lua", "{margin = 0.15, Kp = 2.0}", "{margin = \"wide\", Kp = 2.0}");
  const std::string cpf = m.path("approach_traj_gen.cpf"), tasks = m.path("tasks.lua");
  const std::string expected =
      tasks + ":" + std::to_string(lua_line) +
      ": err@ app.itasc.tasks[3].cc.config[1].margin: property 'margin': expected a double but "
      "got a string\n" +
      "  " + std::to_string(lua_line) + " |       config = {{margin = \"wide\", Kp = 2.0}}}},\n" +
      "     |                  ^\n" + cpf + ":" + std::to_string(cpf_line) +
      ": err@ app.setpoint_generators[1].config[1].max_accel: unknown property 'max_accel' for "
      "trajectory_generators::nAxesGeneratorPos\n" +
      "  " + std::to_string(cpf_line) + " |   <struct name=\"max_accel\" type=\"array\">\n" +
      "  help: did you mean 'max_acc'?\n" + cpf +
      ":3: err@ app.setpoint_generators[1]: missing required property 'max_acc' (array of "
      "double) of trajectory_generators::nAxesGeneratorPos\n" +
      "  3 | <properties>\n" + "  help: add 'max_acc' to " + cpf + "\n";
  const Cli check = itasc_cli("check " + m.path("app.lua"));
  EXPECT_EQ(check.code, 1);
  EXPECT_EQ(check.out, expected + m.path("app.lua") + ": 3 errors, 0 warnings\n");
  const Cli run = itasc_cli("run " + m.path("app.lua"));
  EXPECT_EQ(run.code, 1);
  EXPECT_EQ(run.out, expected + m.path("app.lua") + ": 3 errors; not running it\n");

  // Repaired, both accept it: check with no diagnostic at all.
  m.edit("approach_traj_gen.cpf", "name=\"max_accel\"", "name=\"max_acc\"");
  m.edit("tasks.lua", "{margin = \"wide\", Kp = 2.0}", "{margin = 0.15, Kp = 2.0}");
  const Cli ok = itasc_cli("check " + m.path("app.lua"));
  EXPECT_EQ(ok.code, 0);
  EXPECT_EQ(ok.out, m.path("app.lua") + ": 0 errors, 0 warnings\n");
}

TEST(ItascCheck, MissingPropertyOfAComponentWithoutConfigPointsAtTheEntity) {
  // No config at all for a generator that needs max_vel and max_acc: located at the
  // SetpointGenerator in the model, with the help to add a config entry.
  ExampleCopy m("check_missing");
  m.edit("app.lua", "      config={\"file://approach_traj_gen.cpf\"},\n", "");
  const int line = m.edit("app.lua", "SetpointGenerator{", "SetpointGenerator{");
  const std::string app = m.path("app.lua"), l = std::to_string(line);
  std::string expected;
  for (const char* p : {"max_vel", "max_acc"}) {
    expected += app + ":" + l + ": err@ app.setpoint_generators[1]: missing required property '" +
                p + "' (array of double) of trajectory_generators::nAxesGeneratorPos\n  " + l +
                " |     SetpointGenerator{\n     |     ^\n  help: add a config entry with '" + p +
                "'\n";
  }
  const Cli check = itasc_cli("check " + app);
  EXPECT_EQ(check.code, 1);
  EXPECT_EQ(check.out, expected + app + ": 2 errors, 0 warnings\n");
  const Cli run = itasc_cli("run " + app);
  EXPECT_EQ(run.code, 1);
  EXPECT_EQ(run.out, expected + app + ": 2 errors; not running it\n");
}

// Lua cuts chunk names longer than LUA_IDSIZE (60) in its messages; a model in a long folder
// still gets its whole file path and line in every diagnostic, from the model files as from the
// statecharts, at check time as at run time.
TEST(LongModelPath, DiagnosticsKeepTheWholeFilePath) {
  ExampleCopy m("a_model_folder_with_a_deliberately_long_name_" + std::string(80, 'x'));
  ASSERT_GT(m.path("itasc_supervisor.lua").size(), 150u);
  {
    // A Lua run-time error in a statechart action, while running.
    const int line =
        m.edit("itasc_supervisor.lua", "entry = function() itasc.raise(\"e_grasp\") end}",
               "entry = function() local grip = nil; grip.close = true end}");
    const std::string expected = m.path("itasc_supervisor.lua") + ":" + std::to_string(line) +
                                 ": err@ root.running.grasping.entry: attempt to index a nil "
                                 "value (local 'grip')\n";
    const Cli run = itasc_cli("run " + m.path("app.lua") + " --duration 8");
    EXPECT_NE(run.out.find("\n" + expected), std::string::npos) << run.out;
    // Quiet mode prints it too: it is an error, not progress.
    const Cli quiet = itasc_cli("run " + m.path("app.lua") + " --duration 8 --quiet");
    EXPECT_EQ(quiet.out.find(expected), 0u) << quiet.out;
    m.edit("itasc_supervisor.lua", "entry = function() local grip = nil; grip.close = true end}",
           "entry = function() itasc.raise(\"e_grasp\") end}");
  }
  {
    // A statechart verification error (positions recorded by the fsm loader).
    const int line = m.edit("itasc_supervisor.lua", "tgt = 'opening'", "tgt = 'openin'");
    const Cli check = itasc_cli("check " + m.path("app.lua"));
    EXPECT_EQ(check.code, 1);
    EXPECT_NE(check.out.find(m.path("itasc_supervisor.lua") + ":" + std::to_string(line) +
                             ": err@ root.running[3].tgt: unknown target state 'openin': no state "
                             "'openin' in root.running\n"),
              std::string::npos)
        << check.out;
    m.edit("itasc_supervisor.lua", "tgt = 'openin'", "tgt = 'opening'");
  }
  {
    // A Lua run-time error in a model file, and a metamodel error located by the DSL's records.
    const int line =
        m.edit("tasks.lua", "my_tasks = tasks{", "local n = #my_robots\nmy_tasks = tasks{");
    Cli check = itasc_cli("check " + m.path("app.lua"));
    EXPECT_EQ(check.code, 1);
    EXPECT_NE(check.out.find(m.path("tasks.lua") + ":" + std::to_string(line) +
                             ": err@ app: attempt to get length of a nil value (global "
                             "'my_robots')\n"),
              std::string::npos)
        << check.out;
    m.edit("tasks.lua", "local n = #my_robots\n", "");
    const int field =
        m.edit("tasks.lua", "name = \"pull_drawer_handle\"", "ame = \"pull_drawer_handle\"");
    check = itasc_cli("check " + m.path("app.lua"));
    EXPECT_EQ(check.code, 1);
    EXPECT_NE(check.out.find(m.path("tasks.lua") + ":" + std::to_string(field) +
                             ": err@ app.itasc.tasks[1].ame: illegal field 'ame' in sealed dict"),
              std::string::npos)
        << check.out;
  }
}

}  // namespace
}  // namespace itasc::runtime
