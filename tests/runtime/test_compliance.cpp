// The measured wrench input and the controllers that yield to it (issues 15 and 22): the
// impedance and admittance controllers on their own, the engine's mapping of a wrench on o2 onto
// the feature coordinates (checked by virtual work against the VKC's own forward kinematics),
// the simulation's scripted person, the checks of its properties, an allocation-free cycle with
// a push, and the drawer whose pull is swapped to the impedance controller, pushed and not.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "alloc_counter.hpp"
#include "itasc/core/source.hpp"
#include "itasc/kinematics/vkc.hpp"
#include "itasc/model/catalog.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/compliance.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/engine.hpp"
#include "run_log.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

using itasc::testing::ModelCopy;

std::optional<model::Model> load(const std::string& file, Diagnostics& d) {
  model::LoadAndCheckOptions lo;
  static const model::Catalog catalog = runtime_catalog();
  lo.catalog = &catalog;
  return model::load_and_check(file, lo, d);
}

// The drawer example with the pull's CC replaced by the impedance controller
// (tests/variants/impedance.txt), optionally with a scripted push in the driver file.
struct ImpedanceDrawer {
  explicit ImpedanceDrawer(const std::string& tag, const std::string& driver_lines = "")
      : copy("examples/02_open_drawer", tag) {
    const std::string recipe =
        read_file(itasc::testing::source_path("tests/variants/impedance.txt")).value_or("-");
    EXPECT_EQ(copy.apply(recipe), "");
    if (!driver_lines.empty()) {
      EXPECT_EQ(copy.replace("pr2driver.lua", "  grasp_distance = 0.005,",
                             "  grasp_distance = 0.005,\n" + driver_lines),
                1);
    }
  }
  ModelCopy copy;
};

// The push of the tests: 20 N into the cupboard (+x), against the pull, from 1.5 s to 3.5 s
// after the grasp.
const std::string kPush =
    "  wrench_frame = \"pr2.r_gripper_tool_frame\",\n"
    "  wrench_start_event = \"e_grasped\",\n"
    "  wrench_profile = {1.5, 3.5, 20, 0, 0, 0, 0, 0},";

// ---------------------------------------------------------------------------------------------
// The controllers.

TEST(ImpedanceController, AConstantPushMovesTheCoordinateByForceOverStiffness) {
  // Stiffness 1000 N/m, damping 200 N s/m: integrated as the solver would follow it, a 20 N push
  // settles 20 mm off the setpoint with the time constant D/K = 0.2 s, and the coordinate comes
  // back when the push ends.
  ImpedanceController cc({1000.0}, {200.0}, {1.0});
  std::vector<double> y{0.0}, y_d{0.0}, ff{0.0}, force{20.0}, ydot_d{0.0}, err{0.0}, w{0.0};
  const double dt = 0.001;
  for (int k = 0; k < 200; ++k) {  // one time constant
    ASSERT_TRUE(cc.compute({y, y_d, ff, {}, force}, {ydot_d, err, w}).ok());
    y[0] += ydot_d[0] * dt;
  }
  EXPECT_NEAR(y[0], 0.02 * (1.0 - std::exp(-1.0)), 2e-5);
  for (int k = 0; k < 2800; ++k) {
    ASSERT_TRUE(cc.compute({y, y_d, ff, {}, force}, {ydot_d, err, w}).ok());
    y[0] += ydot_d[0] * dt;
  }
  EXPECT_NEAR(y[0], 0.02, 1e-6);
  EXPECT_NEAR(err[0], -0.02, 1e-6);
  EXPECT_EQ(w[0], 1.0);
  force[0] = 0.0;
  for (int k = 0; k < 3000; ++k) {
    ASSERT_TRUE(cc.compute({y, y_d, ff, {}, force}, {ydot_d, err, w}).ok());
    y[0] += ydot_d[0] * dt;
  }
  EXPECT_NEAR(y[0], 0.0, 1e-6);
  // Without a force (an empty span) it is P + feed-forward with gain K/D.
  y[0] = 0.1;
  ff[0] = 0.3;
  ASSERT_TRUE(cc.compute({y, y_d, ff, {}, {}}, {ydot_d, err, w}).ok());
  EXPECT_DOUBLE_EQ(ydot_d[0], 0.3 + 5.0 * -0.1);
}

