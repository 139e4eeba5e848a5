// The drawer application from load to its final state, as `itasc run` executes it: on MuJoCo
// (examples/02_open_drawer with its driver's type changed to itasc::MujocoDriver, "/itasc") and,
// in the same run, on the built-in kinematic simulation ("/baseline"). The counter
// realtime_factor is simulated seconds per wall second; the target is at least 20x real time on
// MuJoCo, i.e. the 12 s application in under 0.6 s.
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/engine.hpp"
#include "ratio.hpp"

namespace {

namespace rt = itasc::runtime;
namespace fs = std::filesystem;

ITASC_BENCH_TARGET("MujocoDrawer", 0.0, 600e6);

// A copy of the example with its driver type replaced (removed at exit).
struct AppCopy {
  fs::path dir;
  explicit AppCopy(const std::string& driver) {
    dir = fs::temp_directory_path() /
          ("itasc_bench_" + std::to_string(::getpid()) + "_" + driver.substr(driver.find(':') + 2));
    fs::remove_all(dir);
    // From the source tree: the build tree's data folder holds robots and statecharts only.
    std::error_code ec;
    fs::copy(std::string(ITASC_SOURCE_DIR) + "/examples/02_open_drawer", dir,
             fs::copy_options::recursive, ec);  // on failure the model does not load: skipped
    const fs::path file = dir / "pr2driver.lua";
    std::string text = itasc::read_file(file.string()).value_or("");
    const std::string from = "itasc::SimulationDriver";
    if (const auto at = text.find(from); at != std::string::npos)
      text.replace(at, from.size(), driver);
    std::ofstream(file) << text;
  }
  ~AppCopy() { fs::remove_all(dir); }
};

// Load, check, deploy, open the driver, run to the final state; the simulated time.
double run_app(const std::string& app, benchmark::State& state) {
  itasc::Diagnostics diags;
  itasc::model::LoadAndCheckOptions lo;
  static const itasc::model::Catalog catalog = rt::runtime_catalog();
  lo.catalog = &catalog;
  auto m = itasc::model::load_and_check(app, lo, diags);
  if (!m || diags.has_errors()) {
    state.SkipWithError("the model does not load");
    return 0.0;
  }
  auto engine = rt::Engine::deploy(*m, {}, diags);
  if (!engine) {
    state.SkipWithError("the model does not deploy");
    return 0.0;
  }
  auto driver = rt::make_driver(*engine, diags);
  rt::Measured measured = engine->make_measured();
  rt::Command command = engine->make_command();
  if (!driver || !driver->open(measured, diags)) {
    state.SkipWithError("the driver does not open");
    return 0.0;
  }
  engine->connect(driver.get());
  rt::Status s = engine->start(measured);
  while (s.code == rt::StatusCode::Working && engine->time() < 600.0) {
    if (!driver->read(measured).ok()) break;
    s = engine->update(measured, command);
    if (s.failed() || !driver->write(command, engine->driver_view()).ok()) break;
  }
  driver->close();
  if (!engine->completed()) state.SkipWithError("the application did not complete");
  return engine->time();
}

void drawer(benchmark::State& state, const std::string& driver) {
  const AppCopy copy(driver);
  const std::string app = (copy.dir / "app.lua").string();
  double simulated = 0.0, wall = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    simulated += run_app(app, state);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters["realtime_factor"] = wall > 0.0 ? simulated / wall : 0.0;
}

void MujocoDrawer(benchmark::State& state) { drawer(state, "itasc::MujocoDriver"); }
void SimulationDrawer(benchmark::State& state) { drawer(state, "itasc::SimulationDriver"); }

BENCHMARK(MujocoDrawer)->Name("MujocoDrawer/itasc")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(SimulationDrawer)
    ->Name("MujocoDrawer/baseline")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace
