// itasc::MujocoDriver on the shipped PR2 and cupboard, with the DriverContext built by hand as
// the engine builds it: the model MuJoCo compiles is checked against Orocos KDL, the servos
// against first-order dynamics, the grasp against the weld's physics, bad input against the
// exact diagnostics.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <Eigen/Dense>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "alloc_counter.hpp"
#include "itasc/core/source.hpp"
#include "itasc/drivers/mujoco.hpp"
#include "itasc/kinematics/model.hpp"
#include "support.hpp"

namespace {

using itasc::Diagnostics;
using itasc::drivers::MujocoDriver;
using itasc::drivers::MujocoOptions;
namespace rt = itasc::runtime;

const std::string kRobots = itasc::testing::source_path("robots") + "/";

std::string render(const Diagnostics& d) {
  std::string out;
  for (const auto& x : d.items()) out += itasc::format_line(x) + "\n";
  return out;
}

// A SceneEntity as the engine fills it: joints in the kinematics' q order, efforts from urdfdom.
rt::SceneEntity entity(const std::string& name, bool robot, const std::string& urdf,
                       const Eigen::Isometry3d& location, int offset) {
  Diagnostics diags;
  itasc::kinematics::UrdfOptions lo;
  lo.controlled = robot;
  const auto km = itasc::kinematics::load_urdf_file(urdf, diags, lo);
  EXPECT_TRUE(km.has_value()) << render(diags);
  const auto u = urdf::parseURDFFile(urdf);
  rt::SceneEntity e;
  e.name = name;
  e.robot = robot;
  e.urdf = urdf;
  e.root_link = km->links()[0].name;
  e.location = location;
  e.offset = offset;
  for (int i = 0; i < km->nq(); ++i) {
    const auto& j = km->q_joint(i);
    const auto uj = u->getJoint(j.name);
    rt::SceneJoint sj;
    sj.name = j.name;
    sj.lower = j.lower;
    sj.upper = j.upper;
    sj.velocity_limit = j.velocity_limit;
    sj.effort_limit = uj && uj->limits ? uj->limits->effort : 0.0;
    sj.revolute = j.type != itasc::kinematics::JointType::Prismatic;
    sj.initial = km->initial_configuration()[i];
    e.joints.push_back(sj);
  }
  return e;
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// The drawer example's scene: the PR2 at the origin, the cupboard in front of it; the right
// tool frame and the handle form the grasp pair.
rt::DriverContext drawer_context(const Eigen::Isometry3d& cupboard = at(0.8, 0, 0),
                                 const std::string& pr2 = kRobots + "pr2.urdf",
                                 const std::string& cupboard_urdf = kRobots + "cupboard.urdf") {
  rt::DriverContext c;
  c.name = "pr2_driver";
  c.path = "app.drivers[1]";
  c.period = 0.001;
  c.entities.push_back(entity("pr2", true, pr2, Eigen::Isometry3d::Identity(), 0));
  c.entities.push_back(entity("upper_drawer", false, cupboard_urdf, cupboard, 0));
  for (const auto& j : c.entities[0].joints) c.joint_names.push_back("pr2." + j.name);
  for (const auto& j : c.entities[1].joints)
    c.object_joint_names.push_back("upper_drawer." + j.name);
  c.frames = {"pr2.r_gripper_tool_frame", "upper_drawer.handle", "upper_drawer.cupboard"};
  c.grasp_pairs.push_back({0, 1, 0});
  c.robot = 0;
  return c;
}

// The drawer example's driver properties (examples/open_drawer/pr2driver.lua).
MujocoOptions example_options() {
  MujocoOptions o;
  o.robot = "pr2";
  o.grasp_distance = 0.005;
  o.initial_positions = {{"torso_lift_joint", 0.25},      {"r_shoulder_pan_joint", -0.2},
                         {"r_shoulder_lift_joint", 0.3},  {"r_upper_arm_roll_joint", -1.0},
                         {"r_elbow_flex_joint", -1.4},    {"r_forearm_roll_joint", 1.0},
                         {"r_wrist_flex_joint", -0.9},    {"r_wrist_roll_joint", 0.0},
                         {"l_shoulder_pan_joint", 0.2},   {"l_shoulder_lift_joint", 0.3},
                         {"l_upper_arm_roll_joint", 1.0}, {"l_elbow_flex_joint", -1.4},
                         {"l_forearm_roll_joint", -1.0},  {"l_wrist_flex_joint", -0.9},
                         {"l_wrist_roll_joint", 0.0},     {"head_pan_joint", 0.0},
                         {"head_tilt_joint", 0.5}};
  return o;
}

struct Rig {
  rt::DriverContext ctx;
  rt::Measured measured;
  rt::Command command;
  rt::DriverView view;
  std::unique_ptr<MujocoDriver> driver;
  Diagnostics diags;
  bool opened = false;

  Rig(MujocoOptions o, rt::DriverContext c) : ctx(std::move(c)) {
    measured.q.assign(ctx.joint_names.size(), 0.0);
    measured.qdot.assign(ctx.joint_names.size(), 0.0);
    measured.object_q.assign(ctx.object_joint_names.size(), 0.0);
    measured.object_q_measured.assign(ctx.object_joint_names.size(), 0);
    command.qdot.assign(ctx.joint_names.size(), 0.0);
    driver = std::make_unique<MujocoDriver>(std::move(o), ctx);
    opened = driver->open(measured, diags);
  }
  int joint(const std::string& name) const {
    for (std::size_t i = 0; i < ctx.joint_names.size(); ++i) {
      if (ctx.joint_names[i] == "pr2." + name) return static_cast<int>(i);
    }
    ADD_FAILURE() << "no joint " << name;
    return 0;
  }
  rt::Status period() {
    const rt::Status s = driver->write(command, view);
    if (!s.ok()) return s;
    return driver->read(measured);
  }
  const mjModel* m() const { return driver->mujoco_model(); }
  const mjData* d() const { return driver->mujoco_data(); }
  int body(const std::string& name) const { return mj_name2id(m(), mjOBJ_BODY, name.c_str()); }
  Eigen::Vector3d body_pos(const std::string& name) const {
    const int b = body(name);
    return Eigen::Vector3d(d()->xpos[3 * b], d()->xpos[3 * b + 1], d()->xpos[3 * b + 2]);
  }
};

std::vector<std::string> events_of(MujocoDriver& driver, std::string_view event) {
  std::vector<std::string> raised;
  driver.on_event(event, {}, [&](std::string_view e) { raised.emplace_back(e); });
  return raised;
}

// The world pose of a KDL chain's tip at the driver's configuration.
Eigen::Isometry3d kdl_pose(const std::string& urdf, const std::string& tip, const Rig& rig) {
  KDL::Tree tree;
  EXPECT_TRUE(kdl_parser::treeFromFile(urdf, tree));
  KDL::Chain chain;
  EXPECT_TRUE(tree.getChain("base_footprint", tip, chain));
  KDL::JntArray q(chain.getNrOfJoints());
  unsigned k = 0;
  for (const KDL::Segment& s : chain.segments) {
    if (s.getJoint().getType() == KDL::Joint::None) continue;
    q(k++) = rig.measured.q[rig.joint(s.getJoint().getName())];
  }
  KDL::Frame f;
  KDL::ChainFkSolverPos_recursive(chain).JntToCart(q, f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    T.translation()[r] = f.p[r];
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = f.M(r, c);
  }
  return T;
}

Eigen::Isometry3d mj_pose(const Rig& rig, const std::string& body) {
  const int b = rig.body(body);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = rig.body_pos(body);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = rig.d()->xmat[9 * b + 3 * r + c];
  return T;
}

TEST(MujocoDriver, CompilesTheDrawerSceneWithThePublishedMasses) {
  Rig rig(example_options(), drawer_context());
  ASSERT_TRUE(rig.opened) << render(rig.diags);
  // 17 PR2 joints, the drawer's slide and the door's hinge; every one a MuJoCo joint with one dof.
  EXPECT_EQ(rig.m()->njnt, 19);
  EXPECT_EQ(rig.m()->nv, 19);
  EXPECT_EQ(rig.m()->nu, 17);
  // pr2_description's moving masses (torso, two arms with lumped fingers, head) and the drawer.
  double pr2 = 0.0;
  for (int b = 1; b < rig.m()->nbody; ++b) {
    if (std::string_view(mj_id2name(rig.m(), mjOBJ_BODY, b)).starts_with("pr2/")) {
      pr2 += rig.m()->body_mass[b];
    }
  }
  const double arm =
      25.799322 + 2.74988 + 0.1 + 6.01769 + 1.90327 + 0.1 + 2.57968 + 0.61402 + 0.1 + 1.0136;
  EXPECT_NEAR(pr2, 36.248046 + 2 * arm + 6.339 + 4.479, 1e-9);
  EXPECT_DOUBLE_EQ(rig.m()->body_mass[rig.body("upper_drawer/upper_drawer")], 2.0);
  // The drawer's slide: limits, damping and friction from robots/cupboard.urdf.
  const int slide = mj_name2id(rig.m(), mjOBJ_JOINT, "upper_drawer/upper_drawer_joint");
  EXPECT_EQ(rig.m()->jnt_limited[slide], 1);
  EXPECT_DOUBLE_EQ(rig.m()->jnt_range[2 * slide + 1], 0.45);
  EXPECT_DOUBLE_EQ(rig.m()->dof_damping[rig.m()->jnt_dofadr[slide]], 10.0);
  EXPECT_DOUBLE_EQ(rig.m()->dof_frictionloss[rig.m()->jnt_dofadr[slide]], 8.0);
  // Servo force limits are the URDF efforts.
  EXPECT_DOUBLE_EQ(rig.driver->force_limits()[rig.joint("r_shoulder_lift_joint")], 30.0);
  EXPECT_DOUBLE_EQ(rig.driver->force_limits()[rig.joint("r_wrist_flex_joint")], 10.0);
  // The first measurement is the initial configuration, at rest, the drawer closed.
  EXPECT_DOUBLE_EQ(rig.measured.q[rig.joint("r_elbow_flex_joint")], -1.4);
  EXPECT_DOUBLE_EQ(rig.measured.q[rig.joint("torso_lift_joint")], 0.25);
  EXPECT_EQ(rig.measured.object_q[0], 0.0);
  EXPECT_EQ(rig.measured.object_q_measured[0], 1);
}

// The body tree MuJoCo compiled puts every frame where Orocos KDL (reading the same URDF through
// kdl_parser) puts it, at seeded random configurations.
TEST(MujocoDriver, FramesMatchKdl) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 6; ++trial) {
    MujocoOptions o = example_options();
    const rt::DriverContext ctx = drawer_context();
    o.initial_positions.clear();
    for (const auto& j : ctx.entities[0].joints) {
      const double lo = std::isfinite(j.lower) ? j.lower : -3.0;
      const double hi = std::isfinite(j.upper) ? j.upper : 3.0;
      o.initial_positions.push_back({j.name, std::uniform_real_distribution<double>(lo, hi)(rng)});
    }
    Rig rig(o, ctx);
    ASSERT_TRUE(rig.opened) << render(rig.diags);
    for (const char* tip : {"r_gripper_tool_frame", "l_gripper_tool_frame", "head_plate_frame"}) {
      const Eigen::Isometry3d k = kdl_pose(kRobots + "pr2.urdf", tip, rig);
      const Eigen::Isometry3d m = mj_pose(rig, std::string("pr2/") + tip);
      EXPECT_LT((k.matrix() - m.matrix()).cwiseAbs().maxCoeff(), 1e-9) << tip << " trial " << trial;
    }
  }
  // The cupboard's SceneElement places its root; the closed handle is 0.04 m before the front.
  Rig rig(example_options(), drawer_context(at(0.8, 0.1, 0.0)));
  ASSERT_TRUE(rig.opened);
  EXPECT_LT((rig.body_pos("upper_drawer/handle") - Eigen::Vector3d(0.76, 0.1, 0.75)).norm(), 1e-12);
}

