// Motion a real robot accepts (issue 21), judged from the logs of `itasc run` as a user's own
// tools would judge them: feature coordinates without jumps through the cylindrical VKC's
// singularity, checked against the pose Orocos KDL computes from the logged joint positions.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <map>
#include <sstream>

#include "itasc/core/source.hpp"
#include "itasc/kinematics/model.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

namespace fs = std::filesystem;

struct Log {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<double>> rows;  // numbers; text cells read as NaN
  std::size_t col(const std::string& name) const {
    const auto it = column.find(name);
    if (it == column.end()) ADD_FAILURE() << "no column " << name;
    return it == column.end() ? 0 : it->second;
  }
  double at(std::size_t row, const std::string& name) const { return rows[row][col(name)]; }
};

Log read_log(const std::string& path) {
  Log log;
  std::ifstream in(path);
  std::string line, cell;
  std::getline(in, line);
  std::istringstream head(line);
  for (std::size_t i = 0; std::getline(head, cell, ','); ++i) log.column[cell] = i;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    while (std::getline(cells, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      row.push_back(end != cell.c_str() && *end == '\0' ? v : NAN);
    }
    row.resize(log.column.size(), NAN);
    log.rows.push_back(std::move(row));
  }
  return log;
}

// `itasc run app --log`; the exit status, and the log read back.
int run_logged(const std::string& app, const std::string& tag, Log& log, std::string& output,
               const std::string& options = "") {
  const fs::path dir = fs::temp_directory_path();
  const std::string base = "itasc_" + std::to_string(getpid()) + "_" + tag;
  const std::string csv = (dir / (base + ".csv")).string(), out = (dir / (base + ".out")).string();
  const int status = std::system((itasc::testing::itasc_binary() + " run " + app + " " + options +
                                  " --quiet --log " + csv + " > " + out + " 2>&1")
                                     .c_str());
  output = read_file(out).value_or("");
  log = read_log(csv);
  fs::remove(csv);
  fs::remove(out);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = f.M(r, c);
    T.translation()[r] = f.p[r];
  }
  return T;
}

// A URDF chain evaluated by KDL, its joints read from the log by name.
struct KdlChain {
  KDL::Chain chain;
  std::vector<std::string> columns;
  KdlChain(const std::string& urdf, const std::string& root, const std::string& tip,
           const std::string& column_prefix) {
    KDL::Tree tree;
    EXPECT_TRUE(kdl_parser::treeFromFile(itasc::testing::source_path(urdf), tree));
    EXPECT_TRUE(tree.getChain(root, tip, chain));
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      const KDL::Joint& j = chain.getSegment(s).getJoint();
      if (j.getType() != KDL::Joint::None) columns.push_back(column_prefix + j.getName() + "]");
    }
  }
  Eigen::Isometry3d pose(const Log& log, std::size_t row) const {
    KDL::JntArray q(chain.getNrOfJoints());
    for (std::size_t i = 0; i < columns.size(); ++i) q(i) = log.at(row, columns[i]);
    KDL::Frame f;
    KDL::ChainFkSolverPos_recursive(chain).JntToCart(q, f);
    return to_eigen(f);
  }
};

// The paper's chain TransZ RotZ TransX RotX RotY RotZ, written out here from its definition.
Eigen::Isometry3d cylindrical(const double* y) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Vector3d(0, 0, y[0]));
  T.rotate(AngleAxisd(y[1], Vector3d::UnitZ()));
  T.translate(Vector3d(y[2], 0, 0));
  T.rotate(AngleAxisd(y[3], Vector3d::UnitX()));
  T.rotate(AngleAxisd(y[4], Vector3d::UnitY()));
  T.rotate(AngleAxisd(y[5], Vector3d::UnitZ()));
  return T;
}

struct Smoothness {
  double max_dy = 0.0, max_accel = 0.0, closest_to_axis = INFINITY, worst_residual = 0.0,
         worst_rotation = 0.0;
  double t_max_accel = 0.0;
  std::string joint_max_accel;
};

