#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "itasc/runtime/components.hpp"
#include "itasc/runtime/driver.hpp"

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
  EXPECT_EQ(g.set_goal(wrong).status, Status::WrongSize);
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
  EXPECT_EQ(cc.compute({short_y, yd, ff, {}}, {ydot, err, w}).status, Status::WrongSize);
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

TEST(SimulationDriver, IntegratesAndCountsEveryClamp) {
  SimulationDriver sim({0.0, 0.9}, {-1.0, -1.0}, {1.0, 1.0}, {0.5, 10.0});
  const std::vector<double> cmd{1.0, 5.0};
  ASSERT_TRUE(sim.write(cmd, 0.1).ok());
  std::vector<double> q(2), qd(2);
  ASSERT_TRUE(sim.read(q, qd).ok());
  EXPECT_DOUBLE_EQ(q[0], 0.05);  // velocity limit 0.5
  EXPECT_DOUBLE_EQ(q[1], 1.0);   // position limit
  EXPECT_NEAR(qd[1], 1.0, 1e-12);
  EXPECT_EQ(sim.velocity_clamps(), 1u);
  EXPECT_EQ(sim.position_clamps(), 1u);
  const std::vector<double> nan_cmd{NAN, 0.0};
  EXPECT_EQ(sim.write(nan_cmd, 0.1).status, Status::NotFinite);
  ASSERT_TRUE(sim.read(q, qd).ok());
  EXPECT_DOUBLE_EQ(q[0], 0.05);  // held
}

TEST(SimulationDriver, AGraspedDrawerFollowsAlongItsAxisOnly) {
  SimulationDriver sim({}, {}, {}, {});
  const int drawer = sim.add_object_joint(0.0, 0.0, 0.45);
  const Eigen::Vector3d axis(-1, 0, 0);
  const Eigen::Vector3d grip(0.76, 0.0, 0.75);
  sim.follow(grip + Eigen::Vector3d(-0.1, 0, 0));
  EXPECT_EQ(sim.object_positions()[drawer], 0.0);  // not grasped: does not move
  ASSERT_TRUE(sim.attach(drawer, axis, grip).ok());
  ASSERT_TRUE(sim.follow(grip + Eigen::Vector3d(-0.2, 0.05, 0.03)).ok());
  EXPECT_NEAR(sim.object_positions()[drawer], 0.2, 1e-15);
  ASSERT_TRUE(sim.follow(grip + Eigen::Vector3d(0.1, 0, 0)).ok());
  EXPECT_EQ(sim.object_positions()[drawer], 0.0);  // pushed shut: stops at its limit
  ASSERT_TRUE(sim.follow(grip + Eigen::Vector3d(-1.0, 0, 0)).ok());
  EXPECT_EQ(sim.object_positions()[drawer], 0.45);  // fully open
  sim.release();
  ASSERT_TRUE(sim.follow(grip).ok());
  EXPECT_EQ(sim.object_positions()[drawer], 0.45);
}

}  // namespace
}  // namespace itasc::runtime
