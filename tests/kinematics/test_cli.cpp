// `itasc robot` and the kinematics pass of `itasc check`, run as a user runs them.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;

struct CmdRun {
  int status = -1;
  std::string out;  // stdout and stderr
};

CmdRun run(const std::string& args) {
  const char* bin = std::getenv("ITASC_BINARY");
  EXPECT_NE(bin, nullptr);
  CmdRun r;
  if (bin == nullptr) return r;
  FILE* p = popen((std::string(bin) + " " + args + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf;
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

// A copy of the shipped drawer example to break in one place.
class ModelCopy {
 public:
  explicit ModelCopy(const std::string& name) : dir_(fs::temp_directory_path() / ("itasc_kin_" + name)) {
    fs::remove_all(dir_);
    fs::copy("examples/02_open_drawer", dir_, fs::copy_options::recursive);
  }
  ~ModelCopy() { fs::remove_all(dir_); }
  // Replaces `from` by `to` in `file`; returns the line where `to` now is.
  int edit(const std::string& file, const std::string& from, const std::string& to) {
    std::string text = slurp(dir_ / file);
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
    write(dir_ / file, text);
    return line_of(text, to);
  }
  std::string path(const std::string& file) const { return (dir_ / file).string(); }

 private:
  fs::path dir_;
};

TEST(RobotCommand, ShowsJointsFramesPoseAndJacobian) {
  const CmdRun r = run("robot pr2 --frame r_gripper_tool_frame");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("17 moving joints (controlled: a Robot), 10 fixed, 28 frames; root frame base_footprint"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("q[0]   torso_lift_joint        prismatic   axis (0, 0, 1)"), std::string::npos);
  EXPECT_NE(r.out.find("r_gripper_tool_frame  <- r_gripper_tool_joint (fixed)"), std::string::npos);
  EXPECT_NE(r.out.find("frame r_gripper_tool_frame at q = the initial configuration"), std::string::npos);
  // The torso lifts the gripper straight up; the left arm does not move it.
  EXPECT_NE(r.out.find("q[0] torso_lift_joint            0.00000    0.00000    1.00000    0.00000    0.00000    0.00000"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("q[8] l_shoulder_pan_joint        0.00000    0.00000    0.00000    0.00000    0.00000    0.00000  (does not move it)"),
            std::string::npos);
}

TEST(RobotCommand, PoseAtAGivenConfigurationAsJson) {
  const CmdRun r = run("robot robots/cupboard.urdf --q 0.25,0 --frame handle --format json");
  EXPECT_EQ(r.status, 0) << r.out;
  // handle = drawer origin (0, 0, 0.75) pulled 0.25 along -x, 0.04 in front of the drawer
  EXPECT_NE(r.out.find("\"position\": [-0.28999999999999998, 0, 0.75]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"controlled\": true"), std::string::npos);  // given as a file: a Robot by default
  EXPECT_NE(r.out.find("[-1, 0]"), std::string::npos);  // d(handle x)/dq (the door: 0)
  const CmdRun obj = run("robot itasc::Cupboard --format json");
  EXPECT_NE(obj.out.find("\"controlled\": false"), std::string::npos) << obj.out;
}

TEST(RobotCommand, UsageErrorsExitTwo) {
  EXPECT_EQ(run("robot").status, 2);
  CmdRun r = run("robot pr2 --q 1,2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("itasc robot: --q has 2 values, the model has 17 moving joints (in q order: torso_lift_joint"),
            std::string::npos)
      << r.out;
  r = run("robot pr2 --frame r_gripper_toolframe");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "itasc robot: 'pr2' has no frame 'r_gripper_toolframe' (did you mean 'r_gripper_tool_frame'?)\n");
  r = run("robot pr3");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "itasc robot: cannot read 'pr3': neither a readable URDF file nor a shipped model (did you mean 'pr2'?)\n");
  EXPECT_EQ(run("robot pr2 --q 1,x").status, 2);
}

TEST(RobotCommand, BadUrdfGivesTheDiagnosticAndExitsOne) {
  const fs::path bad = fs::temp_directory_path() / "itasc_kin_bad.urdf";
  write(bad,
        "<robot name=\"r\">\n  <link name=\"a\"/>\n  <link name=\"b\"/>\n"
        "  <joint name=\"j\" type=\"revolute\">\n    <parent link=\"a\"/>\n    <child link=\"b\"/>\n"
        "    <origin xyz=\"nan 0 0\"/>\n    <limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n"
        "  </joint>\n</robot>\n");
  const CmdRun r = run("robot " + bad.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, bad.string() + ":7: err@ joint[j].origin: xyz is not finite: 'nan 0 0'\n" +
                       "  7 |     <origin xyz=\"nan 0 0\"/>\n");
  fs::remove(bad);
}

TEST(CheckCommand, ShippedExampleHasNoKinematicError) {
  const CmdRun r = run("check examples/02_open_drawer/app.lua");
  EXPECT_EQ(r.status, 0) << r.out;
}

TEST(CheckCommand, FrameTheUrdfLacksIsUnresolvedWithSuggestion) {
  ModelCopy m("frame");
  const int l1 = m.edit("itasc.lua", "o1 = \"upper_drawer.handle\"", "o1 = \"upper_drawer.handel\"");
  const int l2 = m.edit("itasc.lua", "o2 = gripper},", "o2 = \"pr2.r_gripper_toolframe\"},");
  const CmdRun r = run("check " + m.path("app.lua"));
  EXPECT_EQ(r.status, 1) << r.out;
  const std::string f = m.path("itasc.lua");
  EXPECT_NE(r.out.find(f + ":" + std::to_string(l1) +
                       ": err@ app: failed to resolve TaskSetting.o1: upper_drawer.handel\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("help: did you mean 'upper_drawer.handle'?"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(f + ":" + std::to_string(l2) +
                       ": err@ app: failed to resolve TaskSetting.o2: pr2.r_gripper_toolframe\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("help: did you mean 'pr2.r_gripper_tool_frame'?"), std::string::npos) << r.out;
}

TEST(CheckCommand, ChainThatCannotSpanSixDimensions) {
  ModelCopy m("chain");
  const int line = m.edit("tasks.lua", "{chain={\"TransZ\", \"RotZ\", \"TransX\", \"RotX\", \"RotY\", \"RotZ\"}}",
                          "{chain={\"TransZ\", \"RotZ\", \"TransX\", \"RotX\", \"RotY\"}}");
  const CmdRun r = run("check " + m.path("app.lua"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(m.path("tasks.lua") + ":" + std::to_string(line) +
                       ": err@ app.itasc.tasks[1].vkc.config[2].chain: chain spans only a 5-D relative "
                       "motion (needs 6): TransZ RotZ TransX RotX RotY\n"),
            std::string::npos)
      << r.out;
}

TEST(CheckCommand, UrdfFromTheRobotsConfig) {
  ModelCopy m("urdf");
  m.edit("itasc.lua", "config = {\"file://pr2robot.cpf\"}}},",
         "config = {\"file://pr2robot.cpf\", {urdf = \"file://my_pr2.urdf\"}}}},");
  CmdRun r = run("check " + m.path("app.lua"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("non-existing configuration file my_pr2.urdf"), std::string::npos) << r.out;
  // The same robot written by the user with its tool frame renamed: o2 no longer resolves.
  std::string pr2 = slurp("robots/pr2.urdf");
  for (std::size_t p; (p = pr2.find("r_gripper_tool_frame")) != std::string::npos;) pr2.replace(p, 20, "r_tool");
  write(m.path("my_pr2.urdf"), pr2);
  r = run("check " + m.path("app.lua"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("err@ app: failed to resolve TaskSetting.o2: pr2.r_gripper_tool_frame"), std::string::npos)
      << r.out;
}

}  // namespace