// From the log of the drawer: per cycle, the feature coordinates' step, the joints' |Δq̇|/dt,
// and the logged y against the pose KDL gives for the logged q (o1 = the handle, o2 = the right
// tool frame; the cupboard stands at (0.8, 0, 0), the PR2 at the origin, as itasc.lua places
// them).
Smoothness measure_drawer(const Log& log) {
  const KdlChain tool("robots/pr2.urdf", "base_footprint", "r_gripper_tool_frame", "q[pr2.");
  const KdlChain handle("robots/cupboard.urdf", "cupboard", "handle", "object[upper_drawer.");
  Eigen::Isometry3d cupboard = Eigen::Isometry3d::Identity();
  cupboard.translation() = Eigen::Vector3d(0.8, 0.0, 0.0);
  std::vector<std::string> qdot;
  for (const auto& [name, c] : log.column)
    if (name.rfind("qdot[", 0) == 0) qdot.push_back(name);
  Smoothness s;
  for (std::size_t r = 0; r < log.rows.size(); ++r) {
    double y[6];
    for (int i = 0; i < 6; ++i)
      y[i] = log.at(r, "pull_drawer_handle.y[" + std::to_string(i + 1) + "]");
    const Eigen::Isometry3d T = (cupboard * handle.pose(log, r)).inverse() * tool.pose(log, r);
    if (r > 0) {
      const Eigen::Isometry3d& Tm = T;
      const Eigen::Isometry3d F = cylindrical(y);
      const double radius = std::hypot(Tm.translation().x(), Tm.translation().y());
      s.closest_to_axis = std::min(s.closest_to_axis, radius);
      // Within 0.1 mm of the axis the angle is held: the residual is below the distance from it.
      s.worst_residual = std::max(
          s.worst_residual, (F.translation() - Tm.translation()).norm() - std::min(radius, 1e-4));
      s.worst_rotation = std::max(s.worst_rotation,
                                  Eigen::AngleAxisd(F.linear().transpose() * Tm.linear()).angle());
      for (int i = 0; i < 6; ++i) {
        const double prev = log.at(r - 1, "pull_drawer_handle.y[" + std::to_string(i + 1) + "]");
        s.max_dy = std::max(s.max_dy, std::abs(y[i] - prev));
      }
      const double dt = log.at(r, "time") - log.at(r - 1, "time");
      for (const std::string& c : qdot) {
        const double a = std::abs(log.at(r, c) - log.at(r - 1, c)) / dt;
        if (a > s.max_accel) {
          s.max_accel = a;
          s.t_max_accel = log.at(r, "time");
          s.joint_max_accel = c;
        }
      }
    }
  }
  return s;
}

void check_smooth_through_the_axis(const std::string& app, const std::string& tag,
                                   double closest_expected) {
  Log log;
  std::string out;
  ASSERT_EQ(run_logged(app, tag, log, out), 0) << out;
  ASSERT_GT(log.rows.size(), 5000u);
  const Smoothness s = measure_drawer(log);
  std::printf(
      "[ measured ] %s: o2 at least %.3g m from the handle's axis; largest step of a feature "
      "coordinate %.3g per cycle; largest |dqdot|/dt %.3g rad/s^2 (%s at t=%.3f s); y against "
      "KDL: position %.3g m beyond the held-angle residual, rotation %.3g rad\n",
      tag.c_str(), s.closest_to_axis, s.max_dy, s.max_accel, s.joint_max_accel.c_str(),
      s.t_max_accel, s.worst_residual, s.worst_rotation);
  // The run does pass the singularity (else this test proves nothing).
  EXPECT_LT(s.closest_to_axis, closest_expected);
  // The logged y is the relative pose KDL computes (up to the held angle's residual).
  EXPECT_LT(s.worst_residual, 1e-9);
  EXPECT_LT(s.worst_rotation, 1e-9);
  // No jump: the largest per-cycle step of a feature coordinate is what the generator's speeds
  // (0.5 rad/s, 0.1 m/s) give in a few cycles, not the 1.5 rad of a branch switch.
  EXPECT_LT(s.max_dy, 0.005);
  // And no jump of the joint velocities through it (178 rad/s^2 before; what is left comes from
  // task switching and bounds, which the acceleration limits take).
  EXPECT_LT(s.max_accel, 15.0) << s.joint_max_accel << " at t=" << s.t_max_accel;
}

TEST(SmoothMotion, WdlsDrawerHasNoJumpThroughTheCylindricalSingularity) {
  check_smooth_through_the_axis(itasc::testing::source_path("examples/02_open_drawer/app.lua"),
                                "smooth_wdls", 1e-5);
}