// Measured velocities are the servo's response, not the command: a step on the elbow rises as
// a first-order lag with the bandwidth's time constant (10 ms at the default 100/s).
TEST(MujocoDriver, MeasuresTheServoResponseNotTheCommand) {
  Rig rig(example_options(), drawer_context());
  ASSERT_TRUE(rig.opened) << render(rig.diags);
  const int elbow = rig.joint("r_elbow_flex_joint");
  const double q0 = rig.measured.q[elbow];
  rig.command.qdot[elbow] = 0.5;
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(rig.period().ok());
  // 1 - e^-1 = 0.63 of the step after one time constant (coupling to the other links shifts it).
  EXPECT_GT(rig.measured.qdot[elbow], 0.5 * 0.5);
  EXPECT_LT(rig.measured.qdot[elbow], 0.5 * 0.8);
  for (int k = 0; k < 490; ++k) ASSERT_TRUE(rig.period().ok());
  EXPECT_NEAR(rig.measured.qdot[elbow], 0.5, 0.01);
  // 0.5 s at 0.5 rad/s, less the lag's 10 ms.
  EXPECT_NEAR(rig.measured.q[elbow] - q0, 0.5 * (0.5 - 0.01), 0.01);
  EXPECT_NEAR(rig.measured.time, 0.5, 1e-9);
  EXPECT_GT(rig.driver->tracking()[elbow].max, 0.4);  // the step itself
  EXPECT_LT(rig.driver->tracking()[elbow].rms, 0.1);
}