TEST(ImpedanceController, SizesAndNonFiniteResultsAreRefused) {
  ImpedanceController cc({1000.0, 1000.0}, {200.0, 200.0}, {1.0, 1.0});
  std::vector<double> two{0.0, 0.0}, one{0.0}, a{0.0, 0.0}, b{0.0, 0.0}, c{0.0, 0.0};
  Status s = cc.compute({two, two, two, {}, one}, {a, b, c});
  EXPECT_EQ(s.code, StatusCode::WrongSize);
  EXPECT_STREQ(s.reason, "constraint controller: outputs, setpoints and forces differ in size");
  std::vector<double> nan{0.0, NAN};
  s = cc.compute({two, two, two, {}, nan}, {a, b, c});
  EXPECT_EQ(s.code, StatusCode::NotFinite);
  EXPECT_EQ(s.index, 1);
}

TEST(AdmittanceController, VelocityFollowsThePushBeyondTheDeadBandWithinItsLimit) {
  // gain 0.01 (m/s)/N, dead band 3 N, at most 0.1 m/s; the second output does not yield.
  AdmittanceController cc({0.01, 0.0}, {3.0, 3.0}, {0.1, 0.1}, {0.0, 0.0}, {1.0, 2.0});
  std::vector<double> y{0.0, 0.0}, y_d{0.0, 0.0}, ff{0.0, 0.0};
  std::vector<double> v{0.0, 0.0}, e{0.0, 0.0}, w{0.0, 0.0};
  auto at = [&](double f0, double f1) {
    std::vector<double> force{f0, f1};
    EXPECT_TRUE(cc.compute({y, y_d, ff, {}, force}, {v, e, w}).ok());
    return v;
  };
  EXPECT_EQ(at(2.9, 50.0), (std::vector<double>{0.0, 0.0}));  // inside the band; gain 0
  EXPECT_NEAR(at(8.0, 0.0)[0], 0.05, 1e-15);                  // (8 - 3) * 0.01
  EXPECT_NEAR(at(-8.0, 0.0)[0], -0.05, 1e-15);                // in the push's direction
  EXPECT_DOUBLE_EQ(at(100.0, 0.0)[0], 0.1);                   // its velocity limit
  EXPECT_DOUBLE_EQ(at(-100.0, 0.0)[0], -0.1);
  EXPECT_EQ(w, (std::vector<double>{1.0, 2.0}));
  // Kp pulls towards the setpoint, within the same limit.
  AdmittanceController held({0.01}, {3.0}, {0.1}, {2.0}, {1.0});
  std::vector<double> y1{0.01}, yd1{0.0}, ff1{0.0}, f1{0.0}, v1{0.0}, e1{0.0}, w1{0.0};
  ASSERT_TRUE(held.compute({y1, yd1, ff1, {}, f1}, {v1, e1, w1}).ok());
  EXPECT_DOUBLE_EQ(v1[0], -0.02);
  EXPECT_DOUBLE_EQ(e1[0], -0.01);
}

// ---------------------------------------------------------------------------------------------
// The engine's wrench input.

