// The numbered examples do what their READMEs say: every `$ itasc ...` block of a README is run
// in the example's folder (on a copy, edited as the README's text says before each block) and its
// output must be the block's, exactly.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "itasc/core/source.hpp"
#include "support.hpp"

namespace {

using itasc::testing::ModelCopy;

struct Block {
  std::string command;  // after "$ "
  std::string output;
};

// The ```text blocks of a README that start with "$ itasc ".
std::vector<Block> command_blocks(const std::string& readme) {
  std::vector<Block> out;
  const std::string open = "```text\n$ itasc ", close = "```\n";
  for (auto at = readme.find(open); at != std::string::npos; at = readme.find(open, at)) {
    const auto eol = readme.find('\n', at + open.size());
    const auto end = readme.find(close, eol);
    if (eol == std::string::npos || end == std::string::npos) break;
    out.push_back({readme.substr(at + 10, eol - at - 10), readme.substr(eol + 1, end - eol - 1)});
    at = end;
  }
  return out;
}

// `command` ("itasc check app.lua") run in `dir` with the binary under test; stdout and stderr.
std::pair<int, std::string> run_in(const std::filesystem::path& dir, const std::string& command) {
  const std::string cmd = "cd '" + dir.string() + "' && " + itasc::testing::itasc_binary() +
                          command.substr(5) + " 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return {-1, ""};
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

TEST(Example01, ItascCheckSaysWhatTheReadmeShowsAtEveryStage) {
  const auto readme =
      itasc::read_file(itasc::testing::source_path("examples/01_check_a_model/README.md"));
  ASSERT_TRUE(readme);
  const std::vector<Block> blocks = command_blocks(*readme);
  ASSERT_EQ(blocks.size(), 4u);
  // The fixes the README names before each block after the first.
  const std::vector<std::vector<std::pair<std::string, std::string>>> fixes = {
      {},
      {{"priorty", "priority"}, {"\"RotZ\", \"RotZ\", \"RotX\"", "\"RotX\", \"RotY\", \"RotZ\""}},
      {{"iTaSC::CC_sixDof_pf\"", "iTaSC::CC_sixDof_pff\""}},
      {{"desired_values =", "setpoint ="}},
  };
  const std::vector<int> status = {1, 1, 1, 0};
  ModelCopy m("examples/01_check_a_model", "example01");
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    for (const auto& [from, to] : fixes[i]) ASSERT_EQ(m.replace("app.lua", from, to), 1) << from;
    EXPECT_EQ(blocks[i].command, "itasc check app.lua");
    const auto [code, out] = run_in(m.dir(), blocks[i].command);
    EXPECT_EQ(out, blocks[i].output) << "stage " << i + 1;
    EXPECT_EQ(code, status[i]) << "stage " << i + 1;
  }
}

TEST(Example02, TheDrawerModelHasNoDiagnostic) {
  const auto [code, out] =
      run_in(itasc::testing::source_dir(), "itasc check examples/02_open_drawer/app.lua");
  EXPECT_EQ(code, 0);
  EXPECT_EQ(out, "examples/02_open_drawer/app.lua: 0 errors, 0 warnings\n");
}

TEST(Example03, ItascFsmPrintsTheStepsTheReadmeShows) {
  const auto readme =
      itasc::read_file(itasc::testing::source_path("examples/03_statechart/README.md"));
  ASSERT_TRUE(readme);
  const std::vector<Block> blocks = command_blocks(*readme);
  ASSERT_EQ(blocks.size(), 1u);
  const auto [code, out] =
      run_in(itasc::testing::source_path("examples/03_statechart"), blocks[0].command);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(out, blocks[0].output);
}

TEST(Example03, AFailedGraspIsRetriedTwiceThenTheChartGivesUp) {
  const std::string events =
      "e_go,e_reached,e_grasp_failed,e_reached,e_grasp_failed,e_reached,"
      "e_grasp_failed";
  const auto [code, out] = run_in(itasc::testing::source_path("examples/03_statechart"),
                                  "itasc fsm grasp.lua --events " + events);
  EXPECT_EQ(code, 0) << out;
  std::size_t approaches = 0;
  for (auto at = out.find("enter root.approaching"); at != std::string::npos;
       at = out.find("enter root.approaching", at + 1)) {
    ++approaches;
  }
  EXPECT_EQ(approaches, 3u) << out;
  EXPECT_NE(out.find("idle in root.failed\n"), std::string::npos) << out;
}

}  // namespace