// Under gravity, the compensation (the PR2's counterbalance) keeps an arm at rest where it is;
// without it, zero velocity setpoints leave the weight to the servo, which sags.
TEST(MujocoDriver, GravityCompensationHoldsTheArm) {
  for (bool compensate : {true, false}) {
    MujocoOptions o = example_options();
    o.gravity_compensation = compensate;
    Rig rig(o, drawer_context());
    ASSERT_TRUE(rig.opened) << render(rig.diags);
    const std::vector<double> q0 = rig.measured.q;
    for (int k = 0; k < 1000; ++k) ASSERT_TRUE(rig.period().ok());
    double drift = 0.0;
    for (std::size_t i = 0; i < q0.size(); ++i)
      drift = std::max(drift, std::abs(rig.measured.q[i] - q0[i]));
    if (compensate) {
      EXPECT_LT(drift, 1e-6);
    } else {
      EXPECT_GT(drift, 0.01);  // the shoulder, loaded by the whole arm beyond its 30 N m
    }
  }
}

// A servo never pushes harder than its force limit: the elbow, limited to 2 N m, accelerates
// much less than with its 30 N m effort.
TEST(MujocoDriver, ServoForceStaysWithinItsLimit) {
  double reached[2] = {0, 0};
  for (int limited = 0; limited < 2; ++limited) {
    MujocoOptions o = example_options();
    if (limited) o.force_limits = {{"r_elbow_flex_joint", 2.0}};
    Rig rig(o, drawer_context());
    ASSERT_TRUE(rig.opened) << render(rig.diags);
    const int elbow = rig.joint("r_elbow_flex_joint");
    const int act = mj_name2id(rig.m(), mjOBJ_ACTUATOR, "pr2/r_elbow_flex_joint");
    rig.command.qdot[elbow] = 2.0;
    for (int k = 0; k < 20; ++k) {
      ASSERT_TRUE(rig.period().ok());
      EXPECT_LE(std::abs(rig.d()->actuator_force[act]), limited ? 2.0 + 1e-9 : 30.0 + 1e-9);
    }
    reached[limited] = rig.measured.qdot[elbow];
  }
  EXPECT_GT(reached[0], 1.5);
  EXPECT_LT(reached[1], 0.5 * reached[0]);
}