TEST(WrenchInput, TheEngineAsksForTheWrenchOnO2OfTasksWhoseControllerTakesOne) {
  ImpedanceDrawer drawer("wrench_frames");
  Diagnostics d;
  auto m = load(drawer.copy.path("app.lua"), d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  auto e = Engine::deploy(*m, {}, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  // open_drawer's o2; pull_drawer_handle (P + feed-forward) takes none.
  EXPECT_EQ(e->driver_context().wrench_frames,
            (std::vector<std::string>{"pr2.r_gripper_tool_frame"}));
  const Measured me = e->make_measured();
  EXPECT_EQ(me.wrenches.size(), 1u);
  EXPECT_EQ(me.wrenches_valid, (std::vector<std::uint8_t>{0}));
  // The unchanged example takes no wrench: its measurement has none.
  Diagnostics d2;
  auto m2 = load("examples/02_open_drawer/app.lua", d2);
  ASSERT_TRUE(m2);
  auto e2 = Engine::deploy(*m2, {}, d2);
  ASSERT_TRUE(e2);
  EXPECT_TRUE(e2->driver_context().wrench_frames.empty());
  EXPECT_TRUE(e2->make_measured().wrenches.empty());
}

TEST(WrenchInput, TheWrenchEntersTheControllerAsTheVirtualWorkOnEachFeatureCoordinate) {
  // force_i = w . (the twist of o2 when chi_i moves at unit speed), the twist taken here by
  // central differences of the VKC's forward kinematics at the logged chi_f (o1, the cupboard,
  // is not rotated in the world, so o1 coordinates are world coordinates).
  ImpedanceDrawer drawer("virtual_work");
  Diagnostics d;
  auto m = load(drawer.copy.path("app.lua"), d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  DeployOptions o;
  o.load_statecharts = false;  // every task enabled, as its TaskSetting says
  auto e = Engine::deploy(*m, o, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  Measured me = e->make_measured();
  Command c = e->make_command();
  ASSERT_TRUE(e->start(me).ok());
  Wrench w;
  w << 12.0, -7.0, 3.0, 0.4, -1.1, 0.8;
  me.wrenches[0] = w;
  me.wrenches_valid[0] = 1;
  ASSERT_FALSE(e->update(me, c).failed());
  EXPECT_EQ(e->wrenches()[0], w);
  std::size_t ti = 0;
  while (ti < e->task_count() && e->task(ti).name != "open_drawer") ++ti;
  ASSERT_LT(ti, e->task_count());
  const TaskView t = e->task(ti);
  ASSERT_EQ(t.force.size(), 6u);
  const std::vector<kinematics::Primitive> chain{
      kinematics::Primitive::TransX, kinematics::Primitive::TransY, kinematics::Primitive::TransZ,
      kinematics::Primitive::RotX,   kinematics::Primitive::RotY,   kinematics::Primitive::RotZ};
  const auto vkc = kinematics::Vkc::create(chain);
  ASSERT_TRUE(vkc);
  const Eigen::VectorXd chi = Eigen::Map<const Eigen::VectorXd>(t.y.data(), 6);
  for (int i = 0; i < 6; ++i) {
    const double h = 1e-6;
    Eigen::VectorXd up = chi, down = chi;
    up[i] += h;
    down[i] -= h;
    Eigen::Isometry3d Tu, Td;
    ASSERT_EQ(vkc->forward(up, Tu), kinematics::VkcStatus::Ok);
    ASSERT_EQ(vkc->forward(down, Td), kinematics::VkcStatus::Ok);
    const Eigen::Vector3d v = (Tu.translation() - Td.translation()) / (2 * h);
    const Eigen::AngleAxisd dr(Tu.linear() * Td.linear().transpose());
    const Eigen::Vector3d omega = dr.axis() * dr.angle() / (2 * h);
    const double expected = w.head<3>().dot(v) + w.tail<3>().dot(omega);
    EXPECT_NEAR(t.force[static_cast<std::size_t>(i)], expected, 1e-6) << "coordinate " << i + 1;
  }
  // A wrench the driver does not flag is no wrench.
  me.wrenches_valid[0] = 0;
  ASSERT_FALSE(e->update(me, c).failed());
  for (double f : e->task(ti).force) EXPECT_EQ(f, 0.0);
}

TEST(WrenchInput, ANonFiniteOrMissizedWrenchIsTheDriversFault) {
  ImpedanceDrawer drawer("wrench_fault");
  Diagnostics d;
  auto m = load(drawer.copy.path("app.lua"), d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  DeployOptions o;
  o.load_statecharts = false;
  {
    auto e = Engine::deploy(*m, o, d);
    ASSERT_TRUE(e);
    Measured me = e->make_measured();
    Command c = e->make_command();
    ASSERT_TRUE(e->start(me).ok());
    me.wrenches[0][4] = NAN;  // not flagged: ignored
    ASSERT_FALSE(e->update(me, c).failed());
    me.wrenches_valid[0] = 1;
    const Status s = e->update(me, c);
    EXPECT_EQ(s.code, StatusCode::NotFinite);
    EXPECT_EQ(e->fault().source, FaultSource::Driver);
    EXPECT_STREQ(s.reason,
                 "driver 'pr2_driver': Measured: an external wrench (Measured::wrenches) is not "
                 "finite");
    for (double v : c.qdot) EXPECT_EQ(v, 0.0);
  }
  {
    auto e = Engine::deploy(*m, o, d);
    ASSERT_TRUE(e);
    Measured me = e->make_measured();
    me.wrenches_valid.clear();
    const Status s = e->start(me);
    EXPECT_EQ(s.code, StatusCode::WrongSize);
  }
}

// ---------------------------------------------------------------------------------------------
// The scripted person of itasc::SimulationDriver.

TEST(ScriptedPerson, PushesRiseAndFallSmoothlyAndAddUp) {
  DriverContext ctx;
  ctx.wrench_frames = {"pr2.r_gripper_tool_frame"};
  SimulationDriver::Options o;
  o.wrench_frame = 0;
  o.wrench_ramp = 0.2;
  // 10 N along x from 1 s to 3 s; 4 N m about z from 2.5 s to 4 s.
  o.wrench_profile = {1, 3, 10, 0, 0, 0, 0, 0, 2.5, 4, 0, 0, 0, 0, 0, 4};
  SimulationDriver sim(ctx, o);
  EXPECT_EQ(sim.scripted_wrench(0.5), Wrench::Zero());
  EXPECT_NEAR(sim.scripted_wrench(1.1)[0], 5.0, 1e-12);  // half-way up the ramp
  EXPECT_DOUBLE_EQ(sim.scripted_wrench(2.0)[0], 10.0);
  EXPECT_NEAR(sim.scripted_wrench(2.9)[0], 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(sim.scripted_wrench(2.75)[0], 10.0);
  EXPECT_NEAR(sim.scripted_wrench(2.6)[5], 2.0, 1e-12);  // the second push rising
  EXPECT_DOUBLE_EQ(sim.scripted_wrench(3.5)[5], 4.0);
  EXPECT_EQ(sim.scripted_wrench(3.0)[0], 0.0);
  EXPECT_EQ(sim.scripted_wrench(4.5), Wrench::Zero());
  // Every value between is continuous: no step larger than the ramp's steepest per ms.
  double worst = 0.0;
  for (double t = 0.0; t < 5.0; t += 0.001) {
    worst = std::max(worst, (sim.scripted_wrench(t + 0.001) - sim.scripted_wrench(t)).norm());
  }
  EXPECT_LT(worst, 10.0 * std::numbers::pi / 2 / 0.2 * 0.001 * 1.01);
}

TEST(ScriptedPerson, TheProfilesClockStartsWithItsEvent) {
  DriverContext ctx;
  ctx.period = 0.01;
  ctx.wrench_frames = {"a.f", "pr2.r_gripper_tool_frame"};
  SimulationDriver::Options o;
  o.wrench_frame = 1;
  o.wrench_ramp = 0.0;
  o.wrench_profile = {0.1, 1.0, 0, 5, 0, 0, 0, 0};
  o.wrench_start_event = "e_go";
  SimulationDriver sim(ctx, o);
  Measured m;
  m.wrenches.assign(2, Wrench::Constant(9.0));
  m.wrenches_valid.assign(2, 1);
  Diagnostics d;
  ASSERT_TRUE(sim.open(m, d));
  EXPECT_EQ(m.wrenches_valid, (std::vector<std::uint8_t>{0, 1}));  // only its own frame
  Command c;
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(sim.read(m).ok());
    EXPECT_EQ(m.wrenches[1], Wrench::Zero()) << "before e_go, step " << k;
    ASSERT_TRUE(sim.write(c, {}).ok());
  }
  EXPECT_LT(sim.profile_time(), 0.0);
  sim.on_event("e_go", {}, [](std::string_view) {});
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(sim.write(c, {}).ok());
  }
  ASSERT_TRUE(sim.read(m).ok());
  EXPECT_NEAR(sim.profile_time(), 0.2, 1e-9);
  EXPECT_DOUBLE_EQ(m.wrenches[1][1], 5.0);
}

TEST(ScriptedPerson, ItascCheckReportsAProfileThatCannotWork) {
  struct Case {
    std::string lines, message;
  };
  const std::vector<Case> cases{
      {"  wrench_frame = \"pr2.r_gripper_tool_fram\",",
       "no task takes a wrench on frame 'pr2.r_gripper_tool_fram'"},
      {"  wrench_profile = {0, 1, 5, 0, 0, 0, 0},",
       "wrench_profile holds 7 numbers, expected a multiple of 8 (start, end, fx, fy, fz, mx, my, "
       "mz per push)"},
      {"  wrench_frame = \"pr2.r_gripper_tool_frame\",\n  wrench_profile = {2, 1, 5, 0, 0, 0, 0, "
       "0},",
       "push 1 of wrench_profile ends (1.000000 s) before it starts (2.000000 s)"},
      {"  wrench_profile = {0, 1, 5, 0, 0, 0, 0, 0},",
       "wrench_profile is given without wrench_frame"},
  };
  int k = 0;
  for (const Case& c : cases) {
    ImpedanceDrawer drawer("check_" + std::to_string(++k), c.lines);
    Diagnostics d;
    model::LoadAndCheckOptions lo;
    static const model::Catalog catalog = runtime_catalog();
    lo.catalog = &catalog;
    lo.passes.push_back(deployment_pass());
    (void)model::load_and_check(drawer.copy.path("app.lua"), lo, d);
    const std::string text = itasc::testing::rendered(d);
    EXPECT_NE(text.find(c.message), std::string::npos) << text;
    EXPECT_NE(text.find("pr2driver.lua:"), std::string::npos) << text;
  }
}

// ---------------------------------------------------------------------------------------------
// Whole runs.

TEST(ImpedanceDrawer, NoCycleAllocatesWhileThePersonPushes) {
  ImpedanceDrawer drawer("alloc", kPush);
  Diagnostics d;
  auto m = load(drawer.copy.path("app.lua"), d);
  ASSERT_TRUE(m) << itasc::testing::rendered(d);
  auto e = Engine::deploy(*m, {}, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  Measured me = e->make_measured();
  Command c = e->make_command();
  auto driver = make_driver(*e, d);
  ASSERT_TRUE(driver && driver->open(me, d)) << itasc::testing::rendered(d);
  e->connect(driver.get());
  ASSERT_EQ(e->start(me).code, StatusCode::Working);
  std::size_t quiet_allocations = 0, pushed_cycles = 0;
  Status r;
  for (int k = 0; k < 30000; ++k) {
    const std::size_t events_before = e->events().total();
    std::size_t n = 0;
    {
      itasc::testing::AllocationCounter counter;
      r = driver->read(me);
      if (r.ok()) r = e->update(me, c);
      if (!r.failed())
        r = driver->write(c, e->driver_view()).ok() ? r : Status{StatusCode::DriverFailed};
      n = counter.count();
    }
    if (e->events().total() == events_before) quiet_allocations += n;
    if (me.wrenches[0].norm() > 1.0) ++pushed_cycles;
    if (r.code != StatusCode::Working) break;
  }
  e->connect(nullptr);
  EXPECT_EQ(r.code, StatusCode::Finished) << r.reason;
  EXPECT_GT(pushed_cycles, 1500u);
  EXPECT_EQ(quiet_allocations, 0u);
}

// The drawer's acceptance (examples/02_open_drawer) from a run's log; returns the grasp's row.
std::size_t expect_drawer_opened(const itasc::testing::RunResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto& log = r.log;
  if (log.rows.size() < 1000) {
    ADD_FAILURE() << r.output;
    return 0;
  }
  const std::size_t grasp = log.find_event("e_grasp");
  const std::size_t release = log.find_event("e_release", grasp);
  EXPECT_LT(release, log.rows.size()) << r.output;
  if (release >= log.rows.size()) return 0;
  EXPECT_LT(log.num(grasp, "pull_drawer_handle.distance"), 0.002);
  double worst = 0.0, opened = 0.0;
  for (std::size_t i = grasp; i < release; ++i) {
    worst = std::max(worst, log.num(i, "pull_drawer_handle.distance"));
  }
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    opened = std::max(opened, log.num(i, "object[upper_drawer.upper_drawer_joint]"));
  }
  EXPECT_LT(worst, 0.005);
  EXPECT_GE(opened, 0.30);
  EXPECT_EQ(log.num(log.rows.size() - 1, "clamps"), 0.0);
  EXPECT_EQ(log.text(log.rows.size() - 1, "state[application]"), "root.stopped");
  std::printf(
      "[ measured ] drawer opened %.4f m, gripper at most %.3f mm off the handle, "
      "root.stopped at t = %.3f s\n",
      opened, worst * 1e3, log.num(log.rows.size() - 1, "time"));
  return grasp;
}

TEST(ImpedanceDrawer, SwappingThePullsControllerChangesThreeLinesAndTheDrawerStillOpens) {
  ImpedanceDrawer drawer("impedance_run");
  // The change is the CC entity only: three lines of tasks.lua.
  std::istringstream a(read_file("examples/02_open_drawer/tasks.lua").value_or("")),
      b(read_file(drawer.copy.path("tasks.lua")).value_or(""));
  std::string la, lb;
  int changed = 0;
  while (std::getline(a, la)) {
    ASSERT_TRUE(std::getline(b, lb));
    changed += la != lb;
  }
  EXPECT_EQ(changed, 3);
  std::printf("[ measured ] impedance variant: %d lines changed (tasks.lua, the CC entity)\n",
              changed);
  const auto r = itasc::testing::itasc_run(drawer.copy.path("app.lua"), "impedance_run");
  expect_drawer_opened(r);
  EXPECT_FALSE(r.log.has("wrench[pr2.r_gripper_tool_frame].fx") &&
               r.log.num(r.log.rows.size() / 2, "wrench[pr2.r_gripper_tool_frame].fx") != 0.0);
}

TEST(ImpedanceDrawer, ThePullYieldsToAPushByForceOverStiffnessAndRecovers) {
  ImpedanceDrawer drawer("impedance_push", kPush);
  const auto r = itasc::testing::itasc_run(drawer.copy.path("app.lua"), "impedance_push");
  const std::size_t grasp = expect_drawer_opened(r);
  ASSERT_GT(grasp, 0u);
  const auto& log = r.log;
  // The push as the driver played it, and the lag of the pull behind its setpoint along the
  // drawer's axis (error = y_d - y: the gripper pushed back into the cupboard, +x).
  const std::string fx = "wrench[pr2.r_gripper_tool_frame].fx";
  std::size_t start = 0, end = 0;
  for (std::size_t i = grasp; i < log.rows.size(); ++i) {
    if (start == 0 && log.num(i, fx) > 0.0) start = i;
    if (start != 0 && log.num(i, fx) == 0.0) {
      end = i;
      break;
    }
  }
  ASSERT_GT(start, 0u);
  ASSERT_GT(end, start);
  EXPECT_NEAR(log.num(start, "time") - log.num(grasp, "time"), 1.5, 0.01);
  EXPECT_NEAR(log.num(end, "time") - log.num(start, "time"), 2.0, 0.01);
  // Steady: from 1 s into the push (the ramp 0.2 s, five time constants D/K) to its end.
  double lag_min = INFINITY, lag_max = -INFINITY;
  for (std::size_t i = start + 1000; i + 200 < end; ++i) {
    ASSERT_NEAR(log.num(i, fx), 20.0, 1e-9);
    const double lag = -log.num(i, "open_drawer.error[1]");
    lag_min = std::min(lag_min, lag);
    lag_max = std::max(lag_max, lag);
    // The force the controller saw on the drawer's axis is the push.
    EXPECT_NEAR(log.num(i, "open_drawer.force[1]"), 20.0, 1e-6);
  }
  const double predicted = 20.0 / 1000.0;  // F / K
  EXPECT_NEAR(lag_min, predicted, 0.1 * predicted);
  EXPECT_NEAR(lag_max, predicted, 0.1 * predicted);
  // And back on the setpoint within 1 s of the push's end (within 1 mm).
  std::size_t back = end;
  while (back < log.rows.size() && std::abs(log.num(back, "open_drawer.error[1]")) > 0.001) ++back;
  ASSERT_LT(back, log.rows.size());
  EXPECT_LT(log.num(back, "time") - log.num(end, "time"), 1.0);
  std::printf(
      "[ measured ] impedance pull pushed with 20 N: lag %.2f..%.2f mm (F/K = %.2f mm), "
      "back within 1 mm %.3f s after the push\n",
      lag_min * 1e3, lag_max * 1e3, predicted * 1e3, log.num(back, "time") - log.num(end, "time"));
}

}  // namespace
}  // namespace itasc::runtime
