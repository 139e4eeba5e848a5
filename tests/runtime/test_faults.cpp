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
  expect_safe_stop(
      run(), 0.2, "driver 'panda_driver': measured velocity of joint 'panda.panda_joint4' is -inf");
}

TEST_F(RunFaults, ADriverThatStopsAnsweringStopsTheRobot) {
  edit("panda_driver.lua", "fault_cycle = 0", "fault_cycle = 30, fail_read = true");
  // The read of cycle 30 fails: that cycle's command is the zero command.
  expect_safe_stop(run(), 0.3,
                   "driver 'panda_driver' could not read the robot: the robot stopped answering");
}

TEST_F(RunFaults, NaNFromASetpointGeneratorNamesItAndItsTask) {
  edit("app.lua", "fault_after = 1000.0", "fault_after = 0.3");
  expect_safe_stop(run(), 0.3, "setpoint generator 'home' of task 'go_home': position[3] is NaN");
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
  // A name computed at run time (a literal one `itasc check` refuses before the run).
  edit("itasc_fsm.lua", "entry = function() local check = 0 end",
       "entry = function() local task = \"go_\" .. \"hom\"; itasc.enable_task(task) end");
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

// The engine alone, as a program embedding it sees a fault: latched from its cycle on (the fault
// and a zero command from every later update(), whatever is measured), the application in its
// emergency state, and the fault's cycle, like every other, allocates nothing.
TEST(EngineFault, LatchesFromItsCycleOnWithAZeroCommandAndNoAllocation) {
  ModelCopy m(kBase, "engine_latch");
  ASSERT_EQ(m.replace("app.lua", "fault_after = 1000.0", "fault_after = 0.3"), 1);
  ASSERT_EQ(m.replace("panda_driver.lua", "record = \"commands.csv\"", "record = \"\""), 1);
  const Registry registry = itasc::testing::fault_registry();
  CheckOptions check;
  check.registry = &registry;
  DeployOptions deploy;
  deploy.registry = &registry;
  Diagnostics d;
  const std::optional<model::Model> app = load(m.path("app.lua"), check, d);
  ASSERT_TRUE(app) << itasc::testing::rendered(d);
  std::unique_ptr<Engine> e = Engine::deploy(*app, deploy, d);
  ASSERT_TRUE(e) << itasc::testing::rendered(d);
  std::unique_ptr<Driver> robot = make_driver(*e, d);
  Measured measured = e->make_measured();
  Command command = e->make_command();
  ASSERT_TRUE(robot && robot->open(measured, d)) << itasc::testing::rendered(d);
  e->connect(robot.get());
  ASSERT_EQ(e->start(measured).code, StatusCode::Working);
  Status s;
  int cycles = 0;
  std::size_t allocations = 0;
  do {
    ASSERT_TRUE(robot->read(measured).ok());
    {
      itasc::testing::AllocationCounter counter;
      s = e->update(measured, command);
      allocations += counter.count();
    }
    ++cycles;
    if (s.ok()) {
      ASSERT_TRUE(robot->write(command, e->driver_view()).ok());
    }
  } while (s.ok() && cycles < 1000);
  EXPECT_EQ(cycles, 30);
  EXPECT_EQ(allocations, 0u) << "over " << cycles << " cycles, the fault's among them";
  EXPECT_EQ(s.code, StatusCode::NotFinite);
  EXPECT_STREQ(s.reason, "setpoint generator 'home' of task 'go_home': position[3] is NaN");
  const Fault& f = e->fault();
  EXPECT_EQ(f.source, FaultSource::Generator);
  EXPECT_EQ(f.name, "home");
  EXPECT_EQ(f.index, 2);
  EXPECT_NEAR(f.time, 0.3, 1e-12);
  EXPECT_EQ(f.message, s.reason);
  EXPECT_EQ(e->final_state(), "root.emergency");
  for (double v : command.qdot) EXPECT_EQ(v, 0.0);
  // Latched: later periods, however sane their measurement, get the fault and zero velocity.
  for (int k = 0; k < 5; ++k) {
    std::fill(command.qdot.begin(), command.qdot.end(), 1.0);
    const Status later = e->update(measured, command);
    EXPECT_EQ(later.code, StatusCode::NotFinite);
    EXPECT_STREQ(later.reason, s.reason);
    for (double v : command.qdot) EXPECT_EQ(v, 0.0);
  }
  for (double v : e->qdot()) EXPECT_EQ(v, 0.0);
  EXPECT_NEAR(e->fault().time, 0.3, 1e-12);  // the first fault stays the one reported
  robot->close();
}

// Stall detection: one joint at its limit blocks a task (tests/runtime/data/stall: panda_joint4
// asked for beyond its upper limit). The run's summary names the task and the joint, the
// statechart handles e_stalled (it stops the application), and the times follow from the log:
// the error stopped decreasing when the joint reached its limit, the stall is raised the stall
// time later.
struct StallRun {
  int status = -1;
  std::string output;
  Csv log;
};

StallRun run_stall(const std::string& options) {
  ModelCopy m("tests/runtime/data/stall", "stall");
  StallRun r;
  const std::string log = m.path("run.csv"), out = m.path("run.out");
  const int s = std::system((itasc::testing::itasc_binary() + " run " + m.path("app.lua") +
                             " --quiet " + options + " --log " + log + " > " + out + " 2>&1")
                                .c_str());
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  r.output = read_file(out).value_or("");
  r.log = read_csv(log, true);
  return r;
}

constexpr double kJoint4Upper = -0.0698;  // robots/panda.urdf, panda_joint4's upper limit

// The first row at which panda_joint4 is at its upper limit.
std::size_t reached_limit(const Csv& log) {
  for (std::size_t k = 0; k < log.rows.size(); ++k) {
    if (log.num(k, "q[panda.panda_joint4]") >= kJoint4Upper - 1e-12) return k;
  }
  return log.rows.size();
}

void expect_stall(const StallRun& r, double stall_time) {
  EXPECT_EQ(r.status, 0) << r.output;
  const std::size_t limit = reached_limit(r.log);
  ASSERT_LT(limit, r.log.rows.size()) << "panda_joint4 never reached its limit";
  // The row in which e_stalled was raised.
  std::size_t raised = r.log.rows.size();
  for (std::size_t k = 0; k < r.log.rows.size(); ++k) {
    if (r.log.at(k, "events").find("e_stalled") != std::string::npos) {
      raised = k;
      break;
    }
  }
  ASSERT_LT(raised, r.log.rows.size()) << "e_stalled never raised";
  EXPECT_NE(r.log.at(raised, "events").find("e_go_home_stalled"), std::string::npos);
  // Raised the stall time after the joint reached its limit (within a few cycles of settling),
  // the joint held there meanwhile, the other joints arrived: nothing else was left to do.
  const double t_limit = r.log.num(limit, "time"), t_raised = r.log.num(raised, "time");
  EXPECT_NEAR(t_raised - t_limit, stall_time, 0.05);
  for (std::size_t k = limit; k <= raised; ++k) {
    EXPECT_NEAR(r.log.num(k, "q[panda.panda_joint4]"), kJoint4Upper, 1e-12) << "row " << k;
  }
  if (stall_time >= kDefaultStallTime) {
    for (int j = 1; j <= kJoints; ++j) {
      if (j == 4) continue;
      EXPECT_LT(std::abs(r.log.num(raised, "go_home.error[" + std::to_string(j) + "]")), 0.01) << j;
    }
  }
  EXPECT_NEAR(r.log.num(raised, "go_home.error[4]"), 0.4 - kJoint4Upper, 1e-9);
  // The statechart handled it: the iTaSC level left `moving` for `blocked` in that cycle.
  EXPECT_EQ(r.log.at(raised - 1, "state[itasc]"), "root.running.moving");
  EXPECT_NE(r.log.at(raised, "state[itasc]"), "root.running.moving");
  EXPECT_EQ(r.log.rows.size(), raised + 1) << "the application stopped in that cycle";
  // The summary: the task, the joint, how it was limited, and the times the log shows.
  char since[32], at[32];
  std::snprintf(at, sizeof at, "%.3f", t_raised);
  const std::string head = "stalled: task 'go_home' made no progress from t = ";
  const std::size_t from = r.output.find(head);
  ASSERT_NE(from, std::string::npos) << r.output;
  const double t_since = std::strtod(r.output.c_str() + from + head.size(), nullptr);
  EXPECT_NEAR(t_since, t_limit, 0.05);
  EXPECT_NEAR(t_raised - t_since, stall_time, 1e-9);
  std::snprintf(since, sizeof since, "%.3f", t_since);
  EXPECT_NE(r.output.find("stalled: task 'go_home' made no progress from t = " +
                          std::string(since) + " s to " + at +
                          " s (error 0.46980) while joint 'panda.panda_joint4' was at its "
                          "position limit; e_stalled raised, still stalled at the end\n"),
            std::string::npos)
      << r.output;
}

TEST(Stall, AJointAtItsLimitBlockingTheTaskIsNamedAndRaisesEStalled) {
  expect_stall(run_stall(""), kDefaultStallTime);
}

TEST(Stall, TheStallTimeIsASetting) { expect_stall(run_stall("--stall-time 0.5"), 0.5); }

TEST(Stall, OffWithStallTimeZero) {
  const StallRun r = run_stall("--stall-time 0 --duration 5");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("stalled"), std::string::npos) << r.output;
  EXPECT_EQ(r.log.rows.size(), 501u);
  for (std::size_t k = 0; k < r.log.rows.size(); ++k) {
    EXPECT_EQ(r.log.at(k, "events").find("e_stalled"), std::string::npos) << "row " << k;
  }
}

// A task that progresses is no stall, however long its joints are limited: the running
// example, whose reach saturates joints, completes without e_stalled.
TEST(Stall, TheDrawerExampleNeverStalls) {
  const fs::path dir = fs::temp_directory_path();
  const std::string log = (dir / ("itasc_" + std::to_string(getpid()) + "_nostall.csv")).string();
  const int s = std::system((itasc::testing::itasc_binary() +
                             " run examples/02_open_drawer/app.lua --quiet --log " + log +
                             " > /dev/null 2>&1")
                                .c_str());
  EXPECT_EQ(WIFEXITED(s) ? WEXITSTATUS(s) : -1, 0);
  const Csv csv = read_csv(log, true);
  EXPECT_GT(csv.rows.size(), 10000u);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    ASSERT_EQ(csv.at(k, "events").find("stalled"), std::string::npos) << "row " << k;
  }
  fs::remove(log);
}

}  // namespace
}  // namespace itasc::runtime
