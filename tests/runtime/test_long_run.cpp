// The cycle's memory over long runs and in the cycles that do extra work (issue 21): the
// saturation's re-solves allocate nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