// The right arm's 7 joints (resolved-rate control on MuJoCo's own Jacobian of the tool body).
struct ArmControl {
  std::vector<int> joints;  // into q
  std::vector<int> dofs;    // MuJoCo dofs
  explicit ArmControl(const Rig& rig) {
    for (const char* n : {"r_shoulder_pan_joint", "r_shoulder_lift_joint", "r_upper_arm_roll_joint",
                          "r_elbow_flex_joint", "r_forearm_roll_joint", "r_wrist_flex_joint",
                          "r_wrist_roll_joint"}) {
      joints.push_back(rig.joint(n));
      dofs.push_back(
          rig.m()->jnt_dofadr[mj_name2id(rig.m(), mjOBJ_JOINT, (std::string("pr2/") + n).c_str())]);
    }
  }
  // Moves the tool towards `target` (orientation held at `R`) with feed-forward velocity `v`.
  void command(Rig& rig, const Eigen::Vector3d& target, const Eigen::Matrix3d& R,
               const Eigen::Vector3d& v) const {
    const int nv = rig.m()->nv;
    std::vector<double> jp(3 * nv), jr(3 * nv);
    mj_jacBody(rig.m(), rig.d(), jp.data(), jr.data(), rig.body("pr2/r_gripper_tool_frame"));
    Eigen::Matrix<double, 6, 7> J;
    for (int c = 0; c < 7; ++c)
      for (int r = 0; r < 3; ++r) {
        J(r, c) = jp[r * nv + dofs[c]];
        J(r + 3, c) = jr[r * nv + dofs[c]];
      }
    const Eigen::Isometry3d T = mj_pose(rig, "pr2/r_gripper_tool_frame");
    const Eigen::AngleAxisd e(R * T.linear().transpose());
    Eigen::Matrix<double, 6, 1> twist;
    twist << v + 5.0 * (target - T.translation()), 5.0 * e.angle() * e.axis();
    const Eigen::Matrix<double, 6, 6> JJt =
        J * J.transpose() + 1e-4 * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::Matrix<double, 7, 1> qd = J.transpose() * JJt.ldlt().solve(twist);
    for (int c = 0; c < 7; ++c) rig.command.qdot[joints[c]] = qd[c];
  }
};