TEST(SmoothMotion, HqpDrawerHasNoJumpThroughTheCylindricalSingularity) {
  itasc::testing::ModelCopy hqp(itasc::testing::source_path("examples/02_open_drawer"),
                                "smooth_hqp");
  ASSERT_EQ(hqp.replace("itasc.lua", "type=\"iTaSC::WDLSPriorVelSolver\"",
                        "type=\"itasc::HQPVelSolver\""),
            1);
  check_smooth_through_the_axis(hqp.path("app.lua"), "smooth_hqp", 1e-5);
}

// ---------------------------------------------------------------------------------------------
// Acceleration limits: every shipped example that `itasc run` runs, and the variants the tests
// derive from them, checked at every cycle of the log: |qdot[k] - qdot[k-1]| / dt <= the joint's
// limit, the first row (the state after start) holding the measured velocity.

// The documented default: the robot's allowed velocity limit reached in 0.1 s.
std::vector<double> default_limits(const std::string& urdf, double velocity_scale) {
  Diagnostics d;
  const auto m = kinematics::load_urdf_file(itasc::testing::source_path(urdf), d);
  EXPECT_TRUE(m) << itasc::testing::rendered(d);
  std::vector<double> a;
  if (m) {
    for (int i = 0; i < m->nq(); ++i) a.push_back(10.0 * velocity_scale * m->velocity_limits()[i]);
  }
  return a;
}

struct Worst {
  double ratio = 0.0;  // largest |dqdot|/dt over the joint's limit
  double accel = 0.0;
  std::string joint;
  double time = 0.0;
};

Worst check_accelerations(const Log& log, const std::string& robot,
                          const std::vector<std::string>& joints,
                          const std::vector<double>& limit) {
  Worst w;
  EXPECT_EQ(joints.size(), limit.size());
  for (std::size_t r = 1; r < log.rows.size(); ++r) {
    const double dt = log.at(r, "time") - log.at(r - 1, "time");
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const std::string c = "qdot[" + robot + "." + joints[j] + "]";
      const double a = std::abs(log.at(r, c) - log.at(r - 1, c)) / dt;
      if (a / limit[j] > w.ratio) w = {a / limit[j], a, c, log.at(r, "time")};
    }
  }
  return w;
}

std::vector<std::string> joint_names(const std::string& urdf) {
  Diagnostics d;
  const auto m = kinematics::load_urdf_file(itasc::testing::source_path(urdf), d);
  return m ? m->q_names() : std::vector<std::string>{};
}

void expect_within_limits(const std::string& app, const std::string& tag, const std::string& robot,
                          const std::string& urdf, const std::vector<double>& limit,
                          const std::string& options, int expected_exit) {
  Log log;
  std::string out;
  ASSERT_EQ(run_logged(app, tag, log, out, options), expected_exit) << out;
  ASSERT_GT(log.rows.size(), 1000u) << out;
  const Worst w = check_accelerations(log, robot, joint_names(urdf), limit);
  std::printf("[ measured ] %s: largest |dqdot|/dt %.4g (%s at t=%.3f s), %.6f of its limit\n",
              tag.c_str(), w.accel, w.joint.c_str(), w.time, w.ratio);
  EXPECT_LE(w.ratio, 1.0 + 1e-9) << w.joint << " at t=" << w.time << ": " << w.accel;
}

struct Variant {
  std::string tag, file, from, to;
};

// The drawer (WDLS), its left-arm and HQP variants (the ones tests/runtime/test_open_drawer.cpp
// runs), each with the PR2's default limits and with 2 rad/s^2 (m/s^2) for every joint, where
// the limits act at many cycles and the application still completes.
TEST(AccelerationLimits, EveryDrawerVariantRespectsThemAtEveryCycle) {
  const std::vector<Variant> variants = {
      {"accel_wdls", "", "", ""},
      {"accel_left", "itasc.lua", "\"pr2.r_gripper_tool_frame\"", "\"pr2.l_gripper_tool_frame\""},
      {"accel_hqp", "itasc.lua", "type=\"iTaSC::WDLSPriorVelSolver\"",
       "type=\"itasc::HQPVelSolver\""},
  };
  const std::vector<double> pr2 = default_limits("robots/pr2.urdf", 1.0);
  for (const Variant& v : variants) {
    for (const bool tight : {false, true}) {
      SCOPED_TRACE(v.tag + (tight ? " tight" : ""));
      itasc::testing::ModelCopy m(itasc::testing::source_path("examples/02_open_drawer"),
                                  v.tag + (tight ? "_tight" : ""));
      if (!v.file.empty()) {
        ASSERT_EQ(m.replace(v.file, v.from, v.to), 1);
      }
      if (tight) {
        ASSERT_EQ(m.replace("pr2robot.cpf", "</properties>",
                            "  <simple name=\"acceleration_limit\" type=\"double\">"
                            "<value>2.0</value></simple>\n</properties>"),
                  1);
      }
      expect_within_limits(m.path("app.lua"), v.tag + (tight ? "_tight" : ""), "pr2",
                           "robots/pr2.urdf", tight ? std::vector<double>(pr2.size(), 2.0) : pr2,
                           "", 0);
    }
  }
}

