#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "itasc/runtime/components.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/properties.hpp"
#include "itasc/runtime/task_math.hpp"

namespace itasc::runtime {
namespace {

TEST(NAxesGeneratorPos, TrapezoidDurationMatchesTheClosedForm) {
  // d = 1, vmax = 0.5, amax = 1: accelerate 0.5 s, cruise, decelerate: T = d/v + v/a = 2.5 s.
  NAxesGeneratorPos g({0.5}, {1.0}, {1.0});
  const std::vector<double> start{0.0};
  ASSERT_TRUE(g.start(start).ok());
  EXPECT_NEAR(g.duration(), 2.5, 1e-12);
  // Triangle: d = 0.1, vmax = 1, amax = 1: T = 2 sqrt(d/a).
  NAxesGeneratorPos t({1.0}, {1.0}, {0.1});
  ASSERT_TRUE(t.start(start).ok());
  EXPECT_NEAR(t.duration(), 2.0 * std::sqrt(0.1), 1e-12);
}

TEST(NAxesGeneratorPos, AxesAreSynchronizedAndRespectTheirLimits) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.1, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 6;
    std::vector<double> vmax(n), amax(n), goal(n), start(n);
    for (int i = 0; i < n; ++i) {
      vmax[i] = pos(rng);
      amax[i] = pos(rng);
      goal[i] = u(rng);
      start[i] = u(rng);
    }
    NAxesGeneratorPos g(vmax, amax, goal);
    ASSERT_TRUE(g.start(start).ok());
    const double dt = 1e-3;
    std::vector<double> prev_v(n, 0.0), prev_p(start);
    int steps = 0;
    while (!g.finished()) {
      ASSERT_TRUE(g.step(dt).ok());
      ++steps;
      ASSERT_LT(steps, 1'000'000);
      for (int i = 0; i < n; ++i) {
        const double v = g.velocity()[i];
        EXPECT_LE(std::abs(v), vmax[i] * (1 + 1e-9)) << "axis " << i;
        EXPECT_LE(std::abs(v - prev_v[i]) / dt, amax[i] * (1 + 1e-6) + 1e-9) << "axis " << i;
        // On the straight line from start to goal: the same fraction for every axis.
        const double s = (g.position()[i] - start[i]) / (goal[i] - start[i]);
        const double s0 = (g.position()[0] - start[0]) / (goal[0] - start[0]);
        EXPECT_NEAR(s, s0, 1e-9);
        prev_v[i] = v;
      }
    }
    // All arrive together at the goal, at rest, at the planned time.
    EXPECT_NEAR(steps * dt, g.duration(), dt);
    for (int i = 0; i < n; ++i) {
      EXPECT_DOUBLE_EQ(g.position()[i], goal[i]);
      EXPECT_EQ(g.velocity()[i], 0.0);
    }
  }
}

TEST(NAxesGeneratorPos, TheSlowestAxisSetsThePace) {
  // Axis 1 must travel 2 at 0.1 m/s: 20 s at least; axis 0 would need 1 s alone.
  NAxesGeneratorPos g({1.0, 0.1}, {100.0, 100.0}, {1.0, 2.0});
  const std::vector<double> start{0.0, 0.0};
  ASSERT_TRUE(g.start(start).ok());
  // s-velocity 0.1/2 = 0.05, s-acceleration 100/2 = 50: T = 1/0.05 + 0.05/50.
  EXPECT_NEAR(g.duration(), 20.0 + 0.05 / 50.0, 1e-9);
}

TEST(NAxesGeneratorPos, StopHoldsAndANewGoalReplansFromTheCurrentSetpoint) {
  NAxesGeneratorPos g({1.0, 1.0}, {1.0, 1.0}, {1.0, 1.0});
  const std::vector<double> start{0.0, 0.0};
  ASSERT_TRUE(g.start(start).ok());
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(g.step(1e-3).ok());
  const double held = g.position()[0];
  EXPECT_GT(held, 0.0);
  g.stop();
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(g.step(1e-3).ok());
  EXPECT_EQ(g.position()[0], held);
  EXPECT_EQ(g.velocity()[0], 0.0);
  EXPECT_FALSE(g.running());

  ASSERT_TRUE(g.start(g.position()).ok());
  const std::vector<double> back{-1.0, 0.5};
  ASSERT_TRUE(g.set_goal(back).ok());
  EXPECT_NEAR(g.position()[0], held, 1e-12);  // no jump
  while (!g.finished()) ASSERT_TRUE(g.step(1e-3).ok());
  EXPECT_DOUBLE_EQ(g.position()[0], -1.0);
  EXPECT_DOUBLE_EQ(g.position()[1], 0.5);

  const std::vector<double> wrong{1.0};
  EXPECT_EQ(g.set_goal(wrong).code, StatusCode::WrongSize);
}

