// Faults at run time (issue 21), judged as a user judges a run: from `itasc run`'s exit status,
// its last line and its log, and from what the robot was sent. One source per test: NaN or inf
// measured by the driver, from a setpoint generator, from a constraint controller; a solver
// failing at a level; a statechart action that errors or loops; a driver that stops answering.
// Each ends in the one safe state: the zero command from the fault's cycle on, sent to the
// robot and logged, e_emergency raised (the lifecycle's emergency state), a message naming the
// source and the time, the log kept up to the fault, exit status 3.
//
// The runs are of tests/runtime/data/faults (a Panda homing) with components that go wrong on
// purpose (fault_types.cpp), run by itasc_faulty: the command line built with those types.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "alloc_counter.hpp"
#include "fault_types.hpp"
#include "itasc/core/source.hpp"
#include "itasc/load.hpp"
#include "itasc/runtime/engine.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

namespace fs = std::filesystem;
using itasc::testing::ModelCopy;

constexpr const char* kBase = "tests/runtime/data/faults";
constexpr int kJoints = 7;

// A CSV file read back: the header's columns by name, then text cells.
struct Csv {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<std::string>> rows;
  const std::string& at(std::size_t row, const std::string& name) const {
    static const std::string none = "(no such column)";
    const auto it = column.find(name);
    if (it == column.end() || it->second >= rows[row].size()) return none;
    return rows[row][it->second];
  }
  double num(std::size_t row, const std::string& name) const {
    return std::strtod(at(row, name).c_str(), nullptr);
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

Csv read_csv(const std::string& path, bool header) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  if (header && std::getline(in, line)) {
    const std::vector<std::string> names = split(line);
    for (std::size_t i = 0; i < names.size(); ++i) csv.column[names[i]] = i;
  }
  while (std::getline(in, line)) csv.rows.push_back(split(line));
  return csv;
}

// One `itasc_faulty run` of an edited copy of the base model.
struct RunResult {
  int status = -1;
  std::string output;  // stdout and stderr
  Csv log;             // --log, CSV
  Csv commands;        // every command the driver was sent: time, then qdot per joint
  std::string last_line() const {
    const std::size_t end = output.find_last_not_of('\n');
    const std::size_t start = output.rfind('\n', end);
    return output.substr(start == std::string::npos ? 0 : start + 1, end - start);
  }
};

class RunFaults : public ::testing::Test {
 protected:
  RunFaults() : model_(kBase, ::testing::UnitTest::GetInstance()->current_test_info()->name()) {
    EXPECT_EQ(model_.replace("panda_driver.lua", "record = \"commands.csv\"",
                             "record = \"" + model_.path("commands.csv") + "\""),
              1);
  }
  void edit(const std::string& file, const std::string& from, const std::string& to) {
    ASSERT_EQ(model_.replace(file, from, to), 1) << file << ": " << from;
  }
  RunResult run(const std::string& options = "--quiet") {
    RunResult r;
    const std::string log = model_.path("run.csv"), out = model_.path("run.out");
    const std::string cmd = std::string(ITASC_FAULTY) + " run " + model_.path("app.lua") + " " +
                            options + " --log " + log + " > " + out + " 2>&1";
    const int s = std::system(cmd.c_str());
    r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
    r.output = read_file(out).value_or("");
    r.log = read_csv(log, true);
    r.commands = read_csv(model_.path("commands.csv"), false);
    return r;
  }

  // What every fault ends in: the run's last line names `message` at `t`, the log ends with the
  // fault's cycle (zero command, the application in emergency, e_emergency among its events)
  // after rows that moved the robot, and the robot's last command was that zero command.
  void expect_safe_stop(const RunResult& r, double t, const std::string& message) {
    EXPECT_EQ(r.status, 3) << r.output;
    char at[32];
    std::snprintf(at, sizeof at, "%.3f", t);
    EXPECT_EQ(r.last_line().substr(0, r.last_line().find(" (application in")),
              "fault at t = " + std::string(at) + " s: " + message +
                  "; zero joint velocities sent, e_emergency raised")
        << r.output;
    EXPECT_NE(r.last_line().find("(application in root.emergency)"), std::string::npos)
        << r.last_line();
    ASSERT_GE(r.log.rows.size(), 3u) << r.output;
    const std::size_t last = r.log.rows.size() - 1;
    // The log holds one row per cycle up to the fault's, none after: the start, then cycles.
    EXPECT_NEAR(r.log.num(last, "time"), t, 1e-9);
    EXPECT_EQ(static_cast<double>(last), std::round(t / 0.01));
    std::vector<std::string> joints;
    for (int j = 1; j <= kJoints; ++j) joints.push_back("panda.panda_joint" + std::to_string(j));
    double moving = 0.0;
    for (const std::string& j : joints) {
      EXPECT_EQ(r.log.num(last, "qdot[" + j + "]"), 0.0) << j;
      moving = std::max(moving, std::abs(r.log.num(last - 1, "qdot[" + j + "]")));
    }
    EXPECT_GT(moving, 1e-3) << "the robot was moving before the fault";
    EXPECT_EQ(r.log.at(last, "state[application]"), "root.emergency");
    EXPECT_NE(r.log.at(last, "events").find("e_emergency"), std::string::npos)
        << r.log.at(last, "events");
    EXPECT_EQ(r.log.at(last - 1, "state[application]"), "root.running");
    // The robot: one command per cycle, the last the zero command, sent at the fault's time.
    ASSERT_EQ(r.commands.rows.size(), last) << "commands sent";
    const std::vector<std::string>& sent = r.commands.rows.back();
    ASSERT_EQ(sent.size(), 1u + kJoints);
    EXPECT_NEAR(std::strtod(sent[0].c_str(), nullptr), t, 1e-9);
    for (int j = 1; j <= kJoints; ++j) EXPECT_EQ(std::strtod(sent[j].c_str(), nullptr), 0.0) << j;
  }

