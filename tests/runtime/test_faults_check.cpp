// `itasc check` finds the faults a statechart action would hit at run time (issue 21): the
// string-literal arguments of itasc.* calls checked against the model, as the engine checks
// them when the action runs (unknown task or setpoint generator with did-you-mean, a priority
// that is no level), and the events the engine raises for the model count as raised.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "itasc/core/source.hpp"
#include "support.hpp"

namespace itasc::runtime {
namespace {

using itasc::testing::ModelCopy;

struct Cli {
  int code = -1;
  std::string out;
};

Cli check(const ModelCopy& m) {
  const std::string out = m.path("check.out");
  const int s = std::system(
      (itasc::testing::itasc_binary() + " check " + m.path("app.lua") + " > " + out + " 2>&1")
          .c_str());
  return {WIFEXITED(s) ? WEXITSTATUS(s) : -1, read_file(out).value_or("")};
}

// The line of `file` on which `text` is.
int line_of(const std::string& file, const std::string& text) {
  std::istringstream in(read_file(file).value_or(""));
  std::string l;
  for (int n = 1; std::getline(in, l); ++n) {
    if (l.find(text) != std::string::npos) return n;
  }
  return 0;
}

TEST(CheckHostCalls, TheShippedDrawerPasses) {
  ModelCopy m("examples/02_open_drawer", "hostcalls_ok");
  const Cli c = check(m);
  EXPECT_EQ(c.code, 0) << c.out;
}

TEST(CheckHostCalls, AMisspelledTaskIsAnErrorWithDidYouMean) {
  ModelCopy m("examples/02_open_drawer", "hostcalls_task");
  ASSERT_EQ(m.replace("itasc_supervisor.lua", "itasc.enable_task(\"open_drawer\")",
                      "itasc.enable_task(\"open_drawr\")"),
            1);
  const std::string file = m.path("itasc_supervisor.lua");
  const int line = line_of(file, "open_drawr");
  const Cli c = check(m);
  EXPECT_EQ(c.code, 1) << c.out;
  EXPECT_NE(c.out.find(file + ":" + std::to_string(line) +
                       ": err@ root.running.opening.entry: itasc.enable_task: unknown task "
                       "'open_drawr' (the action fails when it runs)\n"),
            std::string::npos)
      << c.out;
  EXPECT_NE(c.out.find("help: did you mean 'open_drawer'?"), std::string::npos) << c.out;
}

TEST(CheckHostCalls, AnUnknownGeneratorListsTheModelsGenerators) {
  ModelCopy m("examples/02_open_drawer", "hostcalls_gen");
  ASSERT_EQ(
      m.replace("itasc_supervisor.lua", "itasc.start_generator(\"approach_trajectory_generator\")",
                "itasc.start_generator(\"reach_gn\")"),
      1);
  const Cli c = check(m);
  EXPECT_EQ(c.code, 1) << c.out;
  EXPECT_NE(c.out.find("itasc.start_generator: unknown setpoint generator 'reach_gn' (the action "
                       "fails when it runs)\n"),
            std::string::npos)
      << c.out;
  EXPECT_NE(c.out.find("help: setpoint generators of the model: approach_trajectory_generator, "
                       "open_drawer_trajectory_generator, desired_joint_config_generator"),
            std::string::npos)
      << c.out;
}

// A function the engine does not have (itasc.set_task_weight for itasc.set_weight): nil when
// the action runs, so an error at the call's line with the real name suggested; also when no
// argument is a literal.
TEST(CheckHostCalls, AnUnknownFunctionIsAnErrorWithDidYouMean) {
  ModelCopy m("examples/02_open_drawer", "hostcalls_function");
  ASSERT_EQ(m.replace("itasc_supervisor.lua", "itasc.enable_task(\"open_drawer\")",
                      "itasc.enable_task(\"open_drawer\")\n"
                      "        itasc.set_task_weight(\"keep_joint_config\", 0.2)\n"
                      "        local w = 0.5; itasc.set_wieght(task_name, w)\n"
                      "        itasc.publish_joint_states()"),
            1);
  const std::string file = m.path("itasc_supervisor.lua");
  const Cli c = check(m);
  EXPECT_EQ(c.code, 1) << c.out;
  const std::string at = ": err@ root.running.opening.entry: unknown function ";
  const std::string fails = " (the action fails when it runs: the engine has no such function)\n";
  EXPECT_NE(c.out.find(file + ":" + std::to_string(line_of(file, "set_task_weight")) + at +
                       "itasc.set_task_weight" + fails),
            std::string::npos)
      << c.out;
  EXPECT_NE(c.out.find("help: did you mean 'itasc.set_weight'?"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find(file + ":" + std::to_string(line_of(file, "set_wieght")) + at +
                       "itasc.set_wieght" + fails),
            std::string::npos)
      << c.out;
  // Nothing close: the list of the engine's functions.
  EXPECT_NE(c.out.find(file + ":" + std::to_string(line_of(file, "publish_joint_states")) + at +
                       "itasc.publish_joint_states" + fails),
            std::string::npos)
      << c.out;
  EXPECT_NE(c.out.find("help: the engine's functions: itasc.enable_task, itasc.disable_task, "
                       "itasc.set_weight, itasc.set_priority, itasc.start_generator, "
                       "itasc.stop_generator, itasc.set_goal, itasc.time, itasc.task_error, "
                       "itasc.raise\n"),
            std::string::npos)
      << c.out;
}

// The list `itasc check` accepts is the engine's: a chart compares it with the `itasc` table it
// is given at run time, both ways (an action that errors ends the run with exit status 3), then
// runs the stall model as before (its stall ends the application).
TEST(CheckHostCalls, TheCheckedFunctionsAreTheOnesTheEngineGivesTheCharts) {
  ModelCopy m("tests/runtime/data/stall", "hostcalls_table");
  ASSERT_EQ(m.replace("itasc_fsm.lua", "entry = function() itasc.start_generator(\"home\") end",
                      "entry = function()\n"
                      "      local listed = {enable_task = 1, disable_task = 1, set_weight = 1,\n"
                      "        set_priority = 1, start_generator = 1, stop_generator = 1,\n"
                      "        set_goal = 1, time = 1, task_error = 1, raise = 1}\n"
                      "      for k, _ in pairs(itasc) do\n"
                      "        if not listed[k] then error('not listed: ' .. k) end\n"
                      "      end\n"
                      "      for k, _ in pairs(listed) do\n"
                      "        if type(itasc[k]) ~= 'function' then error('missing: ' .. k) end\n"
                      "      end\n"
                      "      itasc.start_generator(\"home\")\n"
                      "    end"),
            1);
  const std::string out = m.path("run.out");
  const int s = std::system(
      (itasc::testing::itasc_binary() + " run " + m.path("app.lua") + " --quiet > " + out + " 2>&1")
          .c_str());
  const std::string text = read_file(out).value_or("");
  EXPECT_EQ(WIFEXITED(s) ? WEXITSTATUS(s) : -1, 0) << text;
  EXPECT_NE(text.find("completed: panda_stall reached its final state root.stopped"),
            std::string::npos)
      << text;
}

TEST(CheckHostCalls, APriorityThatIsNoLevelOfTheModel) {
  ModelCopy m("examples/02_open_drawer", "hostcalls_priority");
  ASSERT_EQ(m.replace("itasc_supervisor.lua", "itasc.enable_task(\"open_drawer\")",
                      "itasc.enable_task(\"open_drawer\"); itasc.set_priority(\"open_drawer\", 7)"),
            1);
  const Cli c = check(m);
  EXPECT_EQ(c.code, 1) << c.out;
  EXPECT_NE(c.out.find("itasc.set_priority('open_drawer', 7): priority 7 is not a level of this "
                       "model (levels: 1, 2, 3)\n"),
            std::string::npos)
      << c.out;
}

// The engine raises e_<task>_converged, e_<generator>_finished, e_<task>_stalled, e_stalled
// and e_emergency: a chart waiting for one of them gets no "never raised" warning.
TEST(CheckHostCalls, TheEnginesEventsCountAsRaised) {
  ModelCopy m("tests/runtime/data/stall", "hostcalls_events");
  const Cli c = check(m);
  EXPECT_EQ(c.code, 0) << c.out;
  EXPECT_EQ(c.out.find("never raised"), std::string::npos) << c.out;
}

}  // namespace
}  // namespace itasc::runtime
