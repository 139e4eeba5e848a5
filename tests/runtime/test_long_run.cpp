// The cycle's memory over long runs and in the cycles that do extra work (issue 21): an hour of
// simulated time with an event every second allocates nothing and keeps its resident memory;
// the saturation's re-solves allocate nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "alloc_counter.hpp"
#include "itasc/model/catalog.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/driver.hpp"
#include "itasc/runtime/engine.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

std::optional<model::Model> load(const std::string& file, Diagnostics& d) {
  model::LoadOptions lo;
  static const model::Catalog catalog = runtime_catalog();
  lo.catalog = &catalog;
  return model::load_and_check(file, lo, d);
}

// The engine driven by the model's driver, as `itasc run` drives it: read -> update -> write.
struct Loop {
  explicit Loop(Engine& engine) : e(engine), m(engine.make_measured()), c(engine.make_command()) {
    Diagnostics d;
    driver = make_driver(e, d);
    EXPECT_TRUE(driver && driver->open(m, d)) << itasc::testing::rendered(d);
    e.connect(driver.get());
  }
  ~Loop() { e.connect(nullptr); }
  Status cycle() noexcept {
    Status s = driver->read(m);
    if (!s.ok()) return s;
    s = e.update(m, c);
    if (s.failed()) return s;
    const Status w = driver->write(c, e.driver_view());
    return w.ok() ? s : w;
  }
  Engine& e;
  std::unique_ptr<Driver> driver;
  Measured m;
  Command c;
};

// Resident memory of this process (kB), from /proc/self/status.
long resident_kb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  long value = -1;
  while (in >> key) {
    if (key == "VmRSS:") {
      in >> value;
      break;
    }
    in.ignore(1 << 12, '\n');
  }
  return value;
}

// tests/runtime/data/long_run: a Panda moved between two configurations by a statechart that
// e_tick switches every second (raised by this loop, as a host's events topic would), each
// switch calling itasc.start_generator / set_goal / set_weight. One hour of simulated time
// (360000 cycles of 10 ms, run as fast as the machine goes): no allocation in any cycle after
// start(), event cycles included, and the resident memory after the hour is what it was after
// the first minute.
TEST(LongRun, AnHourWithAnEventEverySecondAllocatesNothingAndKeepsItsMemory) {
  Diagnostics d;
  auto model = load(itasc::testing::source_path("tests/runtime/data/long_run/app.lua"), d);
  ASSERT_TRUE(model) << itasc::testing::rendered(d);
  auto e = Engine::deploy(*model, {}, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  Loop loop(*e);
  ASSERT_EQ(e->start(loop.m).code, StatusCode::Working);
  const long per_second = std::lround(1.0 / e->period());
  ASSERT_EQ(per_second, 100);
  std::size_t allocations = 0;
  long rss_minute = 0, rss_hour = 0;
  const std::size_t transitions_before = e->transitions().total();
  double moved = 0.0;  // largest joint speed seen: the robot does move
  for (int minute = 0; minute < 60; ++minute) {
    {
      itasc::testing::AllocationCounter counter;
      for (long k = 0; k < 60 * per_second; ++k) {
        if (k % per_second == 0) e->raise("e_tick");
        const Status r = loop.cycle();
        if (r.code != StatusCode::Working) {
          ADD_FAILURE() << "minute " << minute << ": " << r.reason;
          return;
        }
        moved = std::max(moved, std::abs(e->qdot()[0]));
      }
      allocations += counter.count();
    }
    if (minute == 0) rss_minute = resident_kb();
    if (minute == 59) rss_hour = resident_kb();
  }
  std::printf(
      "[ measured ] one simulated hour: %zu transitions, %zu allocations, resident "
      "memory %ld kB after the first minute, %ld kB after the hour\n",
      e->transitions().total() - transitions_before, allocations, rss_minute, rss_hour);
  EXPECT_NEAR(e->time(), 3600.0, 1e-6);
  EXPECT_EQ(e->transitions().total() - transitions_before, 3600u);  // one per e_tick
  EXPECT_GT(moved, 0.1);
  EXPECT_EQ(allocations, 0u);
  ASSERT_GT(rss_minute, 0);
  EXPECT_LE(rss_hour - rss_minute, 64) << "kB";  // flat, to a few pages
}

// The saturation test's model (test_motion.cpp): joint 4 asked for far beyond its limits, the
// others re-solved every cycle. Without statecharts, so that only the engine's cycle counts.
TEST(Saturation, CyclesThatSolveAgainAllocateNothing) {
  itasc::testing::ModelCopy copy(itasc::testing::source_path("tests/runtime/data/stall"),
                                 "saturation_alloc");
  ASSERT_EQ(
      copy.replace("app.lua", "config = {{Kp = 2.0}}", "config = {{Kp = {2, 2, 2, 1e6, 2, 2, 2}}}"),
      1);
  Diagnostics d;
  auto model = load(copy.path("app.lua"), d);
  ASSERT_TRUE(model) << itasc::testing::rendered(d);
  DeployOptions o;
  o.load_statecharts = false;
  auto e = Engine::deploy(*model, o, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  Loop loop(*e);
  ASSERT_TRUE(e->start(loop.m).ok());
  ASSERT_TRUE(e->start_generator("home").ok());
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(loop.cycle().ok());
  int saturated = 0;
  {
    itasc::testing::AllocationCounter counter;
    for (int i = 0; i < 300; ++i) {
      const Status r = loop.cycle();
      if (r.failed()) {
        ADD_FAILURE() << r.reason;
        break;
      }
      // Joint 4 held at its velocity or position limit while joint 1 still moves.
      const double v4 = std::abs(e->qdot()[3]), v1 = std::abs(e->qdot()[0]);
      if ((v4 > 2.17 || e->q()[3] >= e->upper_limits()[3] - 1e-12) && v1 > 1e-3) ++saturated;
    }
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_GT(saturated, 200);
}

}  // namespace
}  // namespace itasc::runtime
