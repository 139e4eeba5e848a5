// The comanipulation example (examples/08_pr2_comanipulation, issue 15), judged from the log of
// `itasc run` with our own forward kinematics of the URDFs at the logged joints: the grippers
// keep their relative pose while they carry the tray, the tray moves the way the person pushes
// and comes to rest after each push, the head keeps the tray on its axis, no joint leaves its
// limits, and the application reaches its final state.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "itasc/kinematics/model.hpp"
#include "itasc/model/catalog.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/engine.hpp"
#include "run_log.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

namespace kin = itasc::kinematics;

const std::string kApp = "examples/08_pr2_comanipulation/app.lua";
const std::string kForce = "wrench[pr2.r_gripper_tool_frame].f";  // + x, y, z

// The PR2 (at the world origin, as the example places it) at a logged row.
struct Pr2 {
  Pr2() {
    Diagnostics d;
    model = kin::load_urdf_file("robots/pr2.urdf", d);
    EXPECT_TRUE(model) << itasc::testing::rendered(d);
    data = std::make_unique<kin::Data>(*model);
    names = model->q_names();
  }
  void at(const itasc::testing::RunLog& log, std::size_t row) {
    Eigen::VectorXd q(model->nq());
    for (int j = 0; j < model->nq(); ++j) {
      q[j] = log.num(row, "q[pr2." + names[static_cast<std::size_t>(j)] + "]");
    }
    EXPECT_TRUE(kin::forward_kinematics(*model, *data, q).ok());
  }
  Eigen::Isometry3d pose(const std::string& frame) const {
    return kin::frame_pose(*data, *model->frame_index(frame));
  }
  std::optional<kin::KinematicModel> model;
  std::unique_ptr<kin::Data> data;
  std::vector<std::string> names;
};