// A cupboard placed so that the closed handle is at the right tool frame.
rt::DriverContext handle_at_gripper(const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  Rig probe(example_options(), drawer_context());
  EXPECT_TRUE(probe.opened);
  const Eigen::Vector3d tool = probe.body_pos("pr2/r_gripper_tool_frame");
  const Eigen::Vector3d p = tool - Eigen::Vector3d(-0.04, 0, 0.75) + offset;
  return drawer_context(at(p.x(), p.y(), p.z()));
}

// The weld closes only within grasp_distance, holds while the arm pulls the drawer 0.2 m open
// against its friction, and opens on e_release: the drawer then stops, and stays when the arm
// moves on.
TEST(MujocoDriver, GraspIsAWeldThatPullsTheDrawer) {
  {
    Rig far(example_options(), handle_at_gripper(Eigen::Vector3d(0.0, 0.0, 0.01)));
    ASSERT_TRUE(far.opened) << render(far.diags);
    EXPECT_NEAR(far.driver->grasp_pair_distance(0), 0.01, 1e-9);
    EXPECT_EQ(events_of(*far.driver, "e_grasp"), std::vector<std::string>{"e_grasp_failed"});
    EXPECT_FALSE(far.driver->grasping());
  }
  Rig rig(example_options(), handle_at_gripper(Eigen::Vector3d(0.0, 0.003, 0.0)));
  ASSERT_TRUE(rig.opened) << render(rig.diags);
  const ArmControl arm(rig);
  const Eigen::Isometry3d T0 = mj_pose(rig, "pr2/r_gripper_tool_frame");
  const Eigen::Vector3d pull(-0.1, 0, 0);  // m/s, out along the drawer's axis (world -x)

  // Without the grasp, the arm moves away and the drawer stays shut.
  {
    Rig free(example_options(), handle_at_gripper());
    const ArmControl a(free);
    for (int k = 0; k < 500; ++k) {
      a.command(free, T0.translation() + pull * (k * 0.001), T0.linear(), pull);
      ASSERT_TRUE(free.period().ok());
    }
    EXPECT_LT(free.measured.object_q[0], 1e-6);
  }

  EXPECT_EQ(events_of(*rig.driver, "e_grasp"), std::vector<std::string>{"e_grasped"});
  EXPECT_TRUE(rig.driver->grasping());
  const double held = rig.driver->grasp_pair_distance(0);  // 3 mm, kept by the weld
  double worst = 0.0, friction = 0.0;
  for (int k = 0; k < 2000; ++k) {
    arm.command(rig, T0.translation() + pull * (k * 0.001), T0.linear(), pull);
    ASSERT_TRUE(rig.period().ok());
    worst = std::max(worst, std::abs(rig.driver->grasp_pair_distance(0) - held));
    // The drawer slides against its dry friction: MuJoCo's friction force on its dof.
    for (int e = 0; e < rig.d()->nefc; ++e) {
      if (rig.d()->efc_type[e] == mjCNSTR_FRICTION_DOF && k > 500) {
        friction = std::max(friction, std::abs(rig.d()->efc_force[e]));
      }
    }
  }
  EXPECT_NEAR(friction, 8.0, 0.1);  // robots/cupboard.urdf's <dynamics friction="8"/>
  EXPECT_NEAR(rig.measured.object_q[0], 0.2, 0.01);
  EXPECT_LT(worst, 0.002);

  EXPECT_EQ(events_of(*rig.driver, "e_release"), std::vector<std::string>{"e_released"});
  EXPECT_FALSE(rig.driver->grasping());
  // Friction (8 N on 2 kg) stops the drawer within a few millimetres of where it was let go.
  const double released = rig.measured.object_q[0];
  for (int k = 0; k < 500; ++k) {
    arm.command(rig, T0.translation() + pull * 2.0 + Eigen::Vector3d(-0.05, 0, 0) * (k * 0.001),
                T0.linear(), Eigen::Vector3d(-0.05, 0, 0));
    ASSERT_TRUE(rig.period().ok());
  }
  EXPECT_NEAR(rig.measured.object_q[0], released, 0.005);
}

