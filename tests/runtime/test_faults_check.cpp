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
