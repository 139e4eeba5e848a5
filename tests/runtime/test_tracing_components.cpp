// The tracing application's component types (issue 14): the partial constraint controller, the
// Lissajous and Cartesian setpoint generators and model-defined frames, each against what a user
// relies on (the formula, the limits, the straight line and the slerp, the frame's pose and
// Jacobian), and allocation-free in the cycle.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "itasc/kinematics/model.hpp"
#include "itasc/kinematics/vkc.hpp"
#include "itasc/runtime/cartesian_generator.hpp"
#include "itasc/runtime/lissajous.hpp"
#include "itasc/runtime/partial_pff.hpp"
#include "itasc/runtime/registry.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

// ---------------------------------------------------------------------------------------------
// itasc::CC_partial_pff

TEST(PartialFeedForward, ConstrainedRowsFollowTheSetpointFreeRowsLeaveTheSolve) {
  PartialFeedForward cc({1, 0, 1}, {2.0, 5.0, 3.0}, {1.0, 1.0, 0.5}, {1.0, 1.0, 4.0});
  const std::vector<double> y{0.1, 0.2, 0.3}, y_d{0.5, -1.0, 0.1}, ff{0.2, 7.0, -0.4};
  std::vector<double> ydot(3), err(3), w(3);
  ASSERT_TRUE(cc.compute({y, y_d, ff, {}}, {ydot, err, w}).ok());
  // Row 1: 1.0 * 0.2 + 2 * 0.4; row 3: 0.5 * -0.4 + 3 * -0.2.
  EXPECT_DOUBLE_EQ(ydot[0], 0.2 + 2.0 * 0.4);
  EXPECT_DOUBLE_EQ(ydot[2], -0.2 - 0.6);
  EXPECT_DOUBLE_EQ(err[0], 0.4);
  EXPECT_DOUBLE_EQ(w[0], 1.0);
  EXPECT_DOUBLE_EQ(w[2], 4.0);
  // The free row: no weight (the engine drops it from the problem), nothing to converge on.
  EXPECT_EQ(w[1], 0.0);
  EXPECT_EQ(ydot[1], 0.0);
  EXPECT_EQ(err[1], 0.0);
}

TEST(PartialFeedForward, RefusesWrongSizesAndNonFiniteOutput) {
  PartialFeedForward cc({1, 1}, {1.0, 1.0}, {1.0, 1.0}, {1.0, 1.0});
  const std::vector<double> y{0.0, 0.0}, bad{0.0, NAN}, three{0, 0, 0};
  std::vector<double> ydot(2), err(2), w(2);
  EXPECT_EQ(cc.compute({y, bad, y, {}}, {ydot, err, w}).code, StatusCode::NotFinite);
  EXPECT_EQ(cc.compute({three, three, three, {}}, {ydot, err, w}).code, StatusCode::WrongSize);
}

// ---------------------------------------------------------------------------------------------
// trajectory_generators::Lissajous

TEST(Lissajous, PeriodIsWhereTheFigureCloses) {
  // 3:2 at 1.5 and 1 rad/s: x repeats every 2 pi / 1.5, y every 2 pi; both after 4 pi.
  EXPECT_NEAR(lissajous_period(1.5, 1.0), 4.0 * M_PI, 1e-12);
  EXPECT_NEAR(lissajous_period(1.0, 1.0), 2.0 * M_PI, 1e-12);
  EXPECT_NEAR(lissajous_period(0.6, 0.4), 2.0 * M_PI / 0.2, 1e-9);
  EXPECT_EQ(lissajous_period(1.0, std::sqrt(2.0)), 0.0);  // never closes
  LissajousFigure f;
  f.amplitude = {0.3, 0.2};
  f.frequency = {1.5, 1.0};
  f.phase = 0.7;
  LissajousGenerator g(2, f);
  for (double tau : {0.0, 0.3, 2.0, 7.1}) {
    const auto a = g.point(tau), b = g.point(tau + g.period());
    EXPECT_NEAR(a[0], b[0], 1e-12);
    EXPECT_NEAR(a[1], b[1], 1e-12);
  }
  // Not closed earlier: half the period is another point.
  const auto a = g.point(0.3), h = g.point(0.3 + g.period() / 2);
  EXPECT_GT(std::hypot(a[0] - h[0], a[1] - h[1]), 1e-3);
}