double angle_of(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

// A task between two frames of one robot (hold_grasp: the right gripper to the left one): its
// rows are the derivative of its feature coordinates by every joint, both arms' columns in them
// and the torso's zero (it moves both grippers alike), checked by central differences of the
// coordinates the engine itself measures.
TEST(Comanipulation, ATaskBetweenTwoFramesOfOneRobotTakesBothChainsJacobians) {
  Diagnostics d;
  model::LoadAndCheckOptions lo;
  static const model::Catalog catalog = runtime_catalog();
  lo.catalog = &catalog;
  auto m = model::load_and_check(kApp, lo, d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  DeployOptions o;
  o.load_statecharts = false;
  auto e = Engine::deploy(*m, o, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  std::size_t ti = 0;
  while (ti < e->task_count() && e->task(ti).name != "hold_grasp") ++ti;
  ASSERT_LT(ti, e->task_count());
  // An asymmetric, bent configuration inside the limits.
  std::vector<double> q(e->q().begin(), e->q().end());
  for (std::size_t j = 0; j < q.size(); ++j) {
    const double lo_j = std::max(e->lower_limits()[j], -2.0),
                 hi_j = std::min(e->upper_limits()[j], 2.0);
    q[j] = lo_j + (hi_j - lo_j) * (0.3 + 0.4 * std::fmod(0.618 * static_cast<double>(j + 1), 1.0));
  }
  ASSERT_TRUE(e->set_configuration(q).ok());
  const Eigen::MatrixXd A = e->task_rows(ti);
  ASSERT_EQ(A.rows(), 6);
  ASSERT_EQ(A.cols(), static_cast<Eigen::Index>(q.size()));
  const auto names = e->joint_names();
  double arm_left = 0.0, arm_right = 0.0;
  for (std::size_t j = 0; j < q.size(); ++j) {
    const double h = 1e-6;
    std::vector<double> up = q, down = q;
    up[j] += h;
    down[j] -= h;
    ASSERT_TRUE(e->set_configuration(up).ok());
    const std::vector<double> yu(e->task(ti).y.begin(), e->task(ti).y.end());
    ASSERT_TRUE(e->set_configuration(down).ok());
    const std::vector<double> yd(e->task(ti).y.begin(), e->task(ti).y.end());
    for (int k = 0; k < 6; ++k) {
      const double numeric =
          (yu[static_cast<std::size_t>(k)] - yd[static_cast<std::size_t>(k)]) / (2 * h);
      EXPECT_NEAR(A(k, static_cast<Eigen::Index>(j)), numeric, 1e-5)
          << names[j] << " row " << k + 1;
    }
    const double col = A.col(static_cast<Eigen::Index>(j)).norm();
    if (names[j].starts_with("pr2.l_")) arm_left += col;
    if (names[j].starts_with("pr2.r_")) arm_right += col;
    if (names[j] == "pr2.torso_lift_joint" || names[j].starts_with("pr2.head")) {
      EXPECT_LT(col, 1e-9) << names[j];
    }
  }
  EXPECT_GT(arm_left, 0.5);
  EXPECT_GT(arm_right, 0.5);
}

TEST(Comanipulation, ThePr2CarriesTheTrayWithThePersonAndPutsItDown) {
  const auto r = itasc::testing::itasc_run(kApp, "comanipulation");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto& log = r.log;
  ASSERT_GT(log.rows.size(), 1000u) << r.output;
  EXPECT_EQ(log.text(log.rows.size() - 1, "state[application]"), "root.stopped");
  EXPECT_NE(r.output.find("completed: pr2_comanipulation reached its final state root.stopped"),
            std::string::npos)
      << r.output;
  const std::size_t grasped = log.find_event("e_grasped");
  const std::size_t release = log.find_event("e_release", grasped);
  ASSERT_LT(release, log.rows.size()) << r.output;

  Pr2 pr2;
  ASSERT_TRUE(pr2.model);
  // At the grasp: each tool frame on its handle (the tray's frames where the scene puts it),
  // and the tray's pose in the right gripper, which it keeps while carried.
  pr2.at(log, grasped);
  // robots/tray.urdf: the handles 0.17 m before the centre, 0.188 m either side, raised 0.3 rad.
  const Eigen::Isometry3d tray0(Eigen::Translation3d(0.9, 0.0, 0.715));
  const Eigen::AngleAxisd raised(-0.3, Eigen::Vector3d::UnitY());
  const Eigen::Isometry3d left_handle = tray0 * Eigen::Translation3d(-0.17, 0.188, 0.0) * raised;
  const Eigen::Isometry3d right_handle = tray0 * Eigen::Translation3d(-0.17, -0.188, 0.0) * raised;
  for (const auto& [frame, handle] : {std::pair{"l_gripper_tool_frame", left_handle},
                                      std::pair{"r_gripper_tool_frame", right_handle}}) {
    const Eigen::Isometry3d T = pr2.pose(frame);
    EXPECT_LT((T.translation() - handle.translation()).norm(), 0.002) << frame;
    EXPECT_LT(angle_of(T.linear().transpose() * handle.linear()), 0.02) << frame;
  }
  const Eigen::Isometry3d right_T_tray = pr2.pose("r_gripper_tool_frame").inverse() * tray0;
  const Eigen::Isometry3d rel0 =
      pr2.pose("r_gripper_tool_frame").inverse() * pr2.pose("l_gripper_tool_frame");

  // Carrying (grasp to release): the grippers' relative pose as at the grasp, within 2 mm and
  // 0.02 rad; the tray's centre where the right gripper carries it.
  std::vector<Eigen::Vector3d> centre(log.rows.size(), Eigen::Vector3d::Zero());
  double worst_p = 0.0, worst_r = 0.0;
  for (std::size_t i = grasped; i < release; ++i) {
    pr2.at(log, i);
    const Eigen::Isometry3d Tr = pr2.pose("r_gripper_tool_frame");
    const Eigen::Isometry3d rel = Tr.inverse() * pr2.pose("l_gripper_tool_frame");
    worst_p = std::max(worst_p, (rel.translation() - rel0.translation()).norm());
    worst_r = std::max(worst_r, angle_of(rel0.linear().transpose() * rel.linear()));
    centre[i] = (Tr * right_T_tray).translation();
  }
  EXPECT_LT(worst_p, 0.002);
  EXPECT_LT(worst_r, 0.02);

  // The pushes as the driver played them (the log's wrench columns): while one lasts beyond
  // the dead band (3 N, plus 1 N so that the tray moves at 4 mm/s at least), the tray's velocity
  // within 10 degrees of it; within 0.5 s after it, at rest (< 1 mm/s).
  const double dt = log.num(1, "time") - log.num(0, "time");
  auto velocity = [&](std::size_t i) {  // central difference over 10 ms
    return Eigen::Vector3d((centre[i + 5] - centre[i - 5]) / (10 * dt));
  };
  auto force = [&](std::size_t i) {
    return Eigen::Vector3d(log.num(i, kForce + "x"), log.num(i, kForce + "y"),
                           log.num(i, kForce + "z"));
  };
  int pushes = 0;
  double worst_angle = 0.0, worst_rest = 0.0, moved = 0.0;
  for (std::size_t i = grasped + 5; i + 5 < release; ++i) {
    const Eigen::Vector3d f = force(i);
    if (f.norm() > 0.0 && force(i - 1).norm() == 0.0) ++pushes;
    if (f.norm() >= 4.0) {
      const Eigen::Vector3d v = velocity(i);
      const double a = std::acos(std::clamp(v.dot(f) / (v.norm() * f.norm()), -1.0, 1.0));
      worst_angle = std::max(worst_angle, a);
      moved = std::max(moved, v.norm());
    }
    if (f.norm() == 0.0 && force(i - 1).norm() > 0.0) {  // a push ended: 0.5 s later, at rest
      const std::size_t k = i + static_cast<std::size_t>(std::lround(0.5 / dt));
      if (k + 5 < release) worst_rest = std::max(worst_rest, velocity(k).norm());
    }
  }
  EXPECT_EQ(pushes, 3);  // forward, to the left, up
  EXPECT_LT(worst_angle, 10.0 * M_PI / 180.0);
  EXPECT_LT(worst_rest, 0.001);
  EXPECT_GT(moved, 0.03);

  // The head: its x axis through the tray's centre within 2 degrees, from 1 s on (the tray on
  // the table before the grasp, carried after it, put down after the release).
  Eigen::Vector3d tray_now = tray0.translation();
  double worst_head = 0.0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    if (i >= grasped && i < release) tray_now = centre[i];
    if (log.num(i, "time") < 1.0) continue;
    pr2.at(log, i);
    const Eigen::Isometry3d H = pr2.pose("head_plate_frame");
    const Eigen::Vector3d to = (tray_now - H.translation()).normalized();
    worst_head = std::max(worst_head, std::acos(std::clamp(to.dot(H.linear().col(0)), -1.0, 1.0)));
  }
  EXPECT_LT(worst_head, 2.0 * M_PI / 180.0);

  // Joint limits: inside at every row; the simulation never had to clamp.
  for (int j = 0; j < pr2.model->nq(); ++j) {
    const double lo = pr2.model->lower_limits()[j], hi = pr2.model->upper_limits()[j];
    for (std::size_t i = 0; i < log.rows.size(); ++i) {
      const double q = log.num(i, "q[pr2." + pr2.names[static_cast<std::size_t>(j)] + "]");
      ASSERT_TRUE(q >= lo && q <= hi) << pr2.names[static_cast<std::size_t>(j)] << " = " << q;
    }
  }
  EXPECT_EQ(log.num(log.rows.size() - 1, "clamps"), 0.0);
  std::printf(
      "[ measured ] comanipulation: grasped at t=%.3f s; carrying, the grippers' relative pose "
      "within %.3f mm and %.4f rad; %d pushes, the tray at most %.2f deg off the push at up to "
      "%.1f mm/s, at most %.3f mm/s 0.5 s after each; head at most %.2f deg off the tray; "
      "root.stopped at t=%.3f s\n",
      log.num(grasped, "time"), worst_p * 1e3, worst_r, pushes, worst_angle * 180 / M_PI,
      moved * 1e3, worst_rest * 1e3, worst_head * 180 / M_PI, log.num(log.rows.size() - 1, "time"));
}

}  // namespace
}  // namespace itasc::runtime