TEST(NAxesGeneratorPos, RelativeGoalIsAnOffsetFromTheStart) {
  NAxesGeneratorPos g({1.0, 1.0}, {1.0, 1.0}, {-0.3, 0.0}, /*relative=*/true);
  const std::vector<double> start{0.5, 2.0};
  ASSERT_TRUE(g.start(start).ok());
  while (!g.finished()) ASSERT_TRUE(g.step(1e-3).ok());
  EXPECT_DOUBLE_EQ(g.position()[0], 0.2);
  EXPECT_DOUBLE_EQ(g.position()[1], 2.0);
}

TEST(NAxesGeneratorPos, StepAllocatesNothing) {
  NAxesGeneratorPos g({1, 1, 1, 1, 1, 1}, {1, 1, 1, 1, 1, 1}, {1, 2, 3, 4, 5, 6});
  const std::vector<double> start(6, 0.0);
  ASSERT_TRUE(g.start(start).ok());
  itasc::testing::AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) (void)g.step(1e-3);
  (void)g.set_goal(start);
  EXPECT_EQ(counter.count(), 0u);
}

TEST(ProportionalFeedForward, DesiredVelocityIsFeedForwardPlusGainTimesError) {
  ProportionalFeedForward cc({2.0, 3.0}, {1.0, 0.5});
  const std::vector<double> y{1.0, 1.0}, yd{1.5, 0.0}, ff{0.1, -0.2};
  std::vector<double> ydot(2), err(2), w(2);
  ASSERT_TRUE(cc.compute({y, yd, ff, {}}, {ydot, err, w}).ok());
  EXPECT_DOUBLE_EQ(ydot[0], 0.1 + 2.0 * 0.5);
  EXPECT_DOUBLE_EQ(ydot[1], -0.2 + 3.0 * -1.0);
  EXPECT_DOUBLE_EQ(err[1], -1.0);
  EXPECT_DOUBLE_EQ(w[1], 0.5);
  std::vector<double> short_y{1.0};
  EXPECT_EQ(cc.compute({short_y, yd, ff, {}}, {ydot, err, w}).code, StatusCode::WrongSize);
}

TEST(JointLimitAvoidance, InactiveInTheMiddlePushesBackNearALimit) {
  JointLimitAvoidance jla({-1.0, -1.0, -INFINITY}, {1.0, 1.0, INFINITY}, 0.2, 5.0);
  const std::vector<double> q{0.0, 0.95, 100.0}, none(3, 0.0);
  std::vector<double> ydot(3), err(3), w(3);
  ASSERT_TRUE(jla.compute({q, none, none, {}}, {ydot, err, w}).ok());
  EXPECT_EQ(w[0], 0.0);
  EXPECT_EQ(ydot[0], 0.0);
  EXPECT_NEAR(ydot[1], 5.0 * (0.8 - 0.95), 1e-12);  // back towards the band's edge
  EXPECT_NEAR(w[1], 0.75 * 0.75, 1e-12);
  EXPECT_EQ(w[2], 0.0);  // continuous joint: no limit to avoid
}

// A scene of one robot with two joints and one drawer, as the engine would describe it.
DriverContext two_joint_scene() {
  DriverContext c;
  c.name = "sim";
  c.path = "app.drivers[1]";
  c.period = 0.1;
  c.robot = 0;
  SceneEntity robot;
  robot.name = "arm";
  robot.joints = {{"j1", -1.0, 1.0, 0.5, 0.0, true, 0.0}, {"j2", -1.0, 1.0, 10.0, 0.0, true, 0.9}};
  c.entities.push_back(robot);
  c.joint_names = {"arm.j1", "arm.j2"};
  c.frames = {"arm.tool", "drawer.handle", "far.handle"};
  c.grasp_pairs = {{0, 1, 0}, {0, 2, 1}};
  return c;
}