// Reading and writing after open() allocate nothing.
TEST(MujocoDriver, PeriodAllocatesNothing) {
  Rig rig(example_options(), drawer_context());
  ASSERT_TRUE(rig.opened) << render(rig.diags);
  rig.command.qdot[rig.joint("r_elbow_flex_joint")] = 0.3;
  itasc::testing::AllocationCounter counter;
  for (int k = 0; k < 200; ++k) {
    if (!rig.period().ok()) break;
  }
  EXPECT_EQ(counter.count(), 0u);
}

// 12 s of the drawer scene at 1 kHz with the default 2 substeps: at least 20x faster than real
// time (process CPU time, so that a loaded machine does not fail it; not under the sanitizers).
TEST(MujocoDriver, RunsFasterThanRealTime) {
  Rig rig(example_options(), drawer_context());
  ASSERT_TRUE(rig.opened) << render(rig.diags);
  rig.command.qdot[rig.joint("r_elbow_flex_joint")] = 0.05;
  const std::clock_t c0 = std::clock();
  for (int k = 0; k < 12000; ++k) ASSERT_TRUE(rig.period().ok());
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("MujocoDriver: 12 s simulated in %.3f s of CPU (%.0fx real time)\n", cpu, 12.0 / cpu);
#ifndef ITASC_SANITIZE
  EXPECT_LT(cpu, 12.0 / 20.0);
#endif
}