// examples/05_custom_controller with its custom controller replaced by the built-in joint
// controller (itasc run knows only built-in types): a step setpoint, 1.8 rad away, that asks
// for 7 rad/s at the first cycle; the Panda's default limits (21.75 and 26.1 rad/s^2) and one
// limit per joint given in the model both hold.
TEST(AccelerationLimits, PandaStepSetpointRampsUpWithinTheLimits) {
  for (const bool per_joint : {false, true}) {
    itasc::testing::ModelCopy m(itasc::testing::source_path("examples/05_custom_controller"),
                                per_joint ? "accel_panda_own" : "accel_panda");
    std::string cfg = "{{Kp = 4.0}}";
    ASSERT_EQ(m.replace("app.lua",
                        "CC{type = \"my::CappedSpring\", config = {{Kp = 4.0, max_speed = 0.5}}}",
                        "CC{type = \"iTaSC::CC_PDFJoints\", config = " + cfg + "}"),
              1);
    // A statechart that starts the generator and ends when the task has converged.
    std::ofstream(m.path("start.lua"))
        << "return rfsm.state{\n"
           "  external_events = {'e_go_home_converged'},\n"
           "  moving = rfsm.state{entry = function() itasc.start_generator('home') end},\n"
           "  done = rfsm.state{},\n"
           "  rfsm.transition{src = 'initial', tgt = 'moving'},\n"
           "  rfsm.transition{src = 'moving', tgt = 'done', events = {'e_go_home_converged'}},\n"
           "}\n";
    ASSERT_EQ(m.replace("app.lua", "  name = 'panda_home',\n",
                        "  name = 'panda_home',\n  fsm = FSM{fsm = \"file://start.lua\"},\n"),
              1);
    std::vector<double> limit = default_limits("robots/panda.urdf", 1.0);
    if (per_joint) {
      // Franka's published joint acceleration limits (rad/s^2).
      limit = {15, 7.5, 10, 12.5, 15, 20, 20};
      ASSERT_EQ(m.replace("app.lua", "Robot{name = \"panda\", type = \"itasc::panda\"}",
                          "Robot{name = \"panda\", type = \"itasc::panda\", config = "
                          "{{acceleration_limit = {15, 7.5, 10, 12.5, 15, 20, 20}}}}"),
                1);
    }
    expect_within_limits(m.path("app.lua"), per_joint ? "accel_panda_own" : "accel_panda", "panda",
                         "robots/panda.urdf", limit, "--duration 2", 0);
  }
}

