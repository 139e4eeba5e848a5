// --target cpp, as a user gets it: generate the program, build it against the package installed
// in a temporary prefix (find_package(itasc), nothing of the source tree), delete the model it
// came from, run it, and compare its joint trajectory with `itasc run`'s on the same model: equal
// to 1e-12 at every cycle. Needs the install fixture of tests/package (ITASC_TEST_PREFIX).
#include <cmath>

#include "fixture.hpp"
#include "support.hpp"

namespace itasc::codegen::testing {
namespace {

// Generates `app` (in a copy the test deletes before the run), builds, runs with --log; returns
// the program's log.
Csv build_and_run(itasc::testing::ModelCopy& copy, const TempDir& tmp, std::string& output) {
  const fs::path out = tmp.path() / "app";
  CmdRun r = itasc("generate " + copy.path("app.lua") + " --target cpp -o " + out.string());
  EXPECT_EQ(r.status, 0) << r.out;
  const std::string launcher =
      shell("command -v ccache").status == 0 ? " -DCMAKE_CXX_COMPILER_LAUNCHER=ccache" : "";
  r = shell("cmake -S " + out.string() + " -B " + (out / "build").string() +
            " -G Ninja -DCMAKE_PREFIX_PATH=" + prefix() + launcher +
            " > /dev/null && cmake --build " + (out / "build").string());
  EXPECT_EQ(r.status, 0) << r.out;
  // The program reads nothing of the model: its files are gone.
  fs::remove_all(copy.root());
  const fs::path log = tmp.path() / "generated.csv";
  r = shell("cd / && env -u ITASC_DATA_DIR " + (out / "build" / "app").string() + " --log " +
            log.string());
  EXPECT_EQ(r.status, 0) << r.out;
  output = r.out;
  return read_csv(log);
}

void expect_same_trajectory(const Csv& run, const Csv& gen) {
  ASSERT_FALSE(run.rows.empty());
  ASSERT_EQ(run.rows.size(), gen.rows.size()) << "cycles";
  int joints = 0;
  for (std::size_t c = 0; c < run.header.size(); ++c) {
    const std::string& name = run.header[c];
    if (!(name.starts_with("q[") || name.starts_with("qdot[") || name.starts_with("object[") ||
          name == "time")) {
      continue;
    }
    const int g = gen.column(name);
    ASSERT_GE(g, 0) << name << " missing in the generated program's log";
    joints += name.starts_with("q[");
    double worst = 0.0;
    std::size_t at = 0;
    for (std::size_t i = 0; i < run.rows.size(); ++i) {
      const double a = std::stod(run.rows[i][c]),
                   b = std::stod(gen.rows[i][static_cast<std::size_t>(g)]);
      if (std::abs(a - b) > worst) {
        worst = std::abs(a - b);
        at = i;
      }
    }
    EXPECT_LE(worst, 1e-12) << name << " differs by " << worst << " at row " << at;
  }
  EXPECT_EQ(joints, 17);
}

void compare_with_itasc_run(itasc::testing::ModelCopy& copy) {
  TempDir tmp;
  const fs::path run_log = tmp.path() / "run.csv";
  const CmdRun run = itasc("run " + copy.path("app.lua") + " --quiet --log " + run_log.string());
  ASSERT_EQ(run.status, 0) << run.out;
  std::string output;
  const Csv gen = build_and_run(copy, tmp, output);
  EXPECT_NE(output.find("completed: drawer_opening reached its final state root.stopped"),
            std::string::npos)
      << output;
  expect_same_trajectory(read_csv(run_log), gen);
}

TEST(CppTarget, DrawerProgramRunsAsItascRunToTheLastCycle) {
  itasc::testing::ModelCopy copy("examples/02_open_drawer", "codegen_cpp");
  compare_with_itasc_run(copy);
}

TEST(CppTarget, HqpDrawerProgramRunsAsItascRunToTheLastCycle) {
  itasc::testing::ModelCopy copy("examples/02_open_drawer", "codegen_cpp_hqp");
  ASSERT_EQ(copy.replace("itasc.lua", "iTaSC::WDLSPriorVelSolver", "itasc::HQPVelSolver"), 1);
  compare_with_itasc_run(copy);
}

// A driver from its own library of the package (itasc::mujoco): the program links it and runs
// the same physics as `itasc run`.
TEST(CppTarget, MujocoDrawerProgramRunsAsItascRunToTheLastCycle) {
  itasc::testing::ModelCopy copy("examples/02_open_drawer", "codegen_cpp_mujoco");
  ASSERT_EQ(copy.replace("pr2driver.lua", "\"itasc::SimulationDriver\"", "\"itasc::MujocoDriver\""),
            1);
  compare_with_itasc_run(copy);
}

}  // namespace
}  // namespace itasc::codegen::testing