// ---- Bad input: each a diagnostic naming the entity, at the URDF line.

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() /
           ("itasc_mujoco_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

std::string one_link_robot(const std::string& link_body) {
  return "<?xml version=\"1.0\"?>\n"
         "<robot name=\"arm\">\n"
         "  <link name=\"base\"/>\n"
         "  <joint name=\"j1\" type=\"revolute\">\n"
         "    <parent link=\"base\"/>\n"
         "    <child link=\"l1\"/>\n"
         "    <axis xyz=\"0 0 1\"/>\n"
         "    <limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>\n"
         "  </joint>\n" +
         link_body + "</robot>\n";
}

rt::DriverContext one_robot(const std::string& urdf) {
  rt::DriverContext c;
  c.name = "arm_driver";
  c.path = "app.drivers[1]";
  c.entities.push_back(entity("arm", true, urdf, Eigen::Isometry3d::Identity(), 0));
  c.joint_names = {"arm.j1"};
  return c;
}

TEST(MujocoDriver, MovingLinkWithoutMassIsDiagnosedAtItsLink) {
  TempDir dir;
  const std::string urdf = dir.write("arm.urdf", one_link_robot("  <link name=\"l1\"/>\n"));
  Rig rig(MujocoOptions{}, one_robot(urdf));
  EXPECT_FALSE(rig.opened);
  EXPECT_EQ(render(rig.diags),
            urdf +
                ":10: err@ app.drivers[1]: MujocoDriver: MuJoCo cannot compile entity 'arm', "
                "'l1': mass and inertia of moving bodies must be larger than mjMINVAL\n");
  EXPECT_EQ(rig.diags.items()[0].help,
            "give the link (or a link it carries) an <inertial> with mass and inertia");
  // Nothing runs on a driver that did not open.
  EXPECT_EQ(rig.driver->read(rig.measured).code, rt::StatusCode::NotConfigured);
  EXPECT_EQ(rig.driver->write(rig.command, rig.view).code, rt::StatusCode::NotConfigured);
}

TEST(MujocoDriver, MissingMeshIsDiagnosedAtItsLink) {
  TempDir dir;
  const std::string urdf = dir.write(
      "arm.urdf", one_link_robot("  <link name=\"l1\">\n"
                                 "    <inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" "
                                 "ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>\n"
                                 "    <collision><geometry><mesh filename=\"meshes/l1.stl\"/>"
                                 "</geometry></collision>\n"
                                 "  </link>\n"));
  Rig rig(MujocoOptions{}, one_robot(urdf));
  EXPECT_FALSE(rig.opened);
  EXPECT_EQ(render(rig.diags), urdf +
                                   ":10: err@ app.drivers[1]: MujocoDriver: entity 'arm', link "
                                   "'l1': mesh file '" +
                                   (dir.path / "meshes/l1.stl").string() + "' not found\n");
}

TEST(MujocoDriver, PackageUriMeshIsDiagnosedWithAHelp) {
  TempDir dir;
  const std::string urdf =
      dir.write("arm.urdf",
                one_link_robot("  <link name=\"l1\">\n"
                               "    <inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" "
                               "ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>\n"
                               "    <collision><geometry><mesh filename=\"package://arm/l1.stl\"/>"
                               "</geometry></collision>\n"
                               "  </link>\n"));
  Rig rig(MujocoOptions{}, one_robot(urdf));
  EXPECT_FALSE(rig.opened);
  EXPECT_EQ(render(rig.diags), urdf +
                                   ":10: err@ app.drivers[1]: MujocoDriver: entity 'arm', link "
                                   "'l1': mesh 'package://arm/l1.stl' is a ROS package URI, "
                                   "which the driver cannot resolve\n");
  EXPECT_EQ(rig.diags.items()[0].help,
            "give the mesh as a path relative to the URDF file (or file:///absolute/path)");
}

TEST(MujocoDriver, ABoxGeometryCompilesAndMeshesLoad) {
  TempDir dir;
  // A closed mesh: a tetrahedron in binary STL.
  std::string stl(80, '\0');
  const float v[4][3] = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, {0, 0, 0.1f}};
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const std::uint32_t n = 4;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : f) {
    const float normal[3] = {0, 0, 0};
    stl.append(reinterpret_cast<const char*>(normal), 12);
    for (int k = 0; k < 3; ++k) stl.append(reinterpret_cast<const char*>(v[t[k]]), 12);
    stl.append(2, '\0');
  }
  std::filesystem::create_directories(dir.path / "meshes");
  dir.write("meshes/l1.stl", stl);
  const std::string urdf = dir.write(
      "arm.urdf", one_link_robot("  <link name=\"l1\">\n"
                                 "    <inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" "
                                 "ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>\n"
                                 "    <collision><geometry><mesh filename=\"meshes/l1.stl\"/>"
                                 "</geometry></collision>\n"
                                 "    <collision><geometry><box size=\"0.1 0.2 0.3\"/>"
                                 "</geometry></collision>\n"
                                 "  </link>\n"));
  Rig rig(MujocoOptions{}, one_robot(urdf));
  ASSERT_TRUE(rig.opened) << render(rig.diags);
  EXPECT_EQ(rig.m()->nmesh, 1);
  EXPECT_EQ(rig.m()->ngeom, 2);
}

TEST(MujocoDriver, UnknownJointInAPropertyHasADidYouMean) {
  MujocoOptions o = example_options();
  o.velocity_gains = {{"r_elbow_flex_jiont", 10.0}};
  Rig rig(o, drawer_context());
  EXPECT_FALSE(rig.opened);
  ASSERT_EQ(rig.diags.size(), 1u) << render(rig.diags);
  EXPECT_EQ(rig.diags.items()[0].path, "app.drivers[1].velocity_gains");
  EXPECT_EQ(rig.diags.items()[0].message,
            "MujocoDriver: no moving joint 'r_elbow_flex_jiont' in the scene's robots");
  EXPECT_EQ(rig.diags.items()[0].help, "did you mean 'r_elbow_flex_joint'?");
}

TEST(MujocoDriver, InitialPositionOutsideItsLimitsIsAnError) {
  MujocoOptions o = example_options();
  o.initial_positions.push_back({"r_elbow_flex_joint", 0.5});
  Rig rig(o, drawer_context());
  EXPECT_FALSE(rig.opened);
  ASSERT_EQ(rig.diags.size(), 1u) << render(rig.diags);
  EXPECT_EQ(rig.diags.items()[0].message,
            "MujocoDriver: initial position 0.500000 of joint 'r_elbow_flex_joint' is outside its "
            "limits [-2.321300, 0.000000]");
}