// ---------------------------------------------------------------------------------------------
// Saturation: a joint outside its limits is fixed at the bound and the others are solved for
// again, instead of the whole command being scaled down with it. The stall model
// (tests/runtime/data/stall: panda_joint4 sent beyond its upper limit) with that joint's gain
// raised a million-fold asks it for 4.7e5 rad/s. Under the uniform scaling (main before this
// change) every other joint then moved at 5e-6 rad/s or less, the task's errors stayed at 0.5
// rad, and the simulation clamped joint 4 at its limit 201 times: the other joints froze. Now,
// from the log: joint 4 runs at its velocity limit, then brakes onto its position limit (never
// beyond: no clamp) and stays there, while every other joint gets exactly what the task asks of
// it (q̇ = Kp e, the controller's law with Kp = 2) and arrives.
TEST(Saturation, OneJointFarBeyondItsLimitsDoesNotSlowTheOthers) {
  itasc::testing::ModelCopy m(itasc::testing::source_path("tests/runtime/data/stall"),
                              "saturation");
  ASSERT_EQ(
      m.replace("app.lua", "config = {{Kp = 2.0}}", "config = {{Kp = {2, 2, 2, 1e6, 2, 2, 2}}}"),
      1);
  Log log;
  std::string out;
  ASSERT_EQ(run_logged(m.path("app.lua"), "saturation", log, out), 0) << out;
  ASSERT_GT(log.rows.size(), 200u) << out;
  Diagnostics d;
  const auto panda =
      kinematics::load_urdf_file(itasc::testing::source_path("robots/panda.urdf"), d);
  ASSERT_TRUE(panda) << itasc::testing::rendered(d);
  const double vmax4 = panda->velocity_limits()[3], upper4 = panda->upper_limits()[3];
  const std::string q4 = "q[panda.panda_joint4]", qdot4 = "qdot[panda.panda_joint4]";
  std::size_t at_velocity_limit = 0, held_at_limit = 0, law_checked = 0;
  for (std::size_t r = 0; r < log.rows.size(); ++r) {
    EXPECT_LE(log.at(r, q4), upper4 + 1e-12) << "row " << r;
    if (std::abs(log.at(r, qdot4)) >= vmax4 * (1.0 - 1e-9)) ++at_velocity_limit;
    const bool held = std::abs(log.at(r, q4) - upper4) <= 1e-12 && log.at(r, qdot4) == 0.0;
    if (held) ++held_at_limit;
    // After the start's acceleration ramp (0.1 s), whatever joint 4 does.
    if (log.at(r, "time") < 0.1) continue;
    for (int j = 1; j <= 7; ++j) {
      if (j == 4) continue;
      const std::string jn = std::to_string(j);
      const double asked = 2.0 * log.at(r, "go_home.error[" + jn + "]");
      EXPECT_NEAR(log.at(r, "qdot[panda.panda_joint" + jn + "]"), asked, 1e-9)
          << "joint " << j << " at t=" << log.at(r, "time");
      ++law_checked;
    }
  }
  std::printf(
      "[ measured ] joint 4 at its velocity limit in %zu cycles, held at its position "
      "limit in %zu; the other joints' commands equal the task's Kp e in %zu checks\n",
      at_velocity_limit, held_at_limit, law_checked);
  EXPECT_GT(at_velocity_limit, 50u);
  EXPECT_GT(held_at_limit, 100u);
  EXPECT_EQ(log.at(log.rows.size() - 1, "clamps"), 0.0);
  // The others arrived (the stall is then raised for joint 4 alone, and ends the run).
  const std::size_t last = log.rows.size() - 1;
  for (int j = 1; j <= 7; ++j) {
    if (j == 4) continue;
    EXPECT_LT(std::abs(log.at(last, "go_home.error[" + std::to_string(j) + "]")), 0.01) << j;
  }
  EXPECT_NE(out.find("while joint 'panda.panda_joint4' was at its position limit"),
            std::string::npos)
      << out;
}

// ---------------------------------------------------------------------------------------------
// Blended task switching: at the grasp the drawer's iTaSC statechart disables the reach
// (pull_drawer_handle) and enables the pull (open_drawer); the variant below also lowers the
// posture's weight there (1 added line, as OpenDrawer.TheItascStatechartChangesAWeight... does).
// Run once as shipped (transition_time 0: the switch at once, only the acceleration limits
// bound the step) and once with `transition_time = 0.5` on the three TaskSettings. From the
// logs: as shipped a joint's velocity steps by half its acceleration limit at the switch;
// blended, no joint's |Δq̇|/dt over the second after it reaches a tenth of that, the switch
// takes effect in its cycle (the enabled and weight columns) and the drawer still opens.
struct SwitchRun {
  double worst_ratio = 0.0;  // largest |dqdot|/dt over the joint's limit, switch .. switch + 1 s
  std::string worst_joint;
  double worst_time = 0.0;
  double t_switch = 0.0, opened = 0.0, worst_on_handle = 0.0;
};