  ModelCopy model_;
};

TEST_F(RunFaults, TheBaseModelRunsToItsConvergenceWithoutAFault) {
  // Guard of the tests below: nothing goes wrong until a test makes it.
  const RunResult r = run("--quiet --duration 1");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.last_line().rfind("stopped after --duration 1.000 s", 0), 0u) << r.output;
  EXPECT_EQ(r.log.rows.size(), 101u);
}

TEST_F(RunFaults, NaNMeasuredByTheDriverNamesTheJoint) {
  edit("panda_driver.lua", "fault_cycle = 0", "fault_cycle = 50");
  expect_safe_stop(run(), 0.5,
                   "driver 'panda_driver': measured position of joint 'panda.panda_joint4' is NaN");
}

TEST_F(RunFaults, InfiniteVelocityMeasuredByTheDriver) {
  edit("panda_driver.lua", "fault_cycle = 0", "fault_cycle = 20");
  edit("panda_driver.lua", "fault_in = \"q\"", "fault_in = \"qdot\"");
  edit("panda_driver.lua", "fault_value = \"nan\"", "fault_value = \"-inf\"");
  expect_safe_stop(run(), 0.2,
                   "driver 'panda_driver': measured velocity of joint 'panda.panda_joint4' is -inf");
}

TEST_F(RunFaults, ADriverThatStopsAnsweringStopsTheRobot) {
  edit("panda_driver.lua", "fault_cycle = 0", "fault_cycle = 30, fail_read = true");
  // The read of cycle 30 fails: that cycle's command is the zero command.
  expect_safe_stop(run(), 0.3,
                   "driver 'panda_driver' could not read the robot: the robot stopped answering");
}

TEST_F(RunFaults, NaNFromASetpointGeneratorNamesItAndItsTask) {
  edit("app.lua", "fault_after = 1000.0", "fault_after = 0.3");
  expect_safe_stop(run(), 0.3,
                   "setpoint generator 'home' of task 'go_home': position[3] is NaN");
}

TEST_F(RunFaults, InfFromAConstraintControllerNamesTheTaskAndTheOutput) {
  // Compute 1 is at start(), compute k + 1 in cycle k.
  edit("app.lua", "fault_after = 0, fault_index = 2", "fault_after = 41, fault_index = 2");
  expect_safe_stop(run(), 0.4,
                   "constraint controller of task 'go_home' (test::FaultyController): "
                   "ydot_d[2] is inf");
}

TEST_F(RunFaults, ASolverFailingAtALevelNamesTheLevel) {
  edit("app.lua", "fail_after = 0", "fail_after = 25");
  expect_safe_stop(run(), 0.25,
                   "solver test::FailingSolver failed at priority level 1 (priority 1): "
                   "invalid input: a level's rows could not be factorised");
}

TEST_F(RunFaults, AStatechartActionThatErrorsNamesTheChartAndTheLine) {
  edit("itasc_fsm.lua", "entry = function() local check = 0 end",
       "entry = function() itasc.enable_task(\"go_hom\") end");
  const RunResult r = run();
  const std::size_t at = r.last_line().find("fault at t = ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const double t = std::strtod(r.last_line().c_str() + at + 13, nullptr);
  EXPECT_GT(t, 0.5);  // when the task converged
  expect_safe_stop(r, t,
                   "statechart 'itasc': root.running.checking.entry: itasc.enable_task: unknown "
                   "task 'go_hom'; did you mean 'go_home'? (" +
                       model_.path("itasc_fsm.lua") + ":6)");
}

TEST_F(RunFaults, AStatechartActionThatLoopsIsEndedByTheSandboxAndFaults) {
  edit("itasc_fsm.lua", "entry = function() local check = 0 end",
       "entry = function() while true do end end");
  const RunResult r = run();
  const std::size_t at = r.last_line().find("fault at t = ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const double t = std::strtod(r.last_line().c_str() + at + 13, nullptr);
  EXPECT_GT(t, 0.5);
  expect_safe_stop(r, t,
                   "statechart 'itasc': root.running.checking.entry: instruction limit of "
                   "10000000 exceeded (an endless loop?) (" +
                       model_.path("itasc_fsm.lua") + ":6)");
}

}  // namespace
}  // namespace itasc::runtime