// A step that blows up (explicit Euler, a gain far beyond what the wrist's inertia allows) ends
// the run with a reason naming the joint and its entity, not with NaN measurements.
TEST(MujocoDriver, UnstableStepIsReportedWithTheJoint) {
  MujocoOptions o = example_options();
  o.implicit = false;
  o.velocity_gains = {{"r_wrist_roll_joint", 1e7}};
  o.force_limits = {{"r_wrist_roll_joint", 0.0}};
  Rig rig(o, drawer_context());
  ASSERT_TRUE(rig.opened) << render(rig.diags);
  // open() warned.
  ASSERT_EQ(rig.diags.size(), 1u);
  EXPECT_EQ(rig.diags.items()[0].severity, itasc::Severity::Warning);
  EXPECT_NE(rig.diags.items()[0].message.find("the servo of joint 'pr2.r_wrist_roll_joint' is too "
                                              "stiff for its inertia"),
            std::string::npos)
      << rig.diags.items()[0].message;
  rig.command.qdot[rig.joint("r_wrist_roll_joint")] = 1.0;
  rt::Status s;
  for (int k = 0; k < 1000 && s.ok(); ++k) s = rig.period();
  ASSERT_EQ(s.code, rt::StatusCode::DriverFailed);
  EXPECT_STREQ(s.reason,
               "MujocoDriver: the physics step became unstable (NaN or huge values) at joint "
               "'r_wrist_roll_joint' of entity 'pr2'; lower its servo gain, or raise substeps");
  EXPECT_EQ(rig.driver->read(rig.measured).code, rt::StatusCode::NotConfigured);
}

}  // namespace

namespace {

// The properties as a driver file gives them: checked against mujoco_driver_properties(), then
// decoded; a misspelled joint is reported at the property's line by the registry's check.
TEST(MujocoDriver, PropertiesFromAFileAreDecodedAndChecked) {
  const std::string cpf =
      "<?xml version=\"1.0\"?>\n"
      "<properties>\n"
      "  <simple name=\"substeps\" type=\"uint\"><value>4</value></simple>\n"
      "  <simple name=\"servo_bandwidth\" type=\"double\"><value>50</value></simple>\n"
      "  <simple name=\"integrator\" type=\"string\"><value>implicit</value></simple>\n"
      "  <simple name=\"gravity_compensation\" type=\"bool\"><value>0</value></simple>\n"
      "  <struct name=\"force_limits\" type=\"gains\">\n"
      "    <simple name=\"r_elbow_flex_joint\" type=\"double\"><value>12</value></simple>\n"
      "  </struct>\n"
      "  <struct name=\"velocity_gains\" type=\"gains\">\n"
      "    <simple name=\"r_wrist_flex_jiont\" type=\"double\"><value>3</value></simple>\n"
      "  </struct>\n"
      "</properties>\n";
  Diagnostics diags;
  const auto source = rt::parse_cpf(cpf, "mujoco.cpf", "app.drivers[1].config[1]", diags);
  ASSERT_TRUE(source.has_value()) << render(diags);
  const auto specs = itasc::drivers::mujoco_driver_properties();
  const rt::Config config = rt::check_config(specs, std::span(&*source, 1), {},
                                             "itasc::MujocoDriver", "app.drivers[1]", diags);
  ASSERT_TRUE(diags.empty()) << render(diags);
  const MujocoOptions o = MujocoOptions::from(config);
  EXPECT_EQ(o.substeps, 4);
  EXPECT_EQ(o.servo_bandwidth, 50.0);
  EXPECT_TRUE(o.implicit);
  EXPECT_FALSE(o.gravity_compensation);
  EXPECT_TRUE(o.gravity);                    // the default
  EXPECT_DOUBLE_EQ(o.grasp_distance, 0.01);  // the default
  ASSERT_EQ(o.force_limits.size(), 1u);
  EXPECT_EQ(o.force_limits[0].joint, "r_elbow_flex_joint");
  EXPECT_EQ(o.force_limits[0].value, 12.0);

  itasc::drivers::check_mujoco_driver(config, drawer_context(), diags);
  EXPECT_EQ(render(diags),
            "mujoco.cpf:10: err@ app.drivers[1].velocity_gains: MujocoDriver: no moving joint "
            "'r_wrist_flex_jiont' in the scene's robots\n");
  EXPECT_EQ(diags.items()[0].help, "did you mean 'r_wrist_flex_joint'?");
}

}  // namespace