TEST(Lissajous, TracesTheFormulaBetweenASmoothStartAndStop) {
  LissajousFigure f;
  f.axes = {2, 0};  // x on output 3, y on output 1
  f.amplitude = {0.3, 0.2};
  f.frequency = {1.5, 1.0};
  f.phase = M_PI / 2;
  f.centre = {0.05, -0.1};
  f.periods = 2;
  f.ramp_time = 1.5;
  LissajousGenerator g(4, f);
  const std::vector<double> start{0.4, 9.0, -0.2, 3.0};  // off the figure's first point
  ASSERT_TRUE(g.start(start).ok());
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(g.position()[i], start[i], 1e-15);
  for (double v : g.velocity()) EXPECT_EQ(v, 0.0);
  const double dt = 1e-3;
  const double T = g.period();
  EXPECT_NEAR(g.duration(), 2 * T + 1.5, 1e-12);
  std::vector<double> prev_p = start, prev_v(4, 0.0);
  double worst_jerkless = 0.0;
  int steps = 0;
  itasc::testing::AllocationCounter counter;
  while (!g.finished()) {
    ASSERT_TRUE(g.step(dt).ok());
    ++steps;
    ASSERT_LT(steps, 100000);
    const double t = steps * dt;
    const auto p = g.position();
    const auto v = g.velocity();
    // The held outputs stay where the task was.
    EXPECT_EQ(p[1], 9.0);
    EXPECT_EQ(p[3], 3.0);
    // The velocity is the position's rate (central difference at the half step) and continuous.
    for (int i : {0, 2}) {
      const double fd = (p[i] - prev_p[i]) / dt;
      EXPECT_NEAR(fd, 0.5 * (v[i] + prev_v[i]), 2e-5) << "t=" << t;
      worst_jerkless = std::max(worst_jerkless, std::abs(v[i] - prev_v[i]) / dt);
      prev_p[i] = p[i];
      prev_v[i] = v[i];
    }
    // Between the ramps: the formula itself, its clock half a ramp behind real time.
    if (t > 1.5 + 1e-9 && t < 2 * T - 1e-9) {
      const double tau = t - 0.75;
      ASSERT_NEAR(p[2], 0.05 + 0.3 * std::sin(1.5 * tau + M_PI / 2), 1e-10) << t;
      ASSERT_NEAR(p[0], -0.1 + 0.2 * std::sin(1.0 * tau), 1e-10) << t;
    }
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_NEAR(steps * dt, 2 * T + 1.5, 1.5 * dt);
  // Bounded acceleration all along (no jump of the feed-forward at either end): the figure's
  // A a^2 = 0.68, the blend's 5.8 |offset| / ramp^2 = 1.5 (offset 0.6 m), and their cross terms.
  EXPECT_LT(worst_jerkless, 3.0);
  // At rest at the end, on the figure's point after exactly two periods (its first point).
  for (double v : g.velocity()) EXPECT_EQ(v, 0.0);
  EXPECT_NEAR(g.position()[2], 0.05 + 0.3, 1e-9);
  EXPECT_NEAR(g.position()[0], -0.1, 1e-9);
}

TEST(Lissajous, ClockRampsAreHalfSpeedOnAverage) {
  const double r = 2.0, total = 10.0;
  EXPECT_EQ(lissajous_clock(0.0, r, total).rate, 0.0);
  EXPECT_NEAR(lissajous_clock(r, r, total).tau, r / 2, 1e-12);
  EXPECT_NEAR(lissajous_clock(r, r, total).rate, 1.0, 1e-12);
  EXPECT_NEAR(lissajous_clock(total + r, r, total).tau, total, 1e-12);
  EXPECT_EQ(lissajous_clock(total + r, r, total).rate, 0.0);
  // Endless: full speed after the ramp for ever.
  EXPECT_NEAR(lissajous_clock(1000.0, r, 0.0).tau, 1000.0 - r / 2, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// trajectory_generators::CartesianGeneratorPos

kinematics::Vkc tracing_chain() {
  using P = kinematics::Primitive;
  const std::vector<P> c{P::TransX, P::TransY, P::RotZ, P::RotX, P::RotY, P::TransZ};
  return *kinematics::Vkc::create(c);
}

Eigen::Isometry3d pose_of(const kinematics::Vkc& vkc, std::span<const double> chi) {
  Eigen::Isometry3d T;
  const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(chi.data(), static_cast<Eigen::Index>(chi.size()));
  EXPECT_EQ(vkc.forward(v, T), kinematics::VkcStatus::Ok);
  return T;
}

TEST(CartesianGeneratorPos, StraightLineAndSlerpWithinTheLimits) {
  const kinematics::Vkc vkc = tracing_chain();
  CartesianLimits lim{0.2, 0.5, 0.6, 1.5};
  const std::vector<double> start{0.1, -0.2, 0.3, 0.4, -0.2, 0.5};
  const std::vector<double> goal{0.6, 0.1, -0.5, 0.1, 0.2, 0.35};
  CartesianGeneratorPos g(vkc, lim, goal);
  ASSERT_TRUE(g.start(start).ok());
  const Eigen::Isometry3d A = pose_of(vkc, start), B = pose_of(vkc, goal);
  const Eigen::AngleAxisd turn(A.linear().transpose() * B.linear());
  const Eigen::Vector3d line = B.translation() - A.translation();
  const double dt = 1e-3;
  Eigen::Vector3d prev_p = A.translation(), prev_v = Eigen::Vector3d::Zero();
  double prev_angle = 0.0, prev_w = 0.0;
  std::vector<double> prev_chi = start;
  int steps = 0;
  std::size_t allocations = 0;
  while (!g.finished()) {
    {
      itasc::testing::AllocationCounter counter;
      ASSERT_TRUE(g.step(dt).ok());
      allocations += counter.count();
    }
    ASSERT_LT(++steps, 100000);
    // The setpoint is the pose on the path (through the VKC), on the line and on the slerp.
    const Eigen::Isometry3d T = pose_of(vkc, g.position());
    ASSERT_TRUE(T.isApprox(g.pose(), 1e-9));
    const Eigen::Vector3d off = T.translation() - A.translation();
    const double s = off.dot(line) / line.squaredNorm();
    ASSERT_LT((off - s * line).norm(), 1e-9) << "off the straight line at step " << steps;
    const Eigen::AngleAxisd r(A.linear().transpose() * T.linear());
    const double angle = r.angle();
    ASSERT_NEAR(angle, s * turn.angle(), 1e-7) << "position and orientation out of step";
    if (angle > 1e-6) {
      ASSERT_LT((r.axis() - turn.axis()).norm(), 1e-6) << "axis not fixed";
    }
    // Limits: speed and acceleration of the origin, angular speed and acceleration.
    const Eigen::Vector3d v = (T.translation() - prev_p) / dt;
    const double w = (angle - prev_angle) / dt;
    EXPECT_LE(v.norm(), lim.velocity * (1 + 1e-6));
    EXPECT_LE(std::abs(w), lim.angular_velocity * (1 + 1e-6));
    if (steps > 1) {
      EXPECT_LE((v - prev_v).norm() / dt, lim.acceleration * (1 + 1e-3) + 1e-6);
      EXPECT_LE(std::abs(w - prev_w) / dt, lim.angular_acceleration * (1 + 1e-3) + 1e-6);
    }
    // The feature velocity (the feed-forward) is the coordinates' rate.
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_NEAR((g.position()[i] - prev_chi[i]) / dt, g.velocity()[i], 2e-3) << i;
      prev_chi[i] = g.position()[i];
    }
    prev_p = T.translation();
    prev_v = v;
    prev_angle = angle;
    prev_w = w;
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_NEAR(steps * dt, g.duration(), dt);
  EXPECT_TRUE(pose_of(vkc, g.position()).isApprox(B, 1e-9));
  for (double v : g.velocity()) EXPECT_EQ(v, 0.0);
}

TEST(CartesianGeneratorPos, ThereAlreadyIsFinishedAtOnce) {
  const kinematics::Vkc vkc = tracing_chain();
  const std::vector<double> here{0.1, 0.2, 0.0, 0.0, 0.0, 0.4};
  CartesianGeneratorPos g(vkc, {}, here);
  ASSERT_TRUE(g.start(here).ok());
  EXPECT_EQ(g.duration(), 0.0);
  ASSERT_TRUE(g.step(1e-3).ok());
  EXPECT_TRUE(g.finished());
}

// ---------------------------------------------------------------------------------------------
// Model-defined frames

TEST(ModelFrames, AFixedFrameMovesWithItsLinkAndHasItsJacobian) {
  Diagnostics d;
  const auto yb = kinematics::load_urdf_file(itasc::testing::source_path("robots/youbot.urdf"), d);
  ASSERT_TRUE(yb) << itasc::testing::rendered(d);
  const int link = *yb->frame_index("arm_link_5");
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() << 0.01, -0.02, 0.1;
  offset.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                    Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto with = kinematics::with_fixed_frame(*yb, "laser", link, offset);
  ASSERT_TRUE(with);
  const int laser = *with->frame_index("laser");
  EXPECT_EQ(laser, yb->num_frames());
  EXPECT_EQ(with->frame_motion(laser), yb->frame_motion(link));
  // Refused: a name taken, a parent out of range, an offset not finite.
  EXPECT_FALSE(kinematics::with_fixed_frame(*yb, "arm_link_3", link, offset));
  EXPECT_FALSE(kinematics::with_fixed_frame(*yb, "x", 99, offset));
  Eigen::Isometry3d bad = offset;
  bad.translation().x() = NAN;
  EXPECT_FALSE(kinematics::with_fixed_frame(*yb, "x", link, bad));

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.2, 2.5);
  kinematics::Data data(*with), ref(*yb);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, with->nq()), Jn(6, with->nq());
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(with->nq());
    for (int i = 0; i < q.size(); ++i) q[i] = u(rng) * (i == 5 ? -1.0 : 1.0);
    ASSERT_TRUE(kinematics::forward_kinematics(*with, data, q).ok());
    ASSERT_TRUE(kinematics::forward_kinematics(*yb, ref, q).ok());
    // Where the link is, times the offset; the URDF's own frames unchanged.
    EXPECT_TRUE(kinematics::frame_pose(data, laser).isApprox(kinematics::frame_pose(ref, link) * offset, 1e-12));
    for (int f = 0; f < yb->num_frames(); ++f) {
      EXPECT_TRUE(kinematics::frame_pose(data, f).isApprox(kinematics::frame_pose(ref, f), 1e-15));
    }
    // The Jacobian by finite differences of the pose.
    ASSERT_TRUE(kinematics::frame_jacobian(*with, data, laser, J).ok());
    const Eigen::Isometry3d T0 = kinematics::frame_pose(data, laser);
    const double h = 1e-7;
    for (int i = 0; i < q.size(); ++i) {
      Eigen::VectorXd qh = q;
      qh[i] += h;
      ASSERT_TRUE(kinematics::forward_kinematics(*with, data, qh).ok());
      const Eigen::Isometry3d T1 = kinematics::frame_pose(data, laser);
      Jn.col(i).head<3>() = (T1.translation() - T0.translation()) / h;
      const Eigen::AngleAxisd dr(T1.linear() * T0.linear().transpose());
      Jn.col(i).tail<3>() = dr.axis() * dr.angle() / h;
    }
    EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-5) << "trial " << trial;
    // And the fast path agrees.
    Eigen::Isometry3d Tp;
    Eigen::Matrix<double, 6, Eigen::Dynamic> Jp(6, with->nq());
    ASSERT_TRUE(kinematics::frame_pose_jacobian(*with, data, q, laser, Tp, Jp).ok());
    EXPECT_TRUE(Tp.isApprox(T0, 1e-12));
    EXPECT_LT((Jp - J).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Registry, TheTracingTypesAreRegisteredOnceEach) {
  const Registry& r = builtin_registry();
  for (const char* name : {"itasc::CC_partial_pff", "trajectory_generators::Lissajous",
                           "trajectory_generators::CartesianGeneratorPos"}) {
    int found = 0;
    for (const ComponentType& t : r.types()) found += t.name == name ? 1 : 0;
    EXPECT_EQ(found, 1) << name;
  }
  // Robots and objects take `frames`.
  for (const char* name : {"itasc::youBot", "iTaSC::FixedObject"}) {
    const ComponentType* t = r.find(name);
    ASSERT_NE(t, nullptr);
    bool frames = false;
    for (const PropertySpec& p : t->properties) frames = frames || p.name == "frames";
    EXPECT_TRUE(frames) << name;
  }
}

}  // namespace
}  // namespace itasc::runtime