Measured measured_for(const DriverContext& c) {
  Measured m;
  m.q.assign(c.joint_names.size(), 0.0);
  m.qdot.assign(c.joint_names.size(), 0.0);
  m.object_q.assign(2, 0.0);
  m.object_q_measured.assign(2, 1);
  m.grasped.assign(c.grasp_pairs.size(), 0);
  return m;
}

TEST(SimulationDriver, IntegratesAndCountsEveryClamp) {
  const DriverContext ctx = two_joint_scene();
  SimulationDriver sim(ctx, {});
  Measured m = measured_for(ctx);
  Diagnostics d;
  ASSERT_TRUE(sim.open(m, d));
  EXPECT_EQ(m.q, (std::vector<double>{0.0, 0.9}));  // the model's initial positions
  EXPECT_EQ(m.object_q_measured, (std::vector<std::uint8_t>{0, 0}));  // it measures no object
  Command cmd{{1.0, 5.0}};
  ASSERT_TRUE(sim.write(cmd, {}).ok());
  ASSERT_TRUE(sim.read(m).ok());
  EXPECT_DOUBLE_EQ(m.q[0], 0.05);  // velocity limit 0.5
  EXPECT_DOUBLE_EQ(m.q[1], 1.0);   // position limit
  EXPECT_NEAR(m.qdot[1], 1.0, 1e-12);
  EXPECT_EQ(sim.velocity_clamps(), 1u);
  EXPECT_EQ(sim.position_clamps(), 1u);
  EXPECT_EQ(sim.limit_clamps(), 2u);
  Command nan_cmd{{NAN, 0.0}};
  EXPECT_EQ(sim.write(nan_cmd, {}).code, StatusCode::NotFinite);
  ASSERT_TRUE(sim.read(m).ok());
  EXPECT_DOUBLE_EQ(m.q[0], 0.05);  // held
  Command short_cmd{{0.0}};
  EXPECT_EQ(sim.write(short_cmd, {}).code, StatusCode::WrongSize);
}

TEST(SimulationDriver, InitialPositionsByJointNameAreCheckedAgainstTheScene) {
  const DriverContext ctx = two_joint_scene();
  Config cfg;
  ConfigValue v;
  v.name = "initial_positions";
  v.type = ValueType::RealMap;
  v.given = true;
  v.texts = {"j2", "j3", "j1"};
  v.reals = {0.5, 0.0, 2.0};
  v.model_path = "app.drivers[1].file.initial_positions";
  cfg.values.push_back(v);
  Diagnostics d;
  SimulationDriver::check(cfg, ctx, d);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d.items()[0].message, "no moving joint 'j3' in arm");
  EXPECT_EQ(d.items()[0].help, "did you mean 'j1'?");
  EXPECT_EQ(d.items()[1].message,
            "initial position 2.000000 of joint 'j1' is outside its limits [-1.000000, 1.000000]");
  // The factory applies the valid ones.
  auto sim = SimulationDriver::make(cfg, ctx);
  Measured m = measured_for(ctx);
  ASSERT_TRUE(sim->open(m, d));
  EXPECT_EQ(m.q, (std::vector<double>{0.0, 0.5}));
}

TEST(SimulationDriver, GraspClosesOnTheNearestPairWithinReach) {
  const DriverContext ctx = two_joint_scene();
  SimulationDriver sim(ctx, {0.0, 0.01, {}});
  Measured m = measured_for(ctx);
  Diagnostics d;
  ASSERT_TRUE(sim.open(m, d));
  std::vector<Eigen::Isometry3d> frames(3, Eigen::Isometry3d::Identity());
  frames[1].translation() = Eigen::Vector3d(0.02, 0, 0);  // 2 cm: out of reach
  frames[2].translation() = Eigen::Vector3d(0, 0.03, 0);  // farther
  DriverView view;
  view.frames = frames;
  std::vector<std::string> raised;
  const EventSink sink = [&](std::string_view e) { raised.emplace_back(e); };
  sim.on_event("e_grasp", view, sink);
  EXPECT_EQ(raised, (std::vector<std::string>{"e_grasp_failed"}));
  EXPECT_EQ(sim.grasp_failure(),
            "e_grasp at t=0.000000 s: the nearest handle is 0.020000 m away, more than "
            "grasp_distance 0.010000 m");
  frames[2].translation() = Eigen::Vector3d(0, 0.005, 0);  // now the far pair is near
  sim.on_event("e_grasp", view, sink);
  EXPECT_EQ(raised.back(), "e_grasped");
  EXPECT_EQ(sim.held(), 1);
  ASSERT_TRUE(sim.read(m).ok());
  EXPECT_EQ(m.grasped, (std::vector<std::uint8_t>{0, 1}));
  sim.on_event("e_unrelated", view, sink);
  EXPECT_EQ(raised.size(), 2u);
  sim.on_event("e_release", view, sink);
  EXPECT_EQ(raised.back(), "e_released");
  ASSERT_TRUE(sim.read(m).ok());
  EXPECT_EQ(m.grasped, (std::vector<std::uint8_t>{0, 0}));
}