SwitchRun run_switch(bool blended) {
  const std::string tag = blended ? "switch_blended" : "switch_at_once";
  itasc::testing::ModelCopy m(itasc::testing::source_path("examples/02_open_drawer"), tag);
  SwitchRun s;
  EXPECT_EQ(m.replace("itasc_supervisor.lua", "        itasc.enable_task(\"open_drawer\")\n",
                      "        itasc.enable_task(\"open_drawer\")\n"
                      "        itasc.set_weight(\"keep_joint_config\", 0.2)\n"),
            1);
  if (blended) {
    EXPECT_EQ(m.replace("itasc.lua", "      priority = 1,\n",
                        "      priority = 1,\n      transition_time = 0.5,\n"),
              2);
    EXPECT_EQ(m.replace("itasc.lua", "      priority = 3,\n",
                        "      priority = 3,\n      transition_time = 0.5,\n"),
              1);
  }
  Log log;
  std::string out;
  EXPECT_EQ(run_logged(m.path("app.lua"), tag, log, out), 0) << out;
  if (log.rows.size() < 1000) {
    ADD_FAILURE() << out;
    return s;
  }
  const std::vector<std::string> names = joint_names("robots/pr2.urdf");
  const std::vector<double> limit = default_limits("robots/pr2.urdf", 1.0);
  std::size_t sw = 0;
  for (std::size_t r = 1; r < log.rows.size() && sw == 0; ++r) {
    if (log.at(r, "open_drawer.enabled") == 1.0 && log.at(r - 1, "open_drawer.enabled") == 0.0)
      sw = r;
  }
  if (sw == 0) {
    ADD_FAILURE() << "no switch in the log";
    return s;
  }
  s.t_switch = log.at(sw, "time");
  // The switch in its cycle: the reach off, the pull on, the posture's weight 0.2.
  EXPECT_EQ(log.at(sw, "pull_drawer_handle.enabled"), 0.0);
  EXPECT_EQ(log.at(sw, "keep_joint_config.weight"), 0.2);
  EXPECT_EQ(log.at(sw - 1, "keep_joint_config.weight"), 1.0);
  for (std::size_t r = sw; r < log.rows.size() && log.at(r, "time") <= s.t_switch + 1.0; ++r) {
    const double dt = log.at(r, "time") - log.at(r - 1, "time");
    for (std::size_t j = 0; j < names.size(); ++j) {
      const std::string c = "qdot[pr2." + names[j] + "]";
      const double ratio = std::abs(log.at(r, c) - log.at(r - 1, c)) / dt / limit[j];
      if (ratio > s.worst_ratio) {
        s.worst_ratio = ratio;
        s.worst_joint = c;
        s.worst_time = log.at(r, "time");
      }
    }
  }
  for (std::size_t r = sw; r < log.rows.size(); ++r) {
    if (!std::isnan(log.at(r, "pull_drawer_handle.distance")) &&
        log.at(r, "object[upper_drawer.upper_drawer_joint]") < 0.34) {
      s.worst_on_handle = std::max(s.worst_on_handle, log.at(r, "pull_drawer_handle.distance"));
    }
    s.opened = std::max(s.opened, log.at(r, "object[upper_drawer.upper_drawer_joint]"));
  }
  std::printf(
      "[ measured ] %s: switch at t=%.3f s; largest |dqdot|/dt over the next second "
      "%.3f of its limit (%s at t=%.3f s); drawer opened %.4f m, gripper at most %.2f mm "
      "off the handle\n",
      tag.c_str(), s.t_switch, s.worst_ratio, s.worst_joint.c_str(), s.worst_time, s.opened,
      s.worst_on_handle * 1e3);
  return s;
}

TEST(TaskSwitching, ATransitionTimeBlendsEnableDisableAndWeightWithoutAJump) {
  const SwitchRun at_once = run_switch(false);
  const SwitchRun blended = run_switch(true);
  // As shipped the switch steps a joint's velocity by half its acceleration limit in one cycle
  // (the torso: 0.07 m/s^2 of 0.13; else this test shows nothing).
  EXPECT_GE(at_once.worst_ratio, 0.3) << at_once.worst_joint;
  // Blended: no step, every joint far inside its limit, at the same switch.
  EXPECT_LE(blended.worst_ratio, 0.1 * at_once.worst_ratio)
      << blended.worst_joint << " at t=" << blended.worst_time;
  EXPECT_NEAR(blended.t_switch, at_once.t_switch, 1e-9);
  EXPECT_GE(blended.opened, 0.30);
  EXPECT_LT(blended.worst_on_handle, 0.005);
}

}  // namespace
}  // namespace itasc::runtime