TEST(FollowGrasp, AHeldDrawerFollowsAlongItsAxisOnlyWithinItsLimits) {
  const Eigen::Vector3d axis(-1, 0, 0);
  const Eigen::Vector3d grip(0.76, 0.0, 0.75);
  EXPECT_NEAR(follow_grasp(0.0, axis, grip, grip + Eigen::Vector3d(-0.2, 0.05, 0.03), 0.0, 0.45),
              0.2, 1e-15);
  // Pushed shut: stops at its limit; pulled far: fully open.
  EXPECT_EQ(follow_grasp(0.0, axis, grip, grip + Eigen::Vector3d(0.1, 0, 0), 0.0, 0.45), 0.0);
  EXPECT_EQ(follow_grasp(0.0, axis, grip, grip + Eigen::Vector3d(-1.0, 0, 0), 0.0, 0.45), 0.45);
  // From where it was when grasped.
  EXPECT_NEAR(follow_grasp(0.1, axis, grip, grip + Eigen::Vector3d(-0.05, 0, 0), 0.0, 0.45), 0.15,
              1e-15);
}

TEST(FollowGrasp, AHeldDoorTurnsAboutItsHingeOnlyWithinItsLimits) {
  // A door hinged on a vertical axis (the cupboard's door, robots/cupboard.urdf: the handle
  // 0.5 m from the hinge), its handle moved by Eigen's rotation about the hinge: the joint turns
  // by that angle, whatever the gripper also does along the axis or towards it.
  const Eigen::Vector3d axis(0, 0, 1), pivot(0.8, -0.3, 0.05);
  const Eigen::Vector3d grip = pivot + Eigen::Vector3d(-0.04, 0.5, 0.45);
  const auto turned = [&](double angle,
                          const Eigen::Vector3d& along_and_radial) -> Eigen::Vector3d {
    return pivot + Eigen::AngleAxisd(angle, axis) * (grip - pivot) + along_and_radial;
  };
  for (const double angle : {0.3, 1.0, 1.5}) {
    EXPECT_NEAR(follow_grasp_revolute(0.0, axis, pivot, grip, turned(angle, {0, 0, 0}), 0.0, 1.75),
                angle, 1e-12);
  }
  // Lifted 5 cm and pulled 2 cm away from the hinge: the same angle.
  const Eigen::Vector3d radial = 0.02 * (turned(1.0, {0, 0, 0}) - pivot).normalized();
  EXPECT_NEAR(
      follow_grasp_revolute(0.0, axis, pivot, grip,
                            turned(1.0, Eigen::Vector3d(radial.x(), radial.y(), 0.05)), 0.0, 1.75),
      1.0, 1e-12);
  // Pushed shut: stops at its limit; swung past its stop: at the stop.
  EXPECT_EQ(follow_grasp_revolute(0.0, axis, pivot, grip, turned(-0.2, {0, 0, 0}), 0.0, 1.75), 0.0);
  EXPECT_EQ(follow_grasp_revolute(0.0, axis, pivot, grip, turned(2.0, {0, 0, 0}), 0.0, 1.75), 1.75);
  // From where it was when grasped; the opposite axis turns the other way.
  EXPECT_NEAR(follow_grasp_revolute(0.5, axis, pivot, grip, turned(0.25, {0, 0, 0}), 0.0, 1.75),
              0.75, 1e-12);
  EXPECT_NEAR(follow_grasp_revolute(1.0, -axis, pivot, grip, turned(0.25, {0, 0, 0}), 0.0, 1.75),
              0.75, 1e-12);
  // A grasp point on the hinge axis turns nothing (and is no NaN).
  EXPECT_EQ(
      follow_grasp_revolute(0.4, axis, pivot, pivot, pivot + Eigen::Vector3d(0, 0, 0.1), 0.0, 1.75),
      0.4);
}

}  // namespace
}  // namespace itasc::runtime
